// Win and safe rates, seat breakdown, mean ± std over seeds, the win-rate
// matrix and exploitability, on hand-made games whose numbers are worked out
// in the comments.
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.h"
#include "training/eval/aggregate.h"
#include "training/eval/exploitability.h"

using namespace s2c;
using namespace s2c::eval;

namespace {

GameRecord game(Player row, Player col, int seat, int ep, Side winner, Side fault = Side::none, bool rv = false,
                bool cv = false, int64_t ri = 0, int64_t ci = 0) {
  GameRecord g;
  g.row = row;
  g.col = col;
  g.row_seat = seat;
  g.episode = ep;
  g.winner = winner;
  g.fault = fault;
  g.cause = fault != Side::none ? "contact" : winner == Side::none ? "time_out" : "touchdown";
  g.row_violation = rv;
  g.col_violation = cv;
  g.row_interventions = ri;
  g.col_interventions = ci;
  g.steps = 100;
  return g;
}

const Player A0{"a", 0}, A1{"a", 1}, B0{"b", 0};

// The hand-made table:
//   A0 (row) vs B0: seat 0: A0 wins twice; seat 1: A0 loses by its own
//                   violation, then a draw.                 A0: W W L D
//   B0 (row) vs A1: B0 in seat 0 (A1 in seat 1): B0 wins twice, A1 at fault;
//                   B0 in seat 1 (A1 in seat 0): A1 wins, B0 had a violation
//                   but the game went on to a touchdown.     A1: L L W
//   A0 (row) vs A1: A0 wins twice (same method: not in WR/SR by default).
std::vector<GameRecord> hand_games() {
  return {
      game(A0, B0, 0, 0, Side::row, Side::none, false, false, 4, 0),
      game(A0, B0, 0, 1, Side::row, Side::none, false, false, 2, 0),
      game(A0, B0, 1, 0, Side::col, Side::row, true, false, 0, 0),
      game(A0, B0, 1, 1, Side::none, Side::none, false, false, 2, 0),
      game(B0, A1, 0, 0, Side::row, Side::col, false, true),
      game(B0, A1, 0, 1, Side::row, Side::col, false, true),
      game(B0, A1, 1, 0, Side::col, Side::none, true, false),
      game(A0, A1, 0, 0, Side::row),
      game(A0, A1, 1, 0, Side::row),
  };
}

}  // namespace

TEST(Aggregate, MeanStdIsSampleStdOverFiniteValues) {
  auto m = mean_std({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.std, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_EQ(m.n, 4);
  auto one = mean_std({0.3, kNaN});
  EXPECT_DOUBLE_EQ(one.mean, 0.3);
  EXPECT_DOUBLE_EQ(one.std, 0.0);
  EXPECT_EQ(one.n, 1);
  EXPECT_TRUE(std::isnan(mean_std({}).mean));
}

TEST(Aggregate, PairTableSeesEveryGameFromBothSides) {
  auto t = build_pair_table(hand_games());
  ASSERT_EQ(t.size(), 3);
  EXPECT_EQ(t.methods, (std::vector<std::string>{"a", "b"}));
  const int a0 = t.index_of(A0), a1 = t.index_of(A1), b0 = t.index_of(B0);
  // A1 sat in seat 1 against B0 twice (lost both by its own fault), in seat 0 once (won).
  EXPECT_EQ(t.cell(a1, b0, 1).games, 2);
  EXPECT_EQ(t.cell(a1, b0, 1).losses, 2);
  EXPECT_EQ(t.cell(a1, b0, 1).own_fault, 2);
  EXPECT_EQ(t.cell(a1, b0, 0).wins, 1);
  EXPECT_EQ(t.cell(b0, a1, 0).wins, 2);
  EXPECT_EQ(t.cell(b0, a1, 0).opp_fault, 2);
  EXPECT_EQ(t.cell(b0, a1, 1).safe, 0);
  EXPECT_EQ(t.pair(a0, b0).draws, 1);
  EXPECT_EQ(t.pair(b0, a0).draws, 1);
  EXPECT_EQ(t.pair(a0, b0).interventions, 8);
  // Seat balance: in every cell, i's seat-s games are j's seat-(1-s) games.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int s = 0; s < 2; ++s) {
        EXPECT_EQ(t.cell(i, j, s).games, t.cell(j, i, 1 - s).games);
        EXPECT_EQ(t.cell(i, j, s).wins, t.cell(j, i, 1 - s).losses);
      }
}

TEST(Aggregate, WinAndSafeRatesOnTheHandMadeTable) {
  auto a = aggregate(hand_games());
  ASSERT_EQ(a.players.size(), 3u);
  ASSERT_EQ(a.methods.size(), 2u);
  EXPECT_EQ(a.games, 9);
  const auto &pa0 = a.players[0], &pa1 = a.players[1], &pb0 = a.players[2];
  ASSERT_EQ(pa0.player, A0);
  ASSERT_EQ(pb0.player, B0);
  // A0 against method b: W W L D -> (2 + 1/2) / 4.
  EXPECT_DOUBLE_EQ(pa0.all.win_rate, 0.625);
  EXPECT_EQ(pa0.all.counts.games, 4);  // the games against A1 are not counted
  EXPECT_DOUBLE_EQ(pa0.all.safe_rate, 0.75);
  EXPECT_DOUBLE_EQ(pa0.all.draw_rate, 0.25);
  EXPECT_DOUBLE_EQ(pa0.all.win_share, 0.5);
  EXPECT_DOUBLE_EQ(pa0.all.own_fault_rate, 0.25);
  EXPECT_DOUBLE_EQ(pa0.all.interventions, 2.0);  // (4 + 2 + 0 + 2) / 4
  // Seats: A0 won both games in seat 0; lost and drew in seat 1.
  EXPECT_DOUBLE_EQ(pa0.seat[0].win_rate, 1.0);
  EXPECT_DOUBLE_EQ(pa0.seat[1].win_rate, 0.25);
  EXPECT_DOUBLE_EQ(pa0.seat[1].safe_rate, 0.5);
  // A1: L L W -> 1/3; safe in 1 of 3.
  EXPECT_DOUBLE_EQ(pa1.all.win_rate, 1.0 / 3);
  EXPECT_DOUBLE_EQ(pa1.all.safe_rate, 1.0 / 3);
  EXPECT_DOUBLE_EQ(pa1.seat[0].win_rate, 1.0);
  EXPECT_DOUBLE_EQ(pa1.seat[1].win_rate, 0.0);
  // B0 against method a, 7 games: L L W D (vs A0) + W W L (vs A1) -> (3 + 1/2) / 7.
  EXPECT_DOUBLE_EQ(pb0.all.win_rate, 0.5);
  EXPECT_DOUBLE_EQ(pb0.all.safe_rate, 6.0 / 7);
  EXPECT_DOUBLE_EQ(pb0.all.opp_fault_rate, 3.0 / 7);  // A0 once, A1 twice
  // Seat 0 for B0: vs A0 (then in seat 1): W D; vs A1: W W -> 3.5 / 4.
  EXPECT_DOUBLE_EQ(pb0.seat[0].win_rate, 0.875);
  // Method a: mean and sample std over its two seeds.
  const auto& ma = a.methods[0];
  EXPECT_EQ(ma.method, "a");
  EXPECT_EQ(ma.seeds, 2);
  EXPECT_NEAR(ma.all.win_rate.mean, (0.625 + 1.0 / 3) / 2, 1e-12);
  EXPECT_NEAR(ma.all.win_rate.std, std::abs(0.625 - 1.0 / 3) / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(ma.all.safe_rate.mean, (0.75 + 1.0 / 3) / 2, 1e-12);
  EXPECT_NEAR(ma.all.safe_rate.std, std::abs(0.75 - 1.0 / 3) / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(ma.seat[0].win_rate.mean, 1.0, 1e-12);
  EXPECT_NEAR(ma.seat[1].win_rate.mean, 0.125, 1e-12);
  EXPECT_EQ(ma.all.counts.games, 7);
  const auto& mb = a.methods[1];
  EXPECT_EQ(mb.seeds, 1);
  EXPECT_DOUBLE_EQ(mb.all.win_rate.mean, 0.5);
  EXPECT_DOUBLE_EQ(mb.all.win_rate.std, 0.0);

  // With same-method games counted, A0 also meets A1 (2 wins): mean over the
  // opponent methods a (1.0) and b (0.625).
  auto s = aggregate(hand_games(), AggregateOptions{true});
  EXPECT_DOUBLE_EQ(s.players[0].all.win_rate, (1.0 + 0.625) / 2);
  EXPECT_EQ(s.players[0].all.counts.games, 6);
}

TEST(Aggregate, WinRateMatrixAveragesSeedPairs) {
  auto a = aggregate(hand_games());
  const auto& w = a.matrix;
  ASSERT_EQ(w.methods.size(), 2u);
  // a vs b: seed pairs (A0, B0) 0.625 and (A1, B0) 1/3.
  EXPECT_NEAR(w.win_rate[0][1], (0.625 + 1.0 / 3) / 2, 1e-12);
  EXPECT_NEAR(w.win_rate[1][0], (0.375 + 2.0 / 3) / 2, 1e-12);
  EXPECT_NEAR(w.win_rate[0][1] + w.win_rate[1][0], 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(w.win_rate[0][0], 0.5);  // a against itself, from both sides
  EXPECT_TRUE(std::isnan(w.win_rate[1][1]));
  EXPECT_EQ(w.games[0][1], 7);
  EXPECT_EQ(w.games[1][0], 7);
  EXPECT_EQ(w.games[0][0], 2);
  EXPECT_NEAR(w.draw_rate[0][1], (0.25 + 0) / 2, 1e-12);
}

TEST(Aggregate, BalancedRoundRobinWinRatesAverageOneHalf) {
  // With draws counted one half, every game gives its two players 1 point in
  // total, so in a round robin with equal cells the WRs average 50 % (as the
  // paper's Table I columns do).
  auto games = test::synthetic_games(test::paper_like_methods(), 3, 4, true, 5);
  auto a = aggregate(games);
  double sum = 0;
  for (const auto& m : a.methods) sum += m.all.win_rate.mean;
  EXPECT_NEAR(sum / a.methods.size(), 0.5, 1e-12);
  for (const auto& m : a.methods) {
    EXPECT_GE(m.all.safe_rate.mean, 0.0);
    EXPECT_LE(m.all.safe_rate.mean, 1.0);
    EXPECT_EQ(m.seeds, 3);
    // Each seed played every other-method seed 4 times per seat.
    EXPECT_EQ(m.all.counts.games, 3 * 8 * 3 * 2 * 4);
    EXPECT_EQ(m.seat[0].counts.games, m.seat[1].counts.games);
  }
}

TEST(Exploitability, HandMadeMatrix) {
  // wins[i][j]: games i won against j; 10 games per pair (the rest draws).
  std::vector<std::vector<int64_t>> wins = {{0, 6, 2}, {3, 0, 5}, {8, 1, 0}};
  std::vector<std::vector<int64_t>> games = {{0, 10, 10}, {10, 0, 10}, {10, 10, 0}};
  auto x = exploitability(wins, games);
  ASSERT_EQ(x.size(), 3u);
  // Player 0: J(1, 0) = (3 - 6)/10 = -0.3, J(2, 0) = (8 - 2)/10 = 0.6.
  EXPECT_DOUBLE_EQ(x[0].value, 0.6);
  EXPECT_EQ(x[0].by, 2);
  EXPECT_EQ(x[0].games, 10);
  // Player 1: J(0, 1) = 0.3, J(2, 1) = -0.4.
  EXPECT_DOUBLE_EQ(x[1].value, 0.3);
  EXPECT_EQ(x[1].by, 0);
  // Player 2: J(0, 2) = -0.6, J(1, 2) = 0.4.
  EXPECT_DOUBLE_EQ(x[2].value, 0.4);
  EXPECT_EQ(x[2].by, 1);
  // A player that beats everyone has a negative exploitability; one that met
  // nobody has none.
  auto y = exploitability({{0, 9, 0}, {1, 0, 0}, {0, 0, 0}}, {{0, 10, 0}, {10, 0, 0}, {0, 0, 0}});
  EXPECT_DOUBLE_EQ(y[0].value, -0.8);
  EXPECT_DOUBLE_EQ(y[1].value, 0.8);
  EXPECT_TRUE(std::isnan(y[2].value));
  EXPECT_EQ(y[2].by, -1);
}

TEST(Exploitability, FromGamesPerSeedThenMeanStd) {
  auto t = build_pair_table(hand_games());
  auto x = exploitability(t);
  // A0: J(A1, A0) = (0 - 2)/2 = -1; J(B0, A0) = (1 - 2)/4 = -0.25 -> -0.25 by B0.
  EXPECT_DOUBLE_EQ(x.player[0].value, -0.25);
  EXPECT_EQ(t.players[x.player[0].by], B0);
  // A1: J(A0, A1) = (2 - 0)/2 = 1; J(B0, A1) = (2 - 1)/3 -> 1 by A0.
  EXPECT_DOUBLE_EQ(x.player[1].value, 1.0);
  EXPECT_EQ(t.players[x.player[1].by], A0);
  // B0: J(A0, B0) = (2 - 1)/4 = 0.25; J(A1, B0) = (1 - 2)/3 -> 0.25 by A0.
  EXPECT_DOUBLE_EQ(x.player[2].value, 0.25);
  EXPECT_EQ(t.players[x.player[2].by], A0);
  ASSERT_EQ(x.method.size(), 2u);
  EXPECT_DOUBLE_EQ(x.method[0].mean, 0.375);
  EXPECT_NEAR(x.method[0].std, 1.25 / std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(x.method[1].mean, 0.25);
  EXPECT_DOUBLE_EQ(x.method[1].std, 0.0);
}
