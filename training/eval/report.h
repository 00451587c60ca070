// The experiment report (runs/NAME/report/): evaluates the tournament games of
// each game that was run (symmetric and/or asymmetric) and writes
//   report.md          readable on its own: setup, Table I analogue beside the
//                      paper's numbers, Elo with 95 % intervals, exploitability,
//                      filtered-ablation deltas, per-seat breakdown, how games
//                      end, the win-rate matrix, per-seed rows, figures and a
//                      paragraph generated from the numbers
//   table.csv          one row per (game, method): WR, SR, Elo, exploitability
//                      (rates as fractions) and the paper's values
//   exploit.csv        split-sample exploitability with intervals, per player and
//                      per method, beside the full-sample max and the trained
//                      best responses' J
//   exploit_GAME.csv   the trained best responses of a game, one row per
//                      (method, seed) (only when the game has them)
//   cells.csv          one-sided (pair, seat) cells per game
//   seedstats.csv      seed-level (cluster bootstrap) intervals of Elo, WR, SR
//   claims.csv         the headline's claims: verdict, estimate, interval, p
//   table.tex          the Table I analogue (booktabs)
//   matrix_GAME.csv, methods_GAME.csv, players_GAME.csv   the full numbers
//   figures/*.png      win-rate heat map, Elo bars, exploitability bars, safe
//                      rate vs win rate, training curves (gnuplot; with the
//                      .gp scripts and .dat files that drew them)
// Every file is written atomically. The functions take plain data, so they
// run without any training (tests use synthetic games).
#pragma once

#include <string>
#include <vector>

#include "training/eval/aggregate.h"
#include "training/eval/curves.h"
#include "training/eval/elo.h"
#include "training/eval/exploitability.h"
#include "training/eval/games.h"
#include "training/eval/seedstats.h"

namespace s2c::eval {

// The games of one game variant.
struct GameResults {
  std::string game;                   // "symmetric" | "asymmetric"
  std::vector<GameRecord> games;      // merged (merge_games)
  std::vector<TrainingCurve> curves;  // optional: training logs of the pool's runs
  std::string source;                 // where the games came from, shown in the report
  // Optional: trained best responses to pool members (experiment.exploit_budget),
  // and a Markdown sentence saying how they were trained (method, budget, games).
  std::vector<TrainedResponse> responses = {};
  std::string responses_about = {};
};

struct ReportInput {
  std::string title = "S2C experiment report";
  std::string setup;                 // Markdown block from the caller: config summary, commands, timings
  std::vector<GameResults> results;  // one per game run (at most one per game)
  // Further sections from the caller (heading, Markdown body), after the
  // results and before "Reading the numbers"; and files they add (name, text),
  // written into the report folder and listed under "Files".
  struct Section {
    std::string heading, markdown;
  };
  std::vector<Section> sections;
  struct File {
    std::string name, text, what;
  };
  std::vector<File> files;
};

struct ReportOptions {
  AggregateOptions aggregate;
  EloOptions elo;
  BootstrapOptions bootstrap;
  bool figures = true;            // false: no PNGs (and no gnuplot needed)
  std::string gnuplot = "gnuplot";
  int curve_points = 100;         // grid points of the training-curve bands
};

// Everything computed for one game.
struct GameEvaluation {
  std::string game;
  std::string source;
  PairTable table;
  Aggregate agg;
  EloResult elo;
  ExploitResult expl;          // full-sample max (the biased upper estimate)
  SplitResult split;           // split-sample exploitability with intervals
  SeedStats seeds;             // cluster bootstrap over training seeds
  TrainedResult trained;       // trained best responses (empty without them)
  std::string trained_about;   // GameResults::responses_about
  double level = 0.95;         // confidence of the intervals and claims
  std::vector<CurveBand> curves;
};

// One claim of the paper checked on one game (the report's headline).
//   elo_first    S2C first by Elo, the seed-level interval of S2C − runner-up
//                above 0 and the paired sign-flip p < 1 − level
//   wr_first     the same with the win rate
//   lowest_expl  S2C the lowest split-sample exploitability (interval of
//                lowest other − S2C above 0, paired p < 1 − level)
//   lowest_trained  the same with the trained best responses' J (only when
//                the game has them)
//   filtered_sr:B / filtered_wr:B   per baseline B: SR of B† above B (paired
//                by seed); WR of B† − B below the paper's largest change
//                (7.4 pp), i.e. no real gain in win rate
//   filtered     all the filtered_* claims together
// With fewer than two seeds a claim is undecided whatever the numbers.
struct Claim {
  std::string id;         // as above
  std::string statement;  // Markdown, e.g. "S2C first by Elo, clear of the best other method (Nom†)"
  Verdict verdict = Verdict::untested;
  std::string versus;     // the method compared with (runner-up, lowest other, the baseline)
  double estimate = kNaN; // the point difference (Elo points, or a fraction)
  Interval ci;            // its interval
  double p = kNaN;        // paired sign-flip p (NaN where none)
  int seeds = 0;          // seeds the decision rests on (the smaller count)
  std::string detail;     // Markdown: the numbers behind the verdict
};
std::vector<Claim> headline_claims(const GameEvaluation& e);
// The headline (Markdown bullets per game) and the one-seed caveat.
std::string headline(const std::vector<GameEvaluation>& evals);
int min_seeds(const GameEvaluation& e);  // fewest seeds of any method

bool valid_game_name(const std::string& game);  // symmetric | asymmetric
// Seat labels: attacker/defender in the asymmetric game, seat 0/seat 1 otherwise.
std::string seat_label(const std::string& game, int seat);

GameEvaluation evaluate(const GameResults& r, const ReportOptions& o = {});

// The report's texts from evaluations (asymmetric first, as Table I).
std::string report_markdown(const ReportInput& in, const std::vector<GameEvaluation>& evals,
                            const ReportOptions& o);
std::string table_csv(const std::vector<GameEvaluation>& evals);
std::string table_tex(const std::vector<GameEvaluation>& evals);
std::string matrix_csv(const GameEvaluation& e);
std::string methods_csv(const GameEvaluation& e);
std::string players_csv(const GameEvaluation& e);
std::string exploit_csv(const std::vector<GameEvaluation>& evals);
std::string trained_csv(const GameEvaluation& e);  // exploit_GAME.csv
std::string cells_csv(const std::vector<GameEvaluation>& evals);
std::string seedstats_csv(const std::vector<GameEvaluation>& evals);
std::string claims_csv(const std::vector<GameEvaluation>& evals);
// The paragraph "Reading the numbers" (Markdown), generated from the numbers.
std::string findings(const std::vector<GameEvaluation>& evals);

struct ReportOutput {
  std::vector<GameEvaluation> evaluations;
  std::vector<std::string> files;  // every file written, report.md first
};

// Evaluates every game and writes the report into out_dir. Throws InputError
// for bad input (no games, unknown or repeated game name) and
// std::runtime_error when gnuplot is missing or fails (with figures on).
ReportOutput write_report(const ReportInput& in, const ReportOptions& o, const std::string& out_dir);

}  // namespace s2c::eval
