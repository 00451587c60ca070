// `mpirun -np 2 s2c train` (data-parallel stage 2, training/ppo over
// backend/dist) on tests/mpi/tiny-train.yaml (train.ppo.shards = 2): two ranks
// train the same policies as one process with the same shards, bit for bit
// (snapshots, final and selected checkpoints, the log without its clock
// columns); rank 0 alone writes the run folder; a run stopped on two ranks
// resumes on one; ranks that do not divide the shards, and other bad shard
// settings, exit 2 with one line. Each run takes seconds.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "tests/app/cli.h"

namespace fs = std::filesystem;
using s2c::read_file;
using Result = s2c::test::Run;

namespace {

std::string out_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("s2c_mpitrain_" + name + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(d);
  return d;
}

std::string args(const std::string& out, const std::string& extra = "") {
  return std::string("train --quiet --config ") + S2C_TINY_TRAIN + " --out " + out + (extra.empty() ? "" : " ") + extra;
}

Result one_process(const std::string& out, const std::string& extra = "") { return s2c::test::run(args(out, extra)); }
Result two_ranks(const std::string& out, const std::string& extra = "") {
  return s2c::test::run(args(out, extra), S2C_MPIRUN_NP2);
}

// log.csv without the columns that measure time (time_s, sps).
std::string log_numbers(const std::string& dir) {
  auto rows = s2c::csv_parse(read_file(dir + "/log.csv"));
  std::string out;
  std::set<size_t> skip;
  for (size_t c = 0; !rows.empty() && c < rows[0].size(); ++c)
    if (rows[0][c] == "time_s" || rows[0][c] == "sps") skip.insert(c);
  EXPECT_EQ(skip.size(), 2u);
  for (const auto& r : rows) {
    for (size_t c = 0; c < r.size(); ++c)
      if (!skip.count(c)) out += r[c] + ",";
    out += "\n";
  }
  return out;
}

std::set<std::string> files(const std::string& dir) {
  std::set<std::string> f;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) f.insert(fs::relative(e.path(), dir).string());
  return f;
}

// Everything a run leaves that must not depend on the number of ranks.
void expect_same_run(const std::string& a, const std::string& b) {
  for (const char* f : {"final.ckpt", "selected.ckpt", "checkpoints/iter_000002.ckpt", "checkpoints/iter_000004.ckpt",
                        "checkpoints/index.csv", "checkpoints/selection.csv", "config.yaml"}) {
    ASSERT_TRUE(fs::exists(a + "/" + f)) << a << "/" << f;
    ASSERT_TRUE(fs::exists(b + "/" + f)) << b << "/" << f;
    EXPECT_TRUE(read_file(a + "/" + f) == read_file(b + "/" + f)) << f << " differs";
  }
  EXPECT_EQ(log_numbers(a), log_numbers(b));
  EXPECT_EQ(s2c::test::lines(read_file(a + "/log.csv")), 5);  // header + 4 iterations
}

TEST(MpiTrain, TwoRanksTrainWhatOneProcessTrainsWithTheSameShards) {
  const std::string a = out_dir("one"), b = out_dir("two"), c = out_dir("s1");
  Result r1 = one_process(a);
  ASSERT_EQ(r1.code, 0) << r1.out;
  Result r2 = two_ranks(b);
  ASSERT_EQ(r2.code, 0) << r2.out;
  EXPECT_NE(r2.out.find("data-parallel: 2 ranks x 1 shards each"), std::string::npos) << r2.out;
  expect_same_run(a, b);
  // Rank 0 alone writes: the same files as one process's, nothing else.
  EXPECT_EQ(files(a), files(b));
  // The shards matter (the comparison above is not vacuous): one shard trains
  // other policies than two.
  Result r3 = one_process(c, "--set train.ppo.shards=1");
  ASSERT_EQ(r3.code, 0) << r3.out;
  EXPECT_FALSE(read_file(a + "/final.ckpt") == read_file(c + "/final.ckpt"));
  EXPECT_NE(log_numbers(a), log_numbers(c));
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(MpiTrain, OneShardUnderMpirunIsTheSingleProcessTrainer) {
  const std::string a = out_dir("plain"), b = out_dir("np1");
  Result r1 = s2c::test::run(args(a, "--set train.ppo.shards=1"), "S2C_MPI=0");
  ASSERT_EQ(r1.code, 0) << r1.out;
  Result r2 = s2c::test::run(args(b, "--set train.ppo.shards=1"), S2C_MPIRUN_NP1);
  ASSERT_EQ(r2.code, 0) << r2.out;
  expect_same_run(a, b);
  for (const auto& d : {a, b}) fs::remove_all(d);
}

TEST(MpiTrain, ARunStoppedOnTwoRanksResumesOnOne) {
  const std::string full = out_dir("full"), part = out_dir("part");
  Result r1 = one_process(full);
  ASSERT_EQ(r1.code, 0) << r1.out;
  // Iteration 3 is no snapshot: the state is saved as an interruption leaves it.
  Result r2 = two_ranks(part, "--stop-after 3");
  ASSERT_EQ(r2.code, 0) << r2.out;
  ASSERT_TRUE(fs::exists(part + "/state.ckpt"));
  ASSERT_FALSE(fs::exists(part + "/final.ckpt"));
  Result r3 = one_process(part, "--resume");
  ASSERT_EQ(r3.code, 0) << r3.out;
  EXPECT_NE(r3.out.find("resuming"), std::string::npos) << r3.out;
  expect_same_run(full, part);
  // And back: stopped on one process, resumed on two ranks.
  const std::string back = out_dir("back");
  Result r4 = one_process(back, "--stop-after 1");
  ASSERT_EQ(r4.code, 0) << r4.out;
  Result r5 = two_ranks(back, "--resume");
  ASSERT_EQ(r5.code, 0) << r5.out;
  expect_same_run(full, back);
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
  EXPECT_NE(r.out.find("s2c: error: config: train.ppo.shards = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
}

TEST(MpiTrain, RanksThatDoNotDivideTheShardsExitTwoWithOneLine) {
  const std::string out = out_dir("bad");
  Result r = two_ranks(out, "--set train.ppo.shards=3 --set train.ppo.num_envs=9");
  expect_one_error_line(r, "'3': must be a multiple of the number of MPI ranks (2)");
  EXPECT_FALSE(fs::exists(out));  // nothing written
}

TEST(MpiTrain, BadShardSettingsExitTwoWithOneLine) {
  const std::string out = out_dir("bad1");
  Result r = one_process(out, "--set train.ppo.shards=3");  // 8 games
  expect_one_error_line(r, "'3': must divide train.ppo.num_envs (8)");
  EXPECT_EQ(s2c::test::lines(r.out), 1) << r.out;
  EXPECT_FALSE(fs::exists(out));
}

// CPO's trust-region step, sharded: two ranks train what one process trains
// with the same two shards, and its steps are taken (accepted in some
// iteration: the log's cpo_backtracks is not -1 everywhere).
TEST(MpiTrain, CpoTrainsOnTwoRanksWhatOneProcessTrainsWithTheSameShards) {
  const std::string a = out_dir("cpo1"), b = out_dir("cpo2");
  Result r1 = one_process(a, "--method cpo");
  ASSERT_EQ(r1.code, 0) << r1.out;
  Result r2 = two_ranks(b, "--method cpo");
  ASSERT_EQ(r2.code, 0) << r2.out;
  expect_same_run(a, b);
  auto rows = s2c::csv_parse(read_file(a + "/log.csv"));
  int accepted = 0;
  for (size_t c = 0; c < rows[0].size(); ++c)
    if (rows[0][c].find("cpo_backtracks") != std::string::npos)
      for (size_t r = 1; r < rows.size(); ++r) accepted += rows[r][c] != "-1";
  EXPECT_GT(accepted, 0) << read_file(a + "/log.csv");
  for (const auto& d : {a, b}) fs::remove_all(d);
}

}  // namespace
