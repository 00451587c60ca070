// The paper's reported numbers (its Tables I-II and Sec. V; docs/ALGORITHMS.md section 7), as reference data
// for the report's "paper beside ours" columns. Nothing is computed from them.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace s2c::eval::paper {

struct Cell {
  double mean, std;  // percent
};

// Table I ("Round-robin results in simulated touchdown games"): WR and SR in
// %, mean ± one std over the five training seeds; each row 31200 games, each
// win-rate-matrix cell 3900.
struct TableRow {
  const char* method;  // our method names: s2c, et, nom, cpo, lag, et+f, ...
  Cell asym_wr, asym_sr, sym_wr, sym_sr;
};
const std::vector<TableRow>& table1();
const TableRow* table1_row(const std::string& method);  // nullptr when not in the paper
// game: "symmetric" | "asymmetric"
std::optional<Cell> win_rate(const std::string& game, const std::string& method);
std::optional<Cell> safe_rate(const std::string& game, const std::string& method);

// Sec. V-A (symmetric game) and Fig. 2: the only Elo and exploitability
// values the paper states in text (the figure's other bars are not given as
// numbers).
inline constexpr double kS2cElo = 139;         // highest
inline constexpr double kRunnerUpElo = 37;     // Nom†, the second place
inline constexpr const char* kRunnerUpMethod = "nom+f";
inline constexpr double kS2cExploitability = 0.11;
inline constexpr double kBaselineExploitabilityLo = 0.54;  // range over the eight baselines
inline constexpr double kBaselineExploitabilityHi = 0.75;
inline constexpr double kMaxFilteredSrGainPp = 22.4;       // "up to 22.4 pp" (Lag -> Lag†)
inline constexpr double kMaxFilteredWrChangePp = 7.4;      // "at most 7.4 pp" (Lag -> Lag†)
inline constexpr int kSeeds = 5;
inline constexpr int kGamesPerCell = 3900;
inline constexpr int kGamesPerRow = 31200;

}  // namespace s2c::eval::paper
