// Two runs compared (training/eval/compare.h): identical runs agree with no
// flip; an independent redraw of the same pool disagrees only within noise; a
// pair of methods whose strengths are swapped between the runs is a
// contradiction, and so is the S2C claim it decides; a close pair that swaps
// is a flip within noise; runs with other methods are an InputError.
#include <gtest/gtest.h>

#include "backend/base/error.h"
#include "synthetic.h"
#include "training/eval/compare.h"

using namespace s2c;
using namespace s2c::eval;

namespace {

GameEvaluation eval_games(std::vector<GameRecord> games) {
  GameResults r;
  r.game = "asymmetric";
  r.games = std::move(games);
  ReportOptions o;
  o.bootstrap.replicates = 300;
  o.bootstrap.seed = 5;
  o.elo.anchor = EloAnchor::mean;
  o.figures = false;
  return evaluate(r, o);
}

GameEvaluation eval_of(const std::vector<test::SynthMethod>& ms, int seeds, uint64_t seed) {
  return eval_games(test::synthetic_games(ms, seeds, 6, false, seed));
}

// The same games with two methods' names exchanged.
std::vector<GameRecord> swap_names(std::vector<GameRecord> games, const std::string& x, const std::string& y) {
  auto sw = [&](Player& p) {
    if (p.method == x) p.method = y;
    else if (p.method == y) p.method = x;
  };
  for (auto& g : games) {
    sw(g.row);
    sw(g.col);
  }
  return games;
}

std::vector<test::SynthMethod> pool(double s2c, double et, double cpo, double lag) {
  return {{"s2c", s2c, 0.05}, {"et", et, 0.2}, {"cpo", cpo, 0.3}, {"lag", lag, 0.3}, {"et+f", 0, 0.05}};
}

const OrderFlip* flip_of(const GameCompare& g, const std::string& x, const std::string& y) {
  for (const auto& f : g.flips)
    if ((f.above_a == x && f.above_b == y) || (f.above_a == y && f.above_b == x)) return &f;
  return nullptr;
}

const ClaimCompare* claim_of(const GameCompare& g, const std::string& id) {
  for (const auto& c : g.claims)
    if (c.id == id) return &c;
  return nullptr;
}

}  // namespace

TEST(Compare, IdenticalRunsAgreeWithoutFlips) {
  const auto a = eval_of(pool(150, 40, -60, -80), 5, 11);
  const auto g = compare_runs(a, a, "b");
  EXPECT_EQ(g.contradictions, 0);
  EXPECT_TRUE(g.flips.empty());
  EXPECT_EQ(g.differing, 0);
  ASSERT_EQ(g.methods.size(), 5u);
  for (const auto& m : g.methods) {
    EXPECT_EQ(m.rank_a, m.rank_b) << m.method;
    EXPECT_TRUE(m.elo.tested);
    // The same replicates on both sides: A − B is exactly 0.
    EXPECT_DOUBLE_EQ(m.elo.diff.lo, 0.0) << m.method;
    EXPECT_DOUBLE_EQ(m.elo.diff.hi, 0.0) << m.method;
  }
  ASSERT_FALSE(g.claims.empty());
  for (const auto& c : g.claims) EXPECT_EQ(c.agreement, ClaimCompare::Agreement::agree) << c.id;
  const std::string md = compare_markdown({g}, "native", "portable");
  EXPECT_NE(md.find("agree within seed-level noise"), std::string::npos) << md;
  EXPECT_NE(md.find("| S2C | 5 / 5 |"), std::string::npos) << md;
}

TEST(Compare, AnIndependentRedrawDiffersOnlyWithinNoise) {
  // The same strengths, other games and other per-seed strengths: the
  // ratings move, but no method differs beyond the intervals and nothing
  // contradicts. S2C is 190 Elo clear, so the S2C-first claim holds in both.
  const auto a = eval_of(pool(150, -40, -60, -80), 6, 21);
  const auto b = eval_of(pool(150, -40, -60, -80), 6, 22);
  const auto g = compare_runs(a, b, "b");
  EXPECT_EQ(g.contradictions, 0);
  EXPECT_EQ(g.differing, 0);
  bool moved = false;
  for (const auto& m : g.methods) moved |= m.elo.a != m.elo.b;
  EXPECT_TRUE(moved);
  const auto* c = claim_of(g, "elo_first");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->a, Verdict::holds);
  EXPECT_EQ(c->agreement, ClaimCompare::Agreement::agree);
}

TEST(Compare, SwappedStrengthsAreAContradictionAndACloseSwapIsNoise) {
  // Run B is run A with the names of S2C and ET exchanged (200 Elo apart):
  // both runs are sure of opposite orders. CPO and Lag are equally strong and
  // exchanged too: their flip is within noise.
  const auto games = test::synthetic_games(pool(150, -50, -70, -70), 6, 6, false, 31);
  const auto a = eval_games(games);
  const auto b = eval_games(swap_names(swap_names(games, "s2c", "et"), "cpo", "lag"));
  const auto g = compare_runs(a, b, "b");
  const auto* big = flip_of(g, "s2c", "et");
  ASSERT_NE(big, nullptr);
  EXPECT_EQ(big->above_a, "s2c");
  EXPECT_TRUE(big->contradiction);
  EXPECT_GT(big->ci_a.lo, 0);
  EXPECT_LT(big->ci_b.hi, 0);
  const auto* close = flip_of(g, "cpo", "lag");
  ASSERT_NE(close, nullptr);
  EXPECT_FALSE(close->contradiction);
  // S2C and ET each differ between the runs beyond their intervals.
  for (const auto& m : g.methods) {
    if (m.method == "s2c" || m.method == "et") {
      EXPECT_TRUE(m.elo.differs) << m.method;
    }
  }
  const auto* c = claim_of(g, "elo_first");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->a, Verdict::holds);
  EXPECT_EQ(c->b, Verdict::fails);
  EXPECT_EQ(c->agreement, ClaimCompare::Agreement::contradict);
  EXPECT_GE(g.contradictions, 2);
  const std::string md = compare_markdown({g}, "A", "B");
  EXPECT_NE(md.find("contradict each other"), std::string::npos) << md;
  EXPECT_NE(md.find("within noise"), std::string::npos) << md;
}

TEST(Compare, OneSeedIsNeverTested) {
  const auto a = eval_of(pool(150, -50, -60, -80), 1, 41);
  const auto b = eval_of(pool(-50, 150, -80, -60), 1, 42);
  const auto g = compare_runs(a, b, "b");
  EXPECT_EQ(g.contradictions, 0);  // nothing is sure with one seed
  EXPECT_FALSE(g.flips.empty());
  for (const auto& m : g.methods) EXPECT_FALSE(m.elo.tested);
  EXPECT_NE(compare_markdown({g}, "A", "B").find("not tested"), std::string::npos);
}

TEST(Compare, OtherMethodsAreAnInputErrorNamingTheRun) {
  const auto a = eval_of(pool(150, -50, -60, -80), 2, 51);
  auto ms = pool(150, -50, -60, -80);
  ms.pop_back();
  const auto b = eval_of(ms, 2, 52);
  try {
    compare_runs(a, b, "runs/b/tournament/asymmetric/games.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("runs/b/tournament/asymmetric/games.csv"), std::string::npos) << w;
    EXPECT_NE(w.find("et+f"), std::string::npos) << w;
  }
}
