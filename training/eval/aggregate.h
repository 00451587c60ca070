// Aggregation of game records: the pair table every metric is computed from,
// win and safe rates per (method, seed) and per method (mean ± std over seeds),
// the per-seat (attacker/defender) breakdown and the win-rate matrix.
//
// Definitions (docs/EVALUATION.md has them in full):
//  - Every game is seen from both players' sides. A player's score in a game
//    is 1 for a win, ½ for a draw, 0 for a loss.
//  - WR of a (method, seed) player = mean, over the opponent methods it met
//    (other methods only, unless AggregateOptions::same_method), of its mean
//    score against that method (all of that method's seeds, both seats). This
//    is the paper's "averaged share of won episodes against opponent methods";
//    counting draws as ½ makes the WRs of a balanced round robin average 50 %,
//    as Table I's do. Draws are also reported on their own (draw_rate).
//  - SR of a player = fraction of its games (same games as WR) in which it had
//    no step with g_tot < 0.
//  - A method's WR/SR = mean ± sample std (n − 1) over its seeds' values.
//  - Win-rate matrix cell (a, b) = mean over the seed pairs (s, s') that played
//    of the mean score of (a, s) against (b, s'), both seats pooled.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "training/eval/games.h"

namespace s2c::eval {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean and sample standard deviation (n − 1; 0 when n = 1; NaN when n = 0).
// NaN inputs are skipped.
struct MeanStd {
  double mean = kNaN, std = kNaN;
  int n = 0;
};
MeanStd mean_std(const std::vector<double>& xs);

// Outcome counts of one player's games (its own point of view).
struct Counts {
  int64_t games = 0, wins = 0, draws = 0, losses = 0;
  int64_t safe = 0;           // games without a violation by this player
  int64_t own_fault = 0;      // losses decided by this player's violation
  int64_t opp_fault = 0;      // wins decided by the opponent's violation
  int64_t interventions = 0;  // this player's filter interventions, summed
  int64_t steps = 0;
  void add(const Counts& o);
  double score() const { return games ? (wins + 0.5 * draws) / games : kNaN; }  // wins + ½ draws
  double safe_rate() const { return games ? double(safe) / games : kNaN; }
  double draw_rate() const { return games ? double(draws) / games : kNaN; }
};

// Pairwise counts over the pool: cell(i, j, seat) holds player i's games
// against player j with i in `seat`, from i's point of view (so cell(j, i,
// 1 − seat) is the same games from j's side). Self-play games (i == j) land on
// the diagonal, once from each side.
struct PairTable {
  std::vector<Player> players;      // sorted (method, seed)
  std::vector<std::string> methods; // report order (order_methods)
  std::vector<int> method_of;       // players[i] -> index into methods
  std::vector<Counts> cells;        // n * n * 2
  int size() const { return static_cast<int>(players.size()); }
  Counts& cell(int i, int j, int seat) { return cells[(size_t(i) * players.size() + j) * 2 + seat]; }
  const Counts& cell(int i, int j, int seat) const {
    return cells[(size_t(i) * players.size() + j) * 2 + seat];
  }
  Counts pair(int i, int j) const;  // both seats
  int index_of(const Player& p) const;  // -1 when absent
};
PairTable build_pair_table(const std::vector<GameRecord>& games);

struct AggregateOptions {
  bool same_method = false;  // count games against other seeds of one's own method in WR/SR
};

// A player's rates over one selection of its games (all seats, or one seat).
struct Rates {
  double win_rate = kNaN;   // macro mean over opponent methods of the score (draws ½)
  double safe_rate = kNaN;
  double draw_rate = kNaN;
  double win_share = kNaN;  // wins / games (draws 0), pooled
  double own_fault_rate = kNaN, opp_fault_rate = kNaN;
  double interventions = kNaN;  // mean per game
  double steps = kNaN;          // mean per game
  Counts counts;                // pooled
};

struct PlayerStats {
  Player player;
  Rates all;
  std::array<Rates, 2> seat;  // seat 0 (attacker in the asymmetric game), seat 1
};

struct MethodRates {
  MeanStd win_rate, safe_rate, draw_rate, win_share, own_fault_rate, opp_fault_rate, interventions,
      steps;
  Counts counts;  // pooled over seeds
};

struct MethodStats {
  std::string method;
  int seeds = 0;
  MethodRates all;
  std::array<MethodRates, 2> seat;
};

struct WinRateMatrix {
  std::vector<std::string> methods;
  std::vector<std::vector<double>> win_rate;  // [row][col], mean score, NaN when never played
  std::vector<std::vector<double>> draw_rate;
  std::vector<std::vector<int64_t>> games;
};

struct Aggregate {
  std::vector<PlayerStats> players;  // same order as PairTable::players
  std::vector<MethodStats> methods;  // same order as PairTable::methods
  WinRateMatrix matrix;
  int64_t games = 0;                 // distinct game records
};

Aggregate aggregate(const PairTable& t, int64_t games, const AggregateOptions& o = {});
Aggregate aggregate(const std::vector<GameRecord>& games, const AggregateOptions& o = {});

}  // namespace s2c::eval
