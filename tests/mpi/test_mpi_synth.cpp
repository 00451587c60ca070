// `mpirun -np 2 s2c synthesize` (data-parallel stage 1, training/synthesis over
// backend/dist) on tests/mpi/tiny-synth.yaml (synthesis.shards = 2): two ranks
// synthesize the same filter as one process with the same shards, bit for bit
// (the filter's networks, synth.csv, the leaderboard); rank 0 alone writes the
// output folder; a run stopped on two ranks resumes on one and the reverse;
// shards = 1 is the synthesizer from before synthesis.shards existed; ranks
// that do not divide the shards, and other bad shard settings, exit 2 with one
// line; synthesis.shards: 1 stays out of the stage-1 hash. Each run takes seconds.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include "backend/base/fileio.h"
#include "tests/app/cli.h"
#include "training/synthesis/config.h"

namespace fs = std::filesystem;
using s2c::read_file;
using Result = s2c::test::Run;

namespace {

std::string out_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("s2c_mpisynth_" + name + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(d);
  return d;
}

std::string args(const std::string& out, const std::string& extra = "") {
  return std::string("synthesize --quiet --config ") + S2C_TINY_SYNTH + " --out " + out +
         (extra.empty() ? "" : " ") + extra;
}

Result one_process(const std::string& out, const std::string& extra = "") { return s2c::test::run(args(out, extra)); }
Result two_ranks(const std::string& out, const std::string& extra = "") {
  return s2c::test::run(args(out, extra), S2C_MPIRUN_NP2);
}

std::set<std::string> files(const std::string& dir) {
  std::set<std::string> f;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) f.insert(fs::relative(e.path(), dir).string());
  return f;
}

// Everything a synthesis leaves that must not depend on the number of ranks
// (state.ckpt and synthesis.json hold the run's clock as well).
void expect_same_synthesis(const std::string& a, const std::string& b) {
  for (const char* f : {"filter/networks.ckpt", "filter/filter.yaml", "synth.csv", "leaderboard.csv", "config.yaml"}) {
    ASSERT_TRUE(fs::exists(a + "/" + f)) << a << "/" << f;
    ASSERT_TRUE(fs::exists(b + "/" + f)) << b << "/" << f;
    EXPECT_TRUE(read_file(a + "/" + f) == read_file(b + "/" + f)) << f << " differs";
  }
  EXPECT_EQ(s2c::test::lines(read_file(a + "/synth.csv")), 4);  // header + 3 evaluations
}

TEST(MpiSynth, TwoRanksSynthesizeWhatOneProcessSynthesizesWithTheSameShards) {
  const std::string a = out_dir("one"), b = out_dir("two"), c = out_dir("s1");
  Result r1 = one_process(a);
  ASSERT_EQ(r1.code, 0) << r1.out;
  Result r2 = two_ranks(b);
  ASSERT_EQ(r2.code, 0) << r2.out;
  EXPECT_NE(r2.out.find("data-parallel: 2 ranks x 1 shards each"), std::string::npos) << r2.out;
  expect_same_synthesis(a, b);
  // Rank 0 alone writes: the same files as one process's, nothing else.
  EXPECT_EQ(files(a), files(b));
  // The shards matter (the comparison above is not vacuous): one shard
  // synthesizes another filter than two.
  Result r3 = one_process(c, "--set synthesis.shards=1");
  ASSERT_EQ(r3.code, 0) << r3.out;
  EXPECT_FALSE(read_file(a + "/filter/networks.ckpt") == read_file(c + "/filter/networks.ckpt"));
  EXPECT_NE(read_file(a + "/synth.csv"), read_file(c + "/synth.csv"));
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

// synthesis.shards = 1 is the synthesizer without the key: the same bits as
// the run that does not set it, in one process and under mpirun -np 1. (That
// it is also the synthesizer of before the key existed was checked when the
// key landed, against commit da6b0d1's outputs; a test cannot hold those bits,
// which depend on the CPU and the compiler.)
TEST(MpiSynth, OneShardIsTheSynthesizerWithoutTheKey) {
  const std::string a = out_dir("plain"), b = out_dir("np1"), c = out_dir("nokey");
  Result r1 = s2c::test::run(args(a, "--set synthesis.shards=1"), "S2C_MPI=0");
  ASSERT_EQ(r1.code, 0) << r1.out;
  // The tiny config sets synthesis.shards: 2 for the tests above; the same
  // config without the line is the synthesizer without the key.
  std::string yaml = read_file(S2C_TINY_SYNTH);
  const std::string line = "  shards: 2\n";
  ASSERT_NE(yaml.find(line), std::string::npos);
  yaml.erase(yaml.find(line), line.size());
  const std::string nokey = c + ".yaml";
  s2c::write_file_atomic(nokey, yaml);
  Result r0 = s2c::test::run(std::string("synthesize --quiet --config ") + nokey + " --out " + c, "S2C_MPI=0");
  ASSERT_EQ(r0.code, 0) << r0.out;
  expect_same_synthesis(a, c);
  Result r2 = s2c::test::run(args(b, "--set synthesis.shards=1"), S2C_MPIRUN_NP1);
  ASSERT_EQ(r2.code, 0) << r2.out;
  expect_same_synthesis(a, b);
  for (const auto& d : {a, b, c}) fs::remove_all(d);
  fs::remove(nokey);
}

TEST(MpiSynth, ARunStoppedOnTwoRanksResumesOnOne) {
  const std::string full = out_dir("full"), part = out_dir("part");
  Result r1 = one_process(full);
  ASSERT_EQ(r1.code, 0) << r1.out;
  // 1200 steps is between evaluations (every 800): the state is saved as an
  // interruption leaves it.
  Result r2 = two_ranks(part, "--stop-after 1200");
  ASSERT_EQ(r2.code, 0) << r2.out;
  EXPECT_NE(r2.out.find("stopped after 1200 env steps"), std::string::npos) << r2.out;
  ASSERT_TRUE(fs::exists(part + "/state.ckpt"));
  ASSERT_FALSE(fs::exists(part + "/synthesis.json"));
  Result r3 = one_process(part, "--resume");
  ASSERT_EQ(r3.code, 0) << r3.out;
  EXPECT_NE(r3.out.find("resuming"), std::string::npos) << r3.out;
  expect_same_synthesis(full, part);
  // And back: stopped on one process, resumed on two ranks.
  const std::string back = out_dir("back");
  Result r4 = one_process(back, "--stop-after 1000");
  ASSERT_EQ(r4.code, 0) << r4.out;
  Result r5 = two_ranks(back, "--resume");
  ASSERT_EQ(r5.code, 0) << r5.out;
  expect_same_synthesis(full, back);
  // A state of other shards is refused, naming the file.
  Result r6 = one_process(back, "--resume --set synthesis.shards=4");
  EXPECT_EQ(r6.code, 2) << r6.out;
  EXPECT_NE(r6.out.find(back + "/state.ckpt"), std::string::npos) << r6.out;
  for (const auto& d : {full, part, back}) fs::remove_all(d);
}

// One line from s2c (mpirun may add its own notice after it).
void expect_one_error_line(const Result& r, const std::string& what) {
  EXPECT_EQ(r.code, 2) << r.out;
  int s2c_lines = 0;
  size_t start = 0;
  while (start < r.out.size()) {
    size_t end = r.out.find('\n', start);
    if (end == std::string::npos) end = r.out.size();
    if (r.out.compare(start, 4, "s2c:") == 0) ++s2c_lines;
    start = end + 1;
  }
  EXPECT_EQ(s2c_lines, 1) << r.out;
  EXPECT_NE(r.out.find("s2c: error: config: synthesis.shards = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
}

TEST(MpiSynth, RanksThatDoNotDivideTheShardsExitTwoWithOneLine) {
  const std::string out = out_dir("bad");
  Result r = two_ranks(out, "--set synthesis.shards=3 --set synthesis.num_envs=9");
  expect_one_error_line(r, "'3': must be a multiple of the number of MPI ranks (2)");
  EXPECT_FALSE(fs::exists(out));  // nothing written
}

TEST(MpiSynth, BadShardSettingsExitTwoWithOneLine) {
  const std::string out = out_dir("bad1");
  Result r = one_process(out, "--set synthesis.shards=3");  // 8 games
  expect_one_error_line(r, "'3': must divide synthesis.num_envs (8)");
  EXPECT_EQ(s2c::test::lines(r.out), 1) << r.out;
  Result b = one_process(out, "--set synthesis.batch=1");  // 2 shards
  expect_one_error_line(b, "'2': must be at most synthesis.batch (1)");
  EXPECT_EQ(s2c::test::lines(b.out), 1) << b.out;
  EXPECT_FALSE(fs::exists(out));
}

// Syntheses cached (the experiment's stage-1 hash) or interrupted (the resume
// check) before synthesis.shards existed stay valid: the key counts only away
// from its default 1, in the synthesis section alone and in a whole
// configuration, whose other sections' shards keys stay.
TEST(MpiSynth, TheShardsKeyCountsOnlyAwayFromItsDefault) {
  s2c::synthesis::SynthesisConfig c;
  const std::string y = s2c::config::to_yaml(c, "t");
  const std::string h = s2c::synthesis::without_new_defaults(y);
  EXPECT_NE(y.find("\nshards: 1 "), std::string::npos) << y;
  EXPECT_EQ(h.find("shards"), std::string::npos) << h;
  EXPECT_EQ(s2c::test::lines(h), s2c::test::lines(y) - 1);
  c.shards = 2;
  const std::string y2 = s2c::config::to_yaml(c, "t");
  EXPECT_EQ(s2c::synthesis::without_new_defaults(y2), y2);
  const std::string whole =
      "train:\n  ppo:\n    shards: 1   # stage 2's\n  seed: 1\nsynthesis:\n  threads: 0\n  shards: 1   # x\n"
      "  seed: 1\nfilter:\n  shards: 1\n";
  EXPECT_EQ(s2c::synthesis::without_new_defaults(whole),
            "train:\n  ppo:\n    shards: 1   # stage 2's\n  seed: 1\nsynthesis:\n  threads: 0\n  seed: 1\n"
            "filter:\n  shards: 1\n");
  EXPECT_EQ(s2c::synthesis::without_new_defaults("synthesis:\n  shards: 12\n"), "synthesis:\n  shards: 12\n");
}

}  // namespace
