// Game records: the tournament's raw output, one row per game (games.csv).
//
// A game is one episode between a "row" player and a "column" player, each a
// (method, seed) checkpoint of the evaluation pool. row_seat says which seat
// the row player occupies (0 or 1; in the asymmetric game seat 0 attacks).
// Games are independent jobs keyed by (row player, column player, row_seat,
// episode); partial files written by workers are combined with merge_games,
// which gives the same sorted table whatever the order of its inputs.
//
// CSV columns, exactly and in this order (games_header()):
//   row_method,row_seed,col_method,col_seed,row_seat,episode,start_seed,winner,
//   cause,fault,row_violation,col_violation,row_interventions,col_interventions,steps
// winner: row|col|draw; cause: touchdown|contact|fell|out_of_bounds|time_out|draw
// (backend/game Cause names); fault: row|col| (empty when no violation decided
// the game); *_violation: 0/1 (that player had a step with g_tot < 0);
// *_interventions: safety-filter interventions (0 for unfiltered players).
#pragma once

#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

namespace s2c::eval {

enum class Side { none = 0, row, col };  // winner: none = draw; fault: none = no fault

// One pool member: a method trained with one seed.
struct Player {
  std::string method;  // e.g. "s2c", "et", "et+f" (filtered variant, shown as ET†)
  int seed = 0;
  auto operator<=>(const Player&) const = default;
};
std::string player_label(const Player& p);  // "ET†/s2" (display name / seed)

struct GameRecord {
  Player row, col;
  int row_seat = 0;          // 0 or 1: the seat the row player occupies
  int64_t episode = 0;       // index of this game within its (row, col, seat) cell
  uint64_t start_seed = 0;   // seed of the start state
  Side winner = Side::none;  // none: draw
  std::string cause;         // a backend/game Cause name
  Side fault = Side::none;   // the player whose violation decided the game
  bool row_violation = false, col_violation = false;
  int64_t row_interventions = 0, col_interventions = 0;
  int64_t steps = 0;

  // The merge key: (row, col, row_seat, episode).
  auto key() const { return std::tie(row, col, row_seat, episode); }
  bool operator==(const GameRecord&) const = default;
};

// "row" | "col" | "" (fault) / "draw" (winner) and back.
const char* winner_name(Side s);
const char* fault_name(Side s);

// The header and one row's fields, e.g. for streaming with s2c::CsvAppender.
const std::vector<std::string>& games_header();
std::vector<std::string> game_fields(const GameRecord& g);

// Whole-file text and files. Reading validates every field and throws
// s2c::InputError "FILE:LINE: FIELD = 'VALUE': expected ..." on the first bad one.
std::string games_csv(const std::vector<GameRecord>& games);
std::vector<GameRecord> parse_games(const std::string& text, const std::string& where);
std::vector<GameRecord> read_games(const std::string& path);
void write_games(const std::string& path, const std::vector<GameRecord>& games);  // atomic

// Games from several sources (e.g. one file per worker), merged by key and
// sorted by key. A game present in several sources with identical fields is
// kept once; the same key with different fields is an InputError naming both
// sources. The result does not depend on the order of `parts`.
struct GameSource {
  std::string name;  // file name, for messages
  std::vector<GameRecord> games;
};
std::vector<GameRecord> merge_games(const std::vector<GameSource>& parts);
std::vector<GameRecord> read_and_merge_games(const std::vector<std::string>& paths);

// Method names: display names (s2c -> S2C, et -> ET, nom -> Nom, cpo -> CPO,
// lag -> Lag, a "+f" suffix -> "†"), whether a method is a filtered variant,
// its base method, and the report order (the paper's: S2C, ET, Nom, CPO, Lag,
// then the † variants in the same order, then unknown methods by name): the
// method registry's names and order (training/safe/registry.h).
std::string method_display(const std::string& method);
bool is_filtered_variant(const std::string& method);
std::string base_method(const std::string& method);  // "et+f" -> "et"
std::vector<std::string> order_methods(std::vector<std::string> methods);

}  // namespace s2c::eval
