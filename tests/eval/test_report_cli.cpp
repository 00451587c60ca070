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
