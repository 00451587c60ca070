// `s2c report` end to end: from games files (merged from parts) to a report
// folder; bad input is one line naming file, line, field and value, exit 2.
#include <gtest/gtest.h>

#include <filesystem>

#include "../app/cli.h"
#include "backend/base/fileio.h"
#include "synthetic.h"
#include "training/eval/games.h"

using namespace s2c;

TEST(ReportCli, BuildsTheReportFromPartialGamesFiles) {
  test::ScratchDir d_scratch("ok");
  const std::string& d = d_scratch.path;
  auto games = test::synthetic_games(test::paper_like_methods(), 2, 4, true, 8);
  std::vector<eval::GameRecord> a(games.begin(), games.begin() + games.size() / 2),
      b(games.begin() + games.size() / 2, games.end());
  eval::write_games(d + "/part0.csv", a);
  eval::write_games(d + "/part1.csv", b);
  eval::write_games(d + "/asym.csv", test::synthetic_games(test::paper_like_methods(), 2, 4, false, 9));
  write_file_atomic(d + "/setup.md", "Setup text from the caller.\n");
  const std::string h = "iteration,env_steps,mean_return,win_rate,safe_rate\n";
  write_file_atomic(d + "/train/s2c/seed0.csv", h + "0,0,0,0.1,0.5\n1,1000,1,0.6,0.8\n");
  write_file_atomic(d + "/train/s2c/seed1.csv", h + "0,0,0,0.2,0.6\n1,1000,1,0.7,0.9\n");
  auto r = test::run("report --games " + d + "/part1.csv --games symmetric=" + d + "/part0.csv --games asymmetric=" +
                     d + "/asym.csv --curves " + d + "/train --out " + d + "/report --title 'CLI test' --setup " + d +
                     "/setup.md --bootstrap 50 --seed 3");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("first by Elo"), std::string::npos) << r.out;
  for (const char* f : {"report.md", "table.csv", "table.tex", "figures/elo_symmetric.png",
                        "figures/training_curves_symmetric.png", "figures/pareto_asymmetric.png"})
    EXPECT_TRUE(file_exists(d + "/report/" + f)) << f;
  const std::string md = read_file(d + "/report/report.md");
  EXPECT_NE(md.find("# CLI test"), std::string::npos);
  EXPECT_NE(md.find("Setup text from the caller."), std::string::npos);
  EXPECT_NE(md.find(std::to_string(games.size())), std::string::npos);  // all games, merged

  // Without figures, the same tables.
  auto r2 = test::run("report --games " + d + "/part0.csv --games " + d + "/part1.csv --games asymmetric=" + d +
                      "/asym.csv --out " + d + "/report2 --bootstrap 50 --seed 3 --threads 1 --no-figures");
  ASSERT_EQ(r2.code, 0) << r2.out;
  EXPECT_EQ(read_file(d + "/report2/table.csv"), read_file(d + "/report/table.csv"));
}

TEST(ReportCli, BadInputIsOneLineAndExitTwo) {
  test::ScratchDir d_scratch("bad");
  const std::string& d = d_scratch.path;
  eval::write_games(d + "/g.csv", test::synthetic_games(test::paper_like_methods(), 1, 1, true, 1));
  std::string text = read_file(d + "/g.csv");
  text += "s2c,0,et,0,0,99,5,row,touchdown,,0,0,3,0,oops\n";
  write_file_atomic(d + "/bad.csv", text);
  const int line = test::lines(text);
  auto r = test::run("report --games " + d + "/bad.csv --out " + d + "/out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find(d + "/bad.csv:" + std::to_string(line) + ": steps = 'oops'"), std::string::npos) << r.out;

  auto m = test::run("report --games " + d + "/missing.csv --out " + d + "/out");
  EXPECT_EQ(m.code, 2) << m.out;
  EXPECT_EQ(test::lines(m.out), 1) << m.out;
  EXPECT_NE(m.out.find("missing.csv"), std::string::npos);

  auto g = test::run("report --games chess=" + d + "/g.csv --out " + d + "/out");
  EXPECT_EQ(g.code, 2) << g.out;
  EXPECT_NE(g.out.find("game = 'chess'"), std::string::npos) << g.out;

  auto a = test::run("report --games " + d + "/g.csv --elo-anchor median --out " + d + "/out");
  EXPECT_EQ(a.code, 2) << a.out;
  EXPECT_NE(a.out.find("anchor = 'median'"), std::string::npos) << a.out;

  // gnuplot missing: a runtime failure (exit 1) that says what to install.
  auto n = test::run("report --games " + d + "/g.csv --out " + d + "/out --gnuplot /nonexistent/gnuplot");
  EXPECT_EQ(n.code, 1) << n.out;
  EXPECT_NE(n.out.find("gnuplot-nox"), std::string::npos) << n.out;
  EXPECT_FALSE(file_exists(d + "/out/report.md"));
}

// `s2c compare`: an experiment folder against a games file, exit 0 when the
// runs agree within noise, 1 when they contradict, 2 for bad input (one line).
TEST(CompareCli, AgreesContradictsAndRefusesBadInput) {
  test::ScratchDir d_scratch("compare");
  const std::string& d = d_scratch.path;
  const std::vector<test::SynthMethod> ms = {{"s2c", 150, 0.05}, {"et", -50, 0.2}, {"cpo", -80, 0.3}};
  const std::vector<test::SynthMethod> swapped = {{"s2c", -50, 0.05}, {"et", 150, 0.2}, {"cpo", -80, 0.3}};
  eval::write_games(d + "/run/tournament/asymmetric/games.csv", test::synthetic_games(ms, 5, 6, false, 1));
  eval::write_games(d + "/redraw.csv", test::synthetic_games(ms, 5, 6, false, 2));
  eval::write_games(d + "/swapped.csv", test::synthetic_games(swapped, 5, 6, false, 3));

  auto ok = test::run("compare " + d + "/run " + d + "/redraw.csv --game asymmetric --label-a native --label-b "
                      "portable --out " + d + "/cmp.md --bootstrap 200");
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("asymmetric: agree within noise"), std::string::npos) << ok.out;
  const std::string md = read_file(d + "/cmp.md");
  EXPECT_NE(md.find("# native vs portable"), std::string::npos) << md;
  EXPECT_NE(md.find("| Elo native | Elo portable |"), std::string::npos) << md;

  auto bad = test::run("compare " + d + "/run " + d + "/swapped.csv --game asymmetric --bootstrap 200");
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find("**contradiction**"), std::string::npos) << bad.out;

  auto missing = test::run("compare " + d + "/run " + d + "/nothing-here --game asymmetric");
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_EQ(test::lines(missing.out), 1) << missing.out;
  EXPECT_NE(missing.out.find("nothing-here"), std::string::npos) << missing.out;

  auto few = test::run("compare " + d + "/run " + d + "/redraw.csv --game asymmetric --bootstrap 10");
  EXPECT_EQ(few.code, 2) << few.out;
  EXPECT_NE(few.out.find("replicates = '10'"), std::string::npos) << few.out;
  EXPECT_FALSE(file_exists(d + "/cmp2.md"));
}

// `s2c compare` of two run folders that ran trained best responses
// (RUN/exploit/GAME/NAME/seedK/exploit.json): the claim on them is compared
// too. Run A's S2C is the least exploitable in every seed, run B's the most.
TEST(CompareCli, ComparesTheTrainedBestResponseClaimOfRunFolders) {
  test::ScratchDir d_scratch("compare_trained");
  const std::string& d = d_scratch.path;
  const std::vector<test::SynthMethod> ms = {{"s2c", 150, 0.05}, {"et", -50, 0.2}, {"cpo", -80, 0.3}};
  auto games = test::synthetic_games(ms, 5, 6, false, 1);
  auto write_run = [&](const std::string& run, double s2c_j) {
    eval::write_games(run + "/tournament/asymmetric/games.csv", games);
    for (const auto& m : ms)
      for (int s = 0; s < 5; ++s) {
        const double j = m.name == "s2c" ? s2c_j : 0.5;
        const int n = 200, w = int(std::lround(n * (1 + j) / 2));
        const std::string est = "{\"games\": " + std::to_string(n) + ", \"wins\": " + std::to_string(w) +
                                ", \"losses\": " + std::to_string(n - w) + ", \"draws\": 0, \"j\": " +
                                std::to_string(j) + ", \"lo\": 0, \"hi\": 1}";
        write_file_atomic(run + "/exploit/asymmetric/" + m.name + "/seed" + std::to_string(s) + "/exploit.json",
                          "{\"complete\": true, \"method\": \"et\", \"budget\": 5, \"trained\": " + est +
                              ", \"untrained\": " + est + ", \"gain\": " + est + ", \"seats\": []}\n");
      }
  };
  write_run(d + "/a", 0.1);
  write_run(d + "/b", 0.9);
  auto r = test::run("compare " + d + "/a " + d + "/b --out " + d + "/cmp.md --bootstrap 200");
  EXPECT_EQ(r.code, 1) << r.out;  // holds in A, fails in B
  const std::string md = read_file(d + "/cmp.md");
  const size_t row = md.find("| S2C the lowest exploitability (trained best response)");
  ASSERT_NE(row, std::string::npos) << md;
  const std::string line = md.substr(row, md.find('\n', row) - row);
  EXPECT_NE(line.find("holds"), std::string::npos) << line;
  EXPECT_NE(line.find("**contradict**"), std::string::npos) << line;
}
