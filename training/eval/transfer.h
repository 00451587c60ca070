// Games against scripted opponents, outside the Elo pool: the transfer table
// (the planar-trained policies on another body, the walking go2) and the
// unseen-opponent table (every policy against strategies it never trained
// against).
//
// Transfer:
// Every pool member (method, seed) plays each seat against the other seat's
// default scripted strategy (backend/sim/controllers.h) on its training body
// and on each transfer body (the ego's robot model swapped; the opponent
// stays on its own), from the same start states. The table says, per method
// and body, how often it wins (WR), how often it stays safe (SR), how many
// touchdowns it scores, and how much it drops from the training body.
//
// CSV columns of the games file, exactly and in this order (transfer_header()):
//   method,seed,seat,body,opponent,game,start_seed,winner,cause,ego_violation,interventions,steps
// winner: ego|opp|draw; cause: a backend/game Cause name.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace s2c::eval {

struct TransferGame {
  std::string method;  // e.g. "s2c", "et+f"
  int seed = 0;
  int seat = 0;           // the ego's seat
  std::string body;       // the ego's robot model in this game
  std::string opponent;   // the scripted strategy it played against
  int64_t game = 0;
  uint64_t start_seed = 0;
  int winner = 0;         // +1 the ego, -1 the opponent, 0 a draw
  std::string cause;
  bool ego_violation = false;
  int64_t interventions = 0;
  int64_t steps = 0;
  bool operator==(const TransferGame&) const = default;
};

const std::vector<std::string>& transfer_header();
std::string transfer_csv(const std::vector<TransferGame>& games);
// InputError "WHERE:LINE: FIELD = 'VALUE': expected ..." on the first bad field.
std::vector<TransferGame> parse_transfer(const std::string& text, const std::string& where);

struct TransferRow {
  std::string method;
  std::string body;
  int64_t games = 0, wins = 0, safe = 0, touchdowns = 0;
  double wr = 0, wr_lo = 0, wr_hi = 0;  // wins / games, Wilson 95 % interval over games
  double sr = 0;                         // games without an ego violation / games
  double wr_drop = 0, sr_drop = 0;       // training body's rate minus this body's (0 on the training body)
};

// One row per (method, body), methods in order of first appearance, the
// training body `base` first within each method.
std::vector<TransferRow> transfer_table(const std::vector<TransferGame>& games, const std::string& base);
// Unseen opponents: every pool member plays each seat against each scripted
// strategy of experiment.unseen on its training body. One row per (method,
// opponent), methods in order of first appearance, opponents in order of
// first appearance, then a row "all" per method over every opponent.
struct UnseenRow {
  std::string method, opponent;  // opponent "all": every opponent pooled
  int64_t games = 0, wins = 0, losses = 0, safe = 0, touchdowns = 0;
  double wr = 0, wr_lo = 0, wr_hi = 0;  // wins / games, Wilson 95 % interval
  double lr = 0;                         // losses / games
  double sr = 0;                         // games without an ego violation / games
};
std::vector<UnseenRow> unseen_table(const std::vector<TransferGame>& games);
std::string unseen_markdown(const std::vector<UnseenRow>& rows, int games_per_seat);
std::string unseen_table_csv(const std::vector<UnseenRow>& rows);

// The Wilson score interval of k successes in n at 95 % ([0, 1] when n = 0).
void wilson95(int64_t k, int64_t n, double* lo, double* hi);
// The Markdown section (no heading) and the table as CSV.
std::string transfer_markdown(const std::vector<TransferRow>& rows, const std::string& base, int games_per_seat);
std::string transfer_table_csv(const std::vector<TransferRow>& rows);

}  // namespace s2c::eval
