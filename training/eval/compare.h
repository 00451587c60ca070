// Two runs of one experiment, compared (`s2c compare`): the same config run
// by two builds (native and portable), on two machines, or twice with other
// arithmetic. Training seeds are the unit, as in seedstats.h: the question is
// whether the second run's numbers and verdicts lie within the first run's
// seed-level noise, not whether its bits match.
//
// Both runs are evaluated with the Elo anchored at the mean method (so a
// rating means the same in both pools) and cluster-bootstrapped over seeds
// with the same options. Then, per game:
//  - per method, Elo, WR and SR in each run with their seed-level intervals,
//    and the interval of the difference A − B: the quantiles over replicates r
//    of repsA[r][m] − repsB[r][m] (the runs' bootstraps are independent, so
//    this is the bootstrap of a difference of independent estimates), at the
//    level Bonferroni-corrected over the 3 x methods comparisons. The method
//    "differs" between the runs when that interval excludes 0; with fewer
//    than two seeds in either run nothing is tested.
//  - every pair of methods the two runs order differently by Elo: a
//    contradiction when each run's seed-level interval of (i − j) excludes 0
//    on its own side (both runs are sure, and disagree); otherwise the flip is
//    within noise (at least one run cannot tell the two apart).
//  - the headline claims (report.h) of both runs: agree (same verdict),
//    consistent (one undecided), or contradict (holds in one run, does not
//    hold in the other).
#pragma once

#include <string>
#include <vector>

#include "training/eval/report.h"

namespace s2c::eval {

struct CompareValue {
  double a = kNaN, b = kNaN;  // point estimates
  Interval ci_a, ci_b;        // seed-level intervals
  Interval diff;              // seed-level interval of a − b
  bool tested = false;        // both runs have >= 2 seeds of this method
  bool differs = false;       // tested and diff excludes 0
};

struct MethodCompare {
  std::string method;
  int seeds_a = 0, seeds_b = 0;
  CompareValue elo, wr, sr;
  int rank_a = 0, rank_b = 0;  // 1 = highest Elo in that run
};

struct OrderFlip {
  std::string above_a, above_b;  // above_a is above above_b in run A; B orders them the other way
  double diff_a = kNaN, diff_b = kNaN;  // Elo(above_a) − Elo(above_b) in A and in B
  Interval ci_a, ci_b;                  // their seed-level intervals
  bool contradiction = false;           // ci_a > 0 and ci_b < 0
};

struct ClaimCompare {
  std::string id, statement;  // statement as run A words it
  Verdict a = Verdict::untested, b = Verdict::untested;
  std::string versus_a, versus_b;
  enum class Agreement { agree, consistent, contradict } agreement = Agreement::agree;
};
const char* agreement_name(ClaimCompare::Agreement a);  // "agree" | "consistent" | "contradict"

struct GameCompare {
  std::string game;
  std::vector<MethodCompare> methods;  // report order
  std::vector<OrderFlip> flips;
  std::vector<ClaimCompare> claims;
  int differing = 0;       // methods with a differing Elo, WR or SR
  int contradictions = 0;  // contradicting order flips + contradicting claims
  double level = 0.95;         // of the intervals within each run, the order flips and the claims
  double method_level = 0.95;  // of the A − B intervals: level, Bonferroni-corrected over 3 x methods
};

// Both evaluations of one game (evaluate() with the same options; the Elo
// anchor should be EloAnchor::mean). Throws InputError naming `where_b` when
// the runs do not hold the same methods or are not the same game.
GameCompare compare_runs(const GameEvaluation& a, const GameEvaluation& b, const std::string& where_b);

// Markdown: a verdict line, the per-method table, the order flips and the
// claims, with `label_a` / `label_b` naming the runs.
std::string compare_markdown(const std::vector<GameCompare>& games, const std::string& label_a,
                             const std::string& label_b);

}  // namespace s2c::eval
