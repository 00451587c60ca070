// `mpirun -np 2 s2c experiment` (training/experiment over backend/dist) on the
// tiny config of this folder: the run folder holds the same games, ratings
// and checkpoints as one process's; a rank whose item fails stops every rank
// with one error naming the stage, the item and the rank, and the rerun
// resumes from what finished; a killed rank ends the job, and the rerun
// resumes too. Each run takes seconds (tiny-experiment.yaml).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "backend/base/fileio.h"
#include "tests/app/cli.h"

namespace fs = std::filesystem;
using s2c::read_file;
using Result = s2c::test::Run;

namespace {

std::string out_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("s2c_mpi_" + name + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(d);
  return d;
}

std::string args(const std::string& out) {
  return std::string("experiment --quiet --config ") + S2C_TINY_CONFIG + " --out " + out;
}

Result one_process(const std::string& out) { return s2c::test::run(args(out)); }

// Rank 1 works under OUT.scratch (a killed rank cannot remove its folder).
Result two_ranks(const std::string& out, const std::string& env = "") {
  fs::create_directories(out + ".scratch");
  // mpirun passes the environment it is started with to its ranks.
  return s2c::test::run(args(out) + " --scratch " + out + ".scratch", env + (env.empty() ? "" : " ") + S2C_MPIRUN_NP2);
}

void remove_runs(const std::string& a, const std::string& b) {
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(b + ".scratch");
}

// The report without what may differ: the run folder's name and the time table.
std::string report_numbers(const std::string& dir) {
  std::string md = read_file(dir + "/report/report.md"), out;
  size_t start = 0;
  while (start < md.size()) {
    size_t end = md.find('\n', start);
    if (end == std::string::npos) end = md.size();
    std::string line = md.substr(start, end - start);
    start = end + 1;
    if (line.rfind("| stage 1: ", 0) == 0 || line.rfind("| stage 2: ", 0) == 0 ||
        line.rfind("| tournament: ", 0) == 0 || line.rfind("| report |", 0) == 0)
      continue;
    for (size_t p = line.find(dir); p != std::string::npos; p = line.find(dir, p)) line.replace(p, dir.size(), "OUT");
    out += line + "\n";
  }
  return out;
}

// What must not depend on the number of ranks: games, table (win and safe
// rates, Elo and its interval), the report's numbers, the filter and every
// selected checkpoint, the checkpoint index.
void expect_same_results(const std::string& a, const std::string& b) {
  for (const char* f : {"tournament/symmetric/games.csv", "report/table.csv", "stage1/filter/networks.ckpt",
                        "stage2/symmetric/s2c/seed1/selected.ckpt", "stage2/symmetric/et/seed1/selected.ckpt",
                        "stage2/symmetric/et/seed1/final.ckpt", "stage2/symmetric/et/seed1/checkpoints/index.csv"}) {
    ASSERT_TRUE(fs::exists(a + "/" + f)) << f;
    ASSERT_TRUE(fs::exists(b + "/" + f)) << f;
    EXPECT_TRUE(read_file(a + "/" + f) == read_file(b + "/" + f)) << f << " differs";
  }
  const std::string ra = report_numbers(a);
  EXPECT_NE(ra.find("### Elo"), std::string::npos);
  EXPECT_EQ(ra, report_numbers(b));
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(MpiExperiment, TwoRanksGiveTheGamesEloAndCheckpointsOfOneProcess) {
  const std::string one = out_dir("one"), two = out_dir("two");
  Result r1 = one_process(one);
  ASSERT_EQ(r1.code, 0) << r1.out;
  Result r2 = two_ranks(two);
  ASSERT_EQ(r2.code, 0) << r2.out;
  expect_same_results(one, two);
  // Rank 0 alone prints the summary; both ranks trained (one run each).
  EXPECT_EQ(count(r2.out, "experiment finished"), 1) << r2.out;
  EXPECT_EQ(count(r2.out, "report: " + two + "/report/report.md"), 1) << r2.out;
  // Rank 1 worked in its scratch folder and removed it.
  EXPECT_TRUE(fs::is_empty(two + ".scratch"));
  EXPECT_NE(r2.out.find("symmetric game, et seed 1 (rank 1)"), std::string::npos) << r2.out;
  // A rerun on two ranks is served from rank 0's cache.
  Result again = two_ranks(two);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(count(again.out, "(cached)"), 4) << again.out;  // stage 1, two stage-2 runs, the tournament
  expect_same_results(one, two);
  remove_runs(one, two);
}

TEST(MpiExperiment, AFailingRankStopsEveryRankWithOneErrorAndTheRerunResumes) {
  const std::string one = out_dir("ref_fail"), two = out_dir("fail");
  ASSERT_EQ(one_process(one).code, 0);
  // Two stage-2 runs to do: s2c goes to rank 0, et to rank 1, which fails.
  Result bad = two_ranks(two, "S2C_EXPERIMENT_FAULT='symmetric et seed 1'");
  EXPECT_EQ(bad.code, 1) << bad.out;
  const std::string line =
      "s2c: failed: experiment: stage 2 failed: symmetric et seed 1 (rank 1): S2C_EXPERIMENT_FAULT names this item; "
      "the items that finished are saved, a rerun resumes";
  EXPECT_EQ(count(bad.out, line), 1) << bad.out;
  EXPECT_EQ(count(bad.out, "s2c: failed"), 1) << bad.out;  // rank 1 leaves quietly
  // Rank 0's run finished and is in the cache; the failed one is not.
  EXPECT_TRUE(fs::exists(two + "/stage2/symmetric/s2c/seed1/train.json"));
  EXPECT_FALSE(fs::exists(two + "/stage2/symmetric/et/seed1/train.json"));
  EXPECT_FALSE(fs::exists(two + "/tournament"));
  // The rerun trains only et; the results are one process's.
  Result rerun = two_ranks(two);
  ASSERT_EQ(rerun.code, 0) << rerun.out;
  EXPECT_EQ(count(rerun.out, "(cached)"), 2) << rerun.out;  // stage 1 and s2c
  expect_same_results(one, two);
  remove_runs(one, two);
}

TEST(MpiExperiment, AKilledRankEndsTheJobAndTheRerunResumes) {
  const std::string one = out_dir("ref_kill"), two = out_dir("kill");
  ASSERT_EQ(one_process(one).code, 0);
  // Rank 1 dies (SIGKILL, like a lost node) on its first tournament cell.
  Result bad = two_ranks(two, "S2C_EXPERIMENT_FAULT='symmetric S2C/s1 vs ET/s1 seat 1:kill'");
  EXPECT_NE(bad.code, 0) << bad.out;
  EXPECT_FALSE(fs::exists(two + "/tournament/symmetric/games.csv"));
  EXPECT_TRUE(fs::exists(two + "/stage2/symmetric/et/seed1/train.json"));  // rank 1's run reached rank 0
  Result rerun = two_ranks(two);
  ASSERT_EQ(rerun.code, 0) << rerun.out;
  EXPECT_EQ(count(rerun.out, "(cached)"), 3) << rerun.out;  // stage 1 and both stage-2 runs
  expect_same_results(one, two);
  remove_runs(one, two);
}
