// The report end to end on synthetic tournaments (both games, curves): every
// file exists, every table cell is filled, rates are in [0, 1], Elo finite,
// the PNGs are real images; plus the clear failure when gnuplot is missing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "synthetic.h"
#include "training/eval/plots.h"
#include "training/eval/report.h"

using namespace s2c;
using namespace s2c::eval;

namespace {

std::vector<TrainingCurve> synthetic_curves(uint64_t seed) {
  std::vector<TrainingCurve> out;
  Rng rng(seed);
  for (const char* m : {"s2c", "et", "nom", "cpo", "lag"})
    for (int s = 0; s < 3; ++s) {
      TrainingCurve c{m, s, "synthetic", {}};
      const double rate = 0.5 + rng.uniform();
      for (int it = 0; it <= 40; ++it) {
        const double x = it * 25000.0;
        const double prog = 1 - std::exp(-rate * it / 15.0);
        c.points.push_back({it, x, prog * 10, 0.2 + 0.5 * prog + rng.normal(0, 0.02),
                            0.5 + 0.4 * prog + rng.normal(0, 0.02)});
      }
      out.push_back(c);
    }
  return out;
}

ReportInput synthetic_input() {
  ReportInput in;
  in.title = "Synthetic report";
  in.setup = "Config: synthetic (test). Command: `test_eval`. Time: none.";
  GameResults sym{"symmetric", test::synthetic_games(test::paper_like_methods(), 3, 6, true, 1), synthetic_curves(2),
                  "synthetic-sym.csv"};
  GameResults asym{"asymmetric", test::synthetic_games(test::paper_like_methods(), 3, 6, false, 3), {},
                   "synthetic-asym.csv"};
  in.results = {sym, asym};
  return in;
}

ReportOptions fast_options() {
  ReportOptions o;
  o.bootstrap.replicates = 100;
  o.bootstrap.seed = 9;
  return o;
}

struct Png {
  bool ok = false;
  uint32_t w = 0, h = 0;
  uintmax_t bytes = 0;
};
Png png_info(const std::string& path) {
  Png p;
  std::string s = read_file(path);
  p.bytes = s.size();
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (s.size() < 33 || s.compare(0, 8, std::string(reinterpret_cast<const char*>(sig), 8)) != 0 ||
      s.compare(12, 4, "IHDR") != 0)
    return p;
  auto be32 = [&](size_t o) {
    return (uint32_t(uint8_t(s[o])) << 24) | (uint32_t(uint8_t(s[o + 1])) << 16) |
           (uint32_t(uint8_t(s[o + 2])) << 8) | uint32_t(uint8_t(s[o + 3]));
  };
  p.w = be32(16);
  p.h = be32(20);
  p.ok = s.compare(s.size() - 8, 4, "IEND") == 0;
  return p;
}

}  // namespace

TEST(Report, EndToEndOnSyntheticGames) {
  ASSERT_TRUE(gnuplot_available()) << "gnuplot is needed (Debian package gnuplot-nox)";
  test::ScratchDir dir_scratch("report");
  const std::string& dir = dir_scratch.path;
  auto out = write_report(synthetic_input(), fast_options(), dir);
  ASSERT_EQ(out.evaluations.size(), 2u);

  const std::vector<std::string> files = {
      "report.md", "table.csv", "table.tex", "matrix_symmetric.csv", "methods_symmetric.csv", "players_symmetric.csv",
      "matrix_asymmetric.csv", "methods_asymmetric.csv", "players_asymmetric.csv"};
  for (const auto& f : files) EXPECT_TRUE(file_exists(dir + "/" + f)) << f;
  const std::vector<std::string> pngs = {
      "winrate_matrix_symmetric", "elo_symmetric", "exploitability_symmetric", "pareto_symmetric",
      "training_curves_symmetric", "winrate_matrix_asymmetric", "elo_asymmetric", "exploitability_asymmetric",
      "pareto_asymmetric"};
  for (const auto& f : pngs) {
    const std::string p = dir + "/figures/" + f + ".png";
    ASSERT_TRUE(file_exists(p)) << p;
    auto info = png_info(p);
    EXPECT_TRUE(info.ok) << p << " is not a complete PNG";
    EXPECT_GE(info.w, 500u) << p;
    EXPECT_GE(info.h, 400u) << p;
    EXPECT_LE(info.w, 3000u) << p;
    EXPECT_GT(info.bytes, 8000u) << p;
    EXPECT_TRUE(file_exists(dir + "/figures/" + f + ".gp")) << "the script that drew " << f;
    EXPECT_TRUE(file_exists(dir + "/figures/" + f + ".dat"));
  }
  EXPECT_FALSE(file_exists(dir + "/figures/training_curves_asymmetric.png"));  // no logs given
  for (const auto& e : std::filesystem::directory_iterator(dir + "/figures"))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();

  // table.csv: every cell filled, rates in [0, 1], Elo finite.
  auto rows = csv_parse(read_file(dir + "/table.csv"));
  ASSERT_EQ(rows.size(), 1u + 2 * 9);
  const auto& h = rows[0];
  for (size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), h.size());
    for (size_t c = 0; c < h.size(); ++c) {
      EXPECT_FALSE(rows[r][c].empty()) << "row " << r << " column " << h[c];
      const std::string& name = h[c];
      if (name == "wr_mean" || name == "wr_std" || name == "sr_mean" || name == "sr_std" ||
          name == "draw_rate_mean" || name == "paper_wr_mean" || name == "paper_sr_mean") {
        const double v = std::stod(rows[r][c]);
        EXPECT_GE(v, 0.0) << name;
        EXPECT_LE(v, 1.0) << name;
      }
      if (name == "elo" || name == "elo_lo" || name == "elo_hi") {
        EXPECT_TRUE(std::isfinite(std::stod(rows[r][c])));
      }
    }
    EXPECT_LE(std::stod(rows[r][12]), std::stod(rows[r][11]));  // elo_lo <= elo
    EXPECT_GE(std::stod(rows[r][13]), std::stod(rows[r][11]));  // elo_hi >= elo
  }
  EXPECT_EQ(h[11], "elo");

  // players / methods CSVs: every cell filled.
  for (const char* f : {"players_symmetric.csv", "methods_asymmetric.csv", "matrix_symmetric.csv"}) {
    auto t = csv_parse(read_file(dir + "/" + f));
    ASSERT_GT(t.size(), 1u) << f;
    for (size_t r = 1; r < t.size(); ++r)
      for (size_t c = 0; c < t[0].size(); ++c)
        EXPECT_FALSE(t[r][c].empty()) << f << " row " << r << " column " << t[0][c];
  }

  // report.md: the sections, no missing values in the main table, the paper beside ours.
  const std::string md = read_file(dir + "/report.md");
  for (const char* s : {"# Synthetic report", "## Setup", "Config: synthetic (test).", "## Results (Table I analogue)",
                        "## Symmetric game", "## Asymmetric game", "### Elo", "### Empirical exploitability",
                        "### Filtered ablation", "### By seat", "WR as attacker", "### Win-rate matrix",
                        "### Per seed", "## Figures", "figures/winrate_matrix_symmetric.png",
                        "figures/training_curves_symmetric.png", "## Reading the numbers", "ranks first by Elo",
                        "76.5 ± 2.0", "77.5 ± 2.8", "139 (1st)", "ET → ET\u2020", "S2C is "})
    EXPECT_NE(md.find(s), std::string::npos) << "report.md lacks: " << s;
  {
    const size_t a = md.find("## Results (Table I analogue)"), b = md.find("## Asymmetric game");
    ASSERT_NE(a, std::string::npos);
    ASSERT_NE(b, std::string::npos);
    const std::string table = md.substr(a, b - a);
    EXPECT_EQ(table.find("| \u2013 |"), std::string::npos) << "an empty cell in the main table:\n" << table;
  }
  EXPECT_EQ(md.find("nan"), std::string::npos);
  EXPECT_EQ(md.find("inf"), std::string::npos);

  // table.tex: booktabs, both games, every method.
  const std::string tex = read_file(dir + "/table.tex");
  for (const char* s : {"\\toprule", "\\midrule", "\\bottomrule", "Asymmetric game", "Symmetric game", "S2C",
                        "Lag\\dag{}", "\\textbf{"})
    EXPECT_NE(tex.find(s), std::string::npos) << "table.tex lacks: " << s;
  EXPECT_EQ(tex.find("--"), std::string::npos);  // no empty cells

  // The same inputs give the same texts (the report is a function of the data).
  test::ScratchDir dir2_scratch("report2");
  const std::string& dir2 = dir2_scratch.path;
  auto o = fast_options();
  o.figures = false;
  o.bootstrap.threads = 1;
  write_report(synthetic_input(), o, dir2);
  EXPECT_EQ(read_file(dir2 + "/table.csv"), read_file(dir + "/table.csv"));
  EXPECT_FALSE(file_exists(dir2 + "/figures"));
}

TEST(Report, EvaluationNumbersAreConsistent) {
  auto in = synthetic_input();
  auto e = evaluate(in.results[0], fast_options());
  ASSERT_EQ(e.table.methods.size(), 9u);
  EXPECT_EQ(e.table.methods[0], "s2c");
  for (size_t m = 0; m < e.agg.methods.size(); ++m) {
    const auto& ms = e.agg.methods[m];
    EXPECT_EQ(ms.seeds, 3);
    for (const MeanStd* v : {&ms.all.win_rate, &ms.all.safe_rate, &ms.seat[0].win_rate, &ms.seat[1].safe_rate}) {
      EXPECT_GE(v->mean, 0.0);
      EXPECT_LE(v->mean, 1.0);
      EXPECT_GE(v->std, 0.0);
    }
    EXPECT_TRUE(std::isfinite(e.elo.method_rating[m]));
    EXPECT_TRUE(std::isfinite(e.expl.method[m].mean));
    // Filtered players intervene, the others do not.
    if (is_filtered_variant(ms.method) || ms.method == "s2c") {
      EXPECT_GT(ms.all.interventions.mean, 0.0);
    } else {
      EXPECT_EQ(ms.all.interventions.mean, 0.0);
    }
  }
  // The synthetic S2C is the strongest and the safest.
  EXPECT_EQ(std::max_element(e.elo.method_rating.begin(), e.elo.method_rating.end()) - e.elo.method_rating.begin(), 0);
  auto f = findings({e});
  EXPECT_NE(f.find("S2C ranks first by Elo"), std::string::npos) << f;
  EXPECT_NE(f.find("intervals"), std::string::npos) << f;
}

TEST(Report, BadInputAndMissingGnuplot) {
  test::ScratchDir dir_scratch("report_bad");
  const std::string& dir = dir_scratch.path;
  ReportInput none;
  EXPECT_THROW(write_report(none, fast_options(), dir), InputError);
  auto in = synthetic_input();
  in.results[1].game = "symmetric";
  EXPECT_THROW(write_report(in, fast_options(), dir), InputError);  // the same game twice
  in.results[1].game = "chess";
  EXPECT_THROW(write_report(in, fast_options(), dir), InputError);
  in = synthetic_input();
  in.results[0].games.clear();
  EXPECT_THROW(write_report(in, fast_options(), dir), InputError);

  auto o = fast_options();
  o.gnuplot = "/nonexistent/gnuplot";
  try {
    write_report(synthetic_input(), o, dir);
    FAIL() << "expected a failure without gnuplot";
  } catch (const InputError&) {
    FAIL() << "a missing tool is a runtime failure, not bad input";
  } catch (const std::runtime_error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("gnuplot-nox"), std::string::npos) << w;
    EXPECT_NE(w.find("/nonexistent/gnuplot"), std::string::npos) << w;
  }
  EXPECT_FALSE(file_exists(dir + "/report.md"));
  // render_figures on its own also says so.
  try {
    render_figures({heatmap_figure("x", "t", {"a"}, {{0.5}}, "r", "c", "v")}, dir + "/figs", "/nonexistent/gnuplot");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
  // A script gnuplot rejects: the error names the script.
  Figure broken{"broken", "plot this is not gnuplot\n", {}};
  try {
    render_figures({broken}, dir + "/figs");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.gp: gnuplot failed"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(file_exists(dir + "/figs/broken.png"));
}

// The Elo figure's error bars are the seed-level intervals (the training seed
// as the unit), not the narrower game-level ones, whenever every method has
// two seeds or more.
TEST(Report, EloFigureDrawsTheSeedLevelIntervals) {
  ASSERT_TRUE(gnuplot_available()) << "gnuplot is needed (Debian package gnuplot-nox)";
  test::ScratchDir dir_scratch("report_elo_fig");
  const std::string& dir = dir_scratch.path;
  auto out = write_report(synthetic_input(), fast_options(), dir);
  const GameEvaluation* e = nullptr;
  for (const auto& x : out.evaluations)
    if (x.game == "asymmetric") e = &x;
  ASSERT_NE(e, nullptr);
  const int s2c = int(std::find(e->table.methods.begin(), e->table.methods.end(), "s2c") - e->table.methods.begin());
  ASSERT_LT(size_t(s2c), e->table.methods.size());
  const Interval seeds = e->seeds.elo[size_t(s2c)], games = e->elo.method_ci[size_t(s2c)];
  ASSERT_GT(seeds.hi - seeds.lo, games.hi - games.lo);  // the premise: seeds spread more than games
  const std::string dat = read_file(dir + "/figures/elo_asymmetric.dat");
  const size_t at = dat.find("\"S2C\"");
  ASSERT_NE(at, std::string::npos) << dat;
  std::istringstream row(dat.substr(at + 5));
  double value = 0, colour = 0, lo = 0, hi = 0;
  row >> value >> colour >> lo >> hi;
  EXPECT_NEAR(lo, seeds.lo, 1e-3 * (1 + std::fabs(seeds.lo))) << dat;
  EXPECT_NEAR(hi, seeds.hi, 1e-3 * (1 + std::fabs(seeds.hi))) << dat;
  EXPECT_NE(read_file(dir + "/figures/elo_asymmetric.gp").find("training seeds"), std::string::npos);
}
