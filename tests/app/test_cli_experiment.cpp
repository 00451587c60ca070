// `s2c experiment` on symmetric-planar-quick: every stage runs, the report is
// complete and consistent (every cell filled, rates in range, Elo finite), a
// rerun is served from the cache, and the video and deploy folder exist.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "tests/app/cli.h"
#include "training/eval/games.h"

namespace fs = std::filesystem;
using s2c::test::run;

TEST(Experiment, QuickConfigProducesACompleteConsistentReport) {
  const std::string out = (fs::temp_directory_path() / "s2c_experiment_quick").string();
  fs::remove_all(out);
  const std::string cfg = std::string(S2C_SOURCE_DIR) + "/assets/experiments/symmetric-planar-quick.yaml";
  auto r = run("experiment --quiet --config " + cfg + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("report: " + out + "/report/report.md"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("video of an S2C game"), std::string::npos) << r.out;

  // Every (method, seed) against every other, both seats, n games each.
  auto games = s2c::eval::read_games(out + "/tournament/symmetric/games.csv");
  const int players = 9, n = 4;
  EXPECT_EQ(int(games.size()), players * (players - 1) * n);
  for (const auto& g : games) EXPECT_GT(g.steps, 0);

  // table.csv: a row per method, every cell filled, rates in [0, 1], Elo finite.
  auto rows = s2c::csv_parse(s2c::read_file(out + "/report/table.csv"));
  ASSERT_GE(rows.size(), size_t(1 + players));
  const auto& head = rows[0];
  for (size_t r2 = 1; r2 < rows.size(); ++r2) {
    ASSERT_EQ(rows[r2].size(), head.size());
    for (size_t c = 0; c < head.size(); ++c) {
      const std::string& h = head[c];
      const std::string& v = rows[r2][c];
      if (h.find("paper") != std::string::npos) continue;  // the paper has no † CPO Elo etc.
      EXPECT_FALSE(v.empty()) << h << " row " << r2;
      if (h.find("wr") != std::string::npos || h.find("sr") != std::string::npos ||
          h.find("rate") != std::string::npos) {
        double x = std::stod(v);
        EXPECT_GE(x, 0.0) << h;
        EXPECT_LE(x, 1.0) << h;
      }
      if (h.find("elo") != std::string::npos) {
        EXPECT_TRUE(std::isfinite(std::stod(v))) << h;
      }
    }
  }
  const std::string md = s2c::read_file(out + "/report/report.md");
  for (const char* section : {"## Setup", "Table I", "### Elo", "exploitability"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  for (const char* fig : {"winrate_matrix", "elo", "exploitability", "pareto", "training_curves"})
    EXPECT_GT(fs::file_size(out + "/report/figures/" + std::string(fig) + "_symmetric.png"), 5000u) << fig;
  EXPECT_GT(fs::file_size(out + "/videos/s2c_symmetric.mp4"), 10000u);
  EXPECT_TRUE(fs::exists(out + "/deploy/symmetric/manifest.json"));
  EXPECT_TRUE(fs::exists(out + "/deploy/symmetric/filter/networks.ckpt"));
  // The planar -> go2walk transfer table: every pool member on both bodies.
  EXPECT_NE(md.find("## Transfer: symmetric game, planar → go2walk"), std::string::npos);
  {
    auto trows = s2c::csv_parse(s2c::read_file(out + "/report/transfer_symmetric.csv"));
    ASSERT_EQ(int(trows.size()), 1 + 2 * players) << "a row per (method, body)";
    int walk = 0;
    for (size_t k = 1; k < trows.size(); ++k) {
      walk += trows[k][1] == "go2walk";
      EXPECT_GT(std::stoi(trows[k][2]), 0) << "games";
    }
    EXPECT_EQ(walk, players);
    auto tgames = s2c::read_file(out + "/transfer/symmetric/games.csv");
    EXPECT_NE(tgames.find(",go2walk,"), std::string::npos);
  }
  // The unseen-opponent table: every pool member against the config's
  // scripted strategies (rush, ram, herd), each with an "all" row.
  EXPECT_NE(md.find("## Unseen opponents: symmetric game"), std::string::npos);
  {
    auto urows = s2c::csv_parse(s2c::read_file(out + "/report/unseen_symmetric.csv"));
    ASSERT_EQ(int(urows.size()), 1 + 4 * players) << "a row per (method, opponent) and one 'all' per method";
    std::map<std::string, int> per_opponent;
    for (size_t k = 1; k < urows.size(); ++k) {
      ++per_opponent[urows[k][1]];
      // 2 games a seat: 4 per strategy, 12 in the "all" row.
      EXPECT_EQ(std::stoi(urows[k][2]), urows[k][1] == "all" ? 12 : 4) << urows[k][0] << " " << urows[k][1];
    }
    EXPECT_EQ(per_opponent, (std::map<std::string, int>{{"all", players}, {"herd", players}, {"ram", players},
                                                        {"rush", players}}));
  }

  // The trained best responses (experiment.exploit_budget 2 in the quick
  // config): one per pool member, both seats, with its report section inside
  // the game's results and its claim in the headline.
  EXPECT_NE(md.find("### Exploitability by a trained best response"), std::string::npos);
  EXPECT_NE(md.find("- S2C the lowest exploitability (trained best response)"), std::string::npos);
  {
    auto erows = s2c::csv_parse(s2c::read_file(out + "/report/exploit_symmetric.csv"));
    ASSERT_GT(erows.size(), 1u);
    std::set<std::string> members;
    for (size_t k = 1; k < erows.size(); ++k) members.insert(erows[k][0] + "/" + erows[k][1]);
    EXPECT_EQ(int(members.size()), players) << "a best response per (method, seed)";
  }

  // A rerun is served from the cache, and gives the same games.
  const std::string before = s2c::read_file(out + "/tournament/symmetric/games.csv");
  r = run("experiment --quiet --no-video --config " + cfg + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("(cached)"), std::string::npos);
  int cached = 0;
  for (size_t p = r.out.find("(cached)"); p != std::string::npos; p = r.out.find("(cached)", p + 1)) ++cached;
  EXPECT_EQ(cached, 10) << r.out;  // stage 1, five stage-2 runs, tournament, transfer, unseen table, best responses
  EXPECT_EQ(s2c::read_file(out + "/tournament/symmetric/games.csv"), before);

  // A setting of a robot model the planar stages do not simulate (the
  // walker's) redoes only the transfer, which walks the go2.
  r = run("experiment --quiet --no-video --config " + cfg + " --out " + out +
          " --set sim.robots.go2walk.residual_scale=0.2");
  ASSERT_EQ(r.code, 0) << r.out;
  cached = 0;
  for (size_t p = r.out.find("(cached)"); p != std::string::npos; p = r.out.find("(cached)", p + 1)) ++cached;
  EXPECT_EQ(cached, 9) << r.out;  // all but the transfer
  {
    const size_t at = r.out.find("transfer: symmetric");
    ASSERT_NE(at, std::string::npos) << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_EQ(line.find("(cached)"), std::string::npos) << "the transfer was not redone: " << line;
  }
}

// experiment.jobs: stage-2 runs and best responses trained two at a time in
// one process give the same bytes as one at a time (each run keeps its own
// train.ppo.threads; two threads here, so the runs also share the networks'
// thread pool).
TEST(Experiment, RunsAtOnceGiveTheSameBytesAsOneAtATime) {
  const std::string cfg = std::string(S2C_SOURCE_DIR) + "/tests/mpi/tiny-experiment.yaml";
  const std::string sets =
      " --set experiment.seeds=[1,2] --set train.ppo.threads=2 --set experiment.exploit_budget=2"
      " --set experiment.exploit_games=4 --set experiment.unseen=[]";
  std::map<int, std::string> out;
  for (int jobs : {1, 2}) {
    out[jobs] = (fs::temp_directory_path() / ("s2c_experiment_jobs" + std::to_string(jobs))).string();
    fs::remove_all(out[jobs]);
    auto r = run("experiment --no-video --config " + cfg + " --out " + out[jobs] + sets +
                 " --set experiment.jobs=" + std::to_string(jobs));
    ASSERT_EQ(r.code, 0) << r.out;
  }
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(out[1])) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), out[1]).string(), name = e.path().filename().string();
    const bool stage2 = rel.rfind("stage2/", 0) == 0, exploit = rel.rfind("exploit/", 0) == 0;
    if (!((stage2 || exploit) && (name == "final.ckpt" || name == "selected.ckpt" || name == "games.csv")) &&
        rel != "tournament/symmetric/games.csv" && rel != "report/table.csv" && rel != "report/exploit_symmetric.csv")
      continue;
    ASSERT_TRUE(fs::exists(out[2] + "/" + rel)) << rel;
    EXPECT_EQ(s2c::read_file(e.path().string()), s2c::read_file(out[2] + "/" + rel)) << rel;
    ++compared;
  }
  // 6 stage-2 checkpoints (3 runs), 3 best responses' evaluation games and
  // checkpoints, the tournament and two report tables.
  EXPECT_GE(compared, 6 + 3 + 3);
}

// Scripted opponents cannot drive a go2: a go2 config that asks for an
// unseen-opponent table is refused before anything is written.
TEST(Experiment, UnseenOpponentsOnAGo2ConfigAreAConfigError) {
  const std::string cfg = std::string(S2C_SOURCE_DIR) + "/assets/experiments/asymmetric-go2.yaml";
  const std::string out = testing::TempDir() + "/s2c_experiment_unseen_go2";
  fs::remove_all(out);
  auto r = run("experiment --quiet --no-video --config " + cfg + " --out " + out + " --set 'experiment.unseen=[rush]'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("experiment.unseen = 'rush'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("go2 cannot"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line: " << r.out;
  EXPECT_FALSE(fs::exists(out));
}

// `s2c plan` on the quick config: it measures (three small experiments),
// saves the profile, and predicts every stage; more nodes never take longer;
// the saved profile gives the same prediction without measuring; bad input is
// one line naming the file or flag, exit 2.
TEST(Plan, MeasuresTheQuickConfigAndPredictsEveryStage) {
  const fs::path dir = fs::temp_directory_path() / "s2c_plan_quick";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cfg = std::string(S2C_SOURCE_DIR) + "/assets/experiments/symmetric-planar-quick.yaml";
  const std::string prof = (dir / "profile.json").string();
  auto r = run("plan --config " + cfg + " --nodes 1 4 --cores 2 --save-profile " + prof + " --work-dir " +
               (dir / "work").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(dir / "work")) << "the measuring runs are removed";
  ASSERT_TRUE(fs::exists(prof));
  for (const char* stage : {"stage 1", "stage 2", "tournament: symmetric", "transfer: symmetric",
                            "unseen: symmetric", "best responses: symmetric", "report"})
    EXPECT_NE(r.out.find("\n  " + std::string(stage) + " "), std::string::npos) << stage << "\n" << r.out;
  EXPECT_EQ(r.out.find("no cost in the profile"), std::string::npos) << r.out;
  // The totals row: "  total   A   B" (1 and 4 nodes), each "N s|min|h".
  auto totals = [](const std::string& out) {
    std::vector<double> v;
    const size_t at = out.rfind("\n  total ");
    if (at == std::string::npos) return v;
    std::istringstream in(out.substr(at + 8, out.find('\n', at + 1) - at - 8));
    double x;
    std::string unit;
    while (in >> x >> unit) v.push_back(x * (unit == "h" ? 3600 : unit == "min" ? 60 : 1));
    return v;
  };
  const auto t = totals(r.out);
  ASSERT_EQ(t.size(), 2u) << r.out;
  EXPECT_GT(t[0], 0);
  EXPECT_LE(t[1], t[0]) << "4 nodes predicted slower than 1";

  auto again = run("plan --config " + cfg + " --nodes 1 4 --cores 2 --profile " + prof);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(again.out.find("measured on this machine"), std::string::npos) << "a profile skips the measuring";
  EXPECT_EQ(totals(again.out), t);

  {
    std::ofstream(dir / "bad.json") << "{\"format\": \"s2c plan profile 1\", \"stages\": {\"report\": {\"fixed_s\": \"x\"}}}";
  }
  auto bad = run("plan --config " + cfg + " --profile " + (dir / "bad.json").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("bad.json"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("stages.report.fixed_s"), std::string::npos) << bad.out;
  auto nodes = run("plan --config " + cfg + " --profile " + prof + " --nodes 0");
  EXPECT_EQ(nodes.code, 2) << nodes.out;
  EXPECT_NE(nodes.out.find("--nodes"), std::string::npos) << nodes.out;
}
