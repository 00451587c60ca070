// `mpirun -np 2 s2c experiment` (training/experiment over backend/dist) on the
// tiny config of this folder: the run folder holds the same games, ratings
// and checkpoints as one process's; a rank whose item fails stops every rank
// with one error naming the stage, the item and the rank, and the rerun
// resumes from what finished; a killed rank ends the job, and the rerun
// resumes too. The same with trained best responses (experiment.exploit_budget):
// two ranks train those of one process, and a failing one resumes. Each run
// takes seconds (tiny-experiment.yaml).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>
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

// `extra`: more options (--set ...).
std::string args(const std::string& out, const std::string& extra = "") {
  return std::string("experiment --quiet --config ") + S2C_TINY_CONFIG + " --out " + out + extra;
}

Result one_process(const std::string& out, const std::string& extra = "") {
  return s2c::test::run(args(out, extra));
}

// Rank 1 works under OUT.scratch (a killed rank cannot remove its folder).
Result two_ranks(const std::string& out, const std::string& env = "", const std::string& extra = "") {
  fs::create_directories(out + ".scratch");
  // mpirun passes the environment it is started with to its ranks.
  return s2c::test::run(args(out, extra) + " --scratch " + out + ".scratch",
                        env + (env.empty() ? "" : " ") + S2C_MPIRUN_NP2);
}

// The tiny experiment with trained best responses (one iteration per seat,
// four games per seat): three of them, one per pool member (S2C, ET, ET+f).
const std::string kBestResponses =
    " --set experiment.exploit_budget=1 --set experiment.exploit_games=4";
// The tiny experiment with an ablation that has a stage-1 filter of its own:
// two syntheses (DIR/stage1, DIR/stage1-s2c-hull_margin).
const std::string kTwoFilters = " --set experiment.ablations=[hull_margin]";

// A two-rank run folder and its scratch folder.
void remove_run(const std::string& two) {
  fs::remove_all(two);
  fs::remove_all(two + ".scratch");
}

void remove_runs(const std::string& one, const std::string& two) {
  fs::remove_all(one);
  remove_run(two);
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
        line.rfind("| tournament: ", 0) == 0 || line.rfind("| best responses: ", 0) == 0 ||
        line.rfind("| ablations: ", 0) == 0 ||
        line.rfind("| report |", 0) == 0)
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

// A text without its lines that contain `drop`, with `dir` written OUT.
std::string without(const std::string& text, const std::string& drop, const std::string& dir) {
  std::string out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.find(drop) != std::string::npos) continue;
    for (size_t p = line.find(dir); p != std::string::npos; p = line.find(dir, p)) line.replace(p, dir.size(), "OUT");
    out += line + "\n";
  }
  return out;
}

// The best responses of the tiny experiment: every member's games, the
// exploiters' selected and final networks, exploit.json (but its seconds;
// the paths are rank 0's run folder), the report's table of them.
void expect_same_best_responses(const std::string& a, const std::string& b) {
  for (const char* m : {"s2c", "et", "et+f"}) {
    const std::string d = std::string("exploit/symmetric/") + m + "/seed1/";
    for (const std::string f : {"games.csv", "seat0/selected.ckpt", "seat1/selected.ckpt", "seat0/final.ckpt",
                                "seat1/final.ckpt", "seat1/checkpoints/index.csv"}) {
      ASSERT_TRUE(fs::exists(a + "/" + d + f)) << d + f;
      ASSERT_TRUE(fs::exists(b + "/" + d + f)) << d + f;
      EXPECT_TRUE(read_file(a + "/" + d + f) == read_file(b + "/" + d + f)) << d + f << " differs";
    }
    const std::string ja = without(read_file(a + "/" + d + "exploit.json"), "\"seconds\"", a);
    EXPECT_NE(ja.find("\"against\": \"OUT/stage2/symmetric/"), std::string::npos) << ja;
    EXPECT_EQ(ja, without(read_file(b + "/" + d + "exploit.json"), "\"seconds\"", b)) << d;
  }
  EXPECT_EQ(read_file(a + "/report/exploit_symmetric.csv"), read_file(b + "/report/exploit_symmetric.csv"));
}

// One process's run of the tiny experiment with the options `extra`, made
// once per test program (its folders go when the program exits).
const std::string& reference(const std::string& extra) {
  struct Refs {
    std::map<std::string, std::string> dir;
    ~Refs() {
      for (const auto& [opts, d] : dir) fs::remove_all(d);
    }
  };
  static Refs refs;
  if (auto it = refs.dir.find(extra); it != refs.dir.end()) return it->second;
  const std::string d = out_dir("ref" + std::to_string(refs.dir.size()));
  Result r = one_process(d, extra);
  EXPECT_EQ(r.code, 0) << r.out;
  return refs.dir[extra] = d;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// A run that S2C_EXPERIMENT_FAULT stopped in `item` of `stage` on `rank`:
// exit code 1 and rank 0's one line (the other rank leaves quietly).
void expect_fault_line(const Result& bad, const std::string& stage, const std::string& item, int rank) {
  EXPECT_EQ(bad.code, 1) << bad.out;
  const std::string line = "s2c: failed: experiment: " + stage + " failed: " + item + " (rank " +
                           std::to_string(rank) +
                           "): S2C_EXPERIMENT_FAULT names this item; the items that finished are saved, a rerun "
                           "resumes";
  EXPECT_EQ(count(bad.out, line), 1) << bad.out;
  EXPECT_EQ(count(bad.out, "s2c: failed"), 1) << bad.out;
}

// The two-rank rerun of a stopped run: it succeeds and does one item of the
// stopped stage (whose lines hold `kind`), the one left: `done`, on rank 0.
Result rerun_one_item(const std::string& two, const std::string& extra, const std::string& kind,
                      const std::string& done) {
  Result r = two_ranks(two, "", extra);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(count(r.out, kind), 1) << r.out;
  EXPECT_NE(r.out.find(done + " (rank 0)"), std::string::npos) << r.out;
  return r;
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
  // The report's bootstraps were shared (and gave one process's numbers: above).
  EXPECT_EQ(count(r2.out, "report, the bootstrap replicates shared over 2 ranks"), 1) << r2.out;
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
  expect_fault_line(bad, "stage 2", "symmetric et seed 1", 1);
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

TEST(MpiBestResponses, TwoRanksTrainTheBestResponsesOfOneProcess) {
  const std::string two = out_dir("br_two");
  Result r = two_ranks(two, "", kBestResponses);
  ASSERT_EQ(r.code, 0) << r.out;
  // The three best responses go round robin: S2C and ET+f to rank 0, ET to rank 1.
  EXPECT_NE(r.out.find("best response, symmetric game, against S2C/s1 (rank 0)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("best response, symmetric game, against ET/s1 (rank 1)"), std::string::npos) << r.out;
  expect_same_results(reference(kBestResponses), two);
  expect_same_best_responses(reference(kBestResponses), two);
  EXPECT_TRUE(fs::is_empty(two + ".scratch"));
  // A rerun on two ranks is served from rank 0's cache.
  Result again = two_ranks(two, "", kBestResponses);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(count(again.out, "(cached)"), 5) << again.out;  // stage 1, two stage-2 runs, tournament, best responses
  EXPECT_EQ(count(again.out, "best response, symmetric game"), 0) << again.out;
  expect_same_best_responses(reference(kBestResponses), two);
  remove_run(two);
}

TEST(MpiBestResponses, AFailingBestResponseStopsEveryRankWithOneErrorAndTheRerunResumes) {
  const std::string two = out_dir("br_fail");
  Result bad = two_ranks(two, "S2C_EXPERIMENT_FAULT='symmetric best response to ET/s1'", kBestResponses);
  expect_fault_line(bad, "best responses", "symmetric best response to ET/s1", 1);
  // Rank 0's two best responses finished and are in the cache; rank 1's is not; no report.
  EXPECT_TRUE(fs::exists(two + "/exploit/symmetric/s2c/seed1/exploit.json"));
  EXPECT_TRUE(fs::exists(two + "/exploit/symmetric/et+f/seed1/exploit.json"));
  EXPECT_FALSE(fs::exists(two + "/exploit/symmetric/et/seed1/exploit.json"));
  EXPECT_FALSE(fs::exists(two + "/report"));
  // The rerun trains only ET's best response (the one item left: rank 0's);
  // the results are one process's.
  Result rerun = rerun_one_item(two, kBestResponses, "best response, symmetric game",
                                "best response, symmetric game, against ET/s1");
  EXPECT_EQ(count(rerun.out, "(cached)"), 4) << rerun.out;  // stage 1, two stage-2 runs, tournament
  expect_same_results(reference(kBestResponses), two);
  expect_same_best_responses(reference(kBestResponses), two);
  remove_run(two);
}

// The two filters, the ablation's run and its games, the report's numbers.
void expect_same_filters(const std::string& a, const std::string& b) {
  expect_same_results(a, b);
  for (const char* f : {"stage1/filter/filter.yaml", "stage1/synth.csv",
                        "stage1-s2c-hull_margin/filter/networks.ckpt", "stage1-s2c-hull_margin/filter/filter.yaml",
                        "stage1-s2c-hull_margin/synth.csv",
                        "stage2/symmetric/s2c-hull_margin/seed1/selected.ckpt", "ablations/symmetric/games.csv",
                        "report/ablations_symmetric.csv"}) {
    ASSERT_TRUE(fs::exists(a + "/" + f)) << f;
    ASSERT_TRUE(fs::exists(b + "/" + f)) << f;
    EXPECT_TRUE(read_file(a + "/" + f) == read_file(b + "/" + f)) << f << " differs";
  }
  // (Two different filters: the ablation's is not a copy of the experiment's.)
  EXPECT_NE(read_file(a + "/stage1/filter/networks.ckpt"),
            read_file(a + "/stage1-s2c-hull_margin/filter/networks.ckpt"));
}

TEST(MpiStage1, TwoRanksSynthesizeTheTwoFiltersOfOneProcessAtOnce) {
  const std::string two = out_dir("s1_two");
  Result r = two_ranks(two, "", kTwoFilters);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("stage 1, synthesizing the safety filter (rank 0)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stage 1, synthesizing the safety filter (s2c-hull_margin) (rank 1)"), std::string::npos)
      << r.out;
  expect_same_filters(reference(kTwoFilters), two);
  EXPECT_TRUE(fs::is_empty(two + ".scratch"));
  remove_run(two);
}

TEST(MpiStage1, AFailingSynthesisStopsEveryRankWithOneErrorAndTheRerunResumes) {
  const std::string two = out_dir("s1_fail");
  Result bad = two_ranks(two, "S2C_EXPERIMENT_FAULT='filter synthesis (s2c-hull_margin)'", kTwoFilters);
  expect_fault_line(bad, "stage 1", "filter synthesis (s2c-hull_margin)", 1);
  EXPECT_TRUE(fs::exists(two + "/stage1/synthesis.json"));
  EXPECT_FALSE(fs::exists(two + "/stage1-s2c-hull_margin/synthesis.json"));
  EXPECT_FALSE(fs::exists(two + "/stage2"));
  // The rerun synthesizes only the ablation's filter (the one item left: rank 0's).
  Result rerun = rerun_one_item(two, kTwoFilters, "synthesizing the safety filter",
                                "synthesizing the safety filter (s2c-hull_margin)");
  EXPECT_EQ(count(rerun.out, "(cached)"), 1) << rerun.out;  // the experiment's filter
  expect_same_filters(reference(kTwoFilters), two);
  remove_run(two);
}

// One synthesis to do and synthesis.shards = 2: both ranks synthesize it
// together (data-parallel, as `mpirun -np 2 s2c synthesize`), and the filter
// and everything after it are one process's with the same shards.
TEST(MpiStage1, OneFilterWithShardsIsSynthesizedByEveryRankTogether) {
  const std::string kShards = " --set synthesis.shards=2";
  const std::string two = out_dir("s1_together");
  Result r = two_ranks(two, "", kShards);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("stage 1, synthesizing the safety filter on all 2 ranks"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("synthesizing the safety filter (rank"), std::string::npos) << "spread as an item" << r.out;
  expect_same_results(reference(kShards), two);
  for (const char* f : {"stage1/filter/filter.yaml", "stage1/synth.csv"})
    EXPECT_TRUE(read_file(reference(kShards) + "/" + f) == read_file(two + "/" + f)) << f << " differs";
  // (Two shards are another synthesis than one: the test sees the shards.)
  EXPECT_NE(read_file(reference(kShards) + "/stage1/filter/networks.ckpt"),
            read_file(reference("") + "/stage1/filter/networks.ckpt"));
  // A rerun on two ranks finds the filter cached.
  Result again = two_ranks(two, "", kShards);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(again.out.find("synthesizing the safety filter"), std::string::npos) << again.out;
  remove_run(two);
}

// train.ppo.shards a multiple of the ranks: every stage-2 run is trained by
// both ranks together (data-parallel), one after another, and equals one
// process's run with the same shards; a rerun finds every run cached.
TEST(MpiStage2, ShardedRunsAreTrainedByEveryRankTogether) {
  const std::string kShards = " --set train.ppo.shards=2";
  const std::string two = out_dir("s2_together");
  Result r = two_ranks(two, "", kShards);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("stage 2, symmetric game, s2c seed 1 on all 2 ranks"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stage 2, symmetric game, et seed 1 on all 2 ranks"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("seed 1 (rank 1)"), std::string::npos) << "a run spread as an item" << r.out;
  expect_same_results(reference(kShards), two);
  // (Two shards are another run than one: the test sees the shards.)
  EXPECT_NE(read_file(reference(kShards) + "/stage2/symmetric/et/seed1/final.ckpt"),
            read_file(reference("") + "/stage2/symmetric/et/seed1/final.ckpt"));
  Result again = two_ranks(two, "", kShards);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(again.out.find("experiment: stage 2,"), std::string::npos) << again.out;
  remove_run(two);
}
