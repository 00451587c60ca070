// Seed-level statistics: intervals and tests whose unit is the training seed,
// not the game (docs/EVALUATION.md, "Seed-level statistics").
//
// The Elo bootstrap of elo.h resamples games with the policies held fixed, so
// its intervals say how tightly these games pin the ratings, not how much the
// ratings would move with other training seeds. Here:
//  - Cluster bootstrap over seeds: replicate r resamples, for every method
//    independently, as many of its seeds as it has, with replacement; a
//    resampled seed brings all of its games along (a seed drawn twice plays
//    every opponent twice; two copies of one seed have no games with each
//    other). On the resampled pool: Elo (Bradley–Terry, as elo.h, method =
//    mean of its copies, anchored per replicate), WR and SR (as aggregate.h,
//    over the copies the player meets). 2.5 / 97.5 % quantiles give the 95 %
//    interval. Replicate r draws from derive_seed(seed, 0xC1A5, r), so results
//    do not depend on the thread count. With one seed per method every
//    replicate is the original pool: the interval has width 0 and says
//    nothing (the report says so).
//  - Paired comparison of two methods by seed: d_s = x(a, s) − x(b, s) over
//    the seeds both have (x: a per-player number such as its Elo or WR); the
//    mean, a bootstrap interval of the mean over seeds, and the one-sided
//    sign-flip permutation p-value of "mean d > 0" (exact over all 2^n sign
//    assignments for n <= 20 seeds).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "training/eval/aggregate.h"
#include "training/eval/elo.h"

namespace s2c::eval {

// One-sided sign-flip permutation test: p = the share of sign assignments
// ε ∈ {±1}^n whose Σ ε_s |d_s| is >= the observed Σ d_s (the observed
// assignment counts). Exact for n <= 20; above, (1 + k) / (1 + samples) over
// `samples` random assignments drawn from `seed`. NaN for n = 0. The
// smallest possible p is 2^-n: 0.5 with one seed, 0.125 with three.
double sign_flip_p(const std::vector<double>& d, uint64_t seed = 0, int samples = 100000);

// Percentile bootstrap interval of the mean of d (resampled with
// replacement, b.replicates times, from b.seed). NaN interval for empty d or
// no replicates.
Interval bootstrap_mean_interval(const std::vector<double>& d, const BootstrapOptions& b);

struct PairedComparison {
  std::string a, b;          // is method a above method b?
  std::vector<int> seeds;    // seeds both methods have, ascending
  std::vector<double> diff;  // per seed: x(a, s) − x(b, s)
  double mean = kNaN;        // mean of diff
  Interval ci;               // bootstrap over seeds of the mean
  double p = kNaN;           // sign-flip, one-sided (mean > 0)
};
// x[i]: a number per player of t (same order as t.players).
PairedComparison paired_by_seed(const PairTable& t, const std::vector<double>& x, const std::string& a,
                                const std::string& b, const BootstrapOptions& bo);

struct SeedStats {
  std::vector<std::string> methods;
  std::vector<int> seeds;              // per method
  std::vector<Interval> elo, wr, sr;   // cluster-bootstrap intervals per method
  // [replicate][method] values, for intervals of differences between methods.
  std::vector<std::vector<double>> elo_reps, wr_reps, sr_reps;
  int replicates = 0;
  int unconverged_replicates = 0;
  BootstrapOptions bootstrap;
};
SeedStats seed_bootstrap(const PairTable& t, const EloOptions& eo = {}, const AggregateOptions& ao = {},
                         const BootstrapOptions& b = {});

// Percentile interval (level) of reps[r][a] − reps[r][b] over the replicates
// where both are finite.
Interval difference_interval(const std::vector<std::vector<double>>& reps, int a, int b, double level);

// A claim's verdict at a confidence level.
enum class Verdict { holds, fails, undecided, untested };
const char* verdict_name(Verdict v);  // "holds" | "does not hold" | "undecided" | "not tested"

// "a is above b" from the interval of a − b and the paired p-value: holds when
// the interval lies above 0 and p < 1 − level; does not hold when it lies
// below 0; undecided otherwise, and always when either method has fewer than
// two seeds (`seeds` = the smaller count).
Verdict decide_above(const Interval& diff, double p, double level, int seeds);
// "x stays below bound" from x's interval: holds when the interval lies below
// the bound, does not hold when it lies above it, undecided otherwise (and
// with fewer than two seeds).
Verdict decide_below(const Interval& x, double bound, int seeds);

}  // namespace s2c::eval
