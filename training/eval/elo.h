// Elo ratings by Bradley–Terry, fitted with Hunter's MM iteration (as
// OpenSpiel's evaluation/elo.cc), and bootstrap confidence intervals.
//
//   W_ij = score of i against j (wins + ½ draws) + smoothing, for every i != j
//   N_ij = W_ij + W_ji
//   γ_i ← Σ_j W_ij / Σ_j N_ij / (γ_i + γ_j)   (all players at once), then γ /= Σγ
//   stop when max_i |Δγ_i| < tolerance;   R_i = scale · log10 γ_i
// and the ratings are shifted so that their minimum (or mean) is 0.
//
// For a tournament (rate_pool) the players are (method, seed) checkpoints; a
// method's rating is the mean of its seeds' ratings, and the shift is applied
// to the method ratings (the lowest method, or the mean method, sits at 0).
// Bootstrap: every replicate resamples, with replacement, the games within
// each cell (player pair × seat), refits, and the 2.5 / 97.5 % quantiles of
// the replicates give the 95 % interval. Replicate r draws from its own
// stream derive_seed(seed, r), so results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "training/eval/aggregate.h"

namespace s2c::eval {

using Matrix = std::vector<std::vector<double>>;

enum class EloAnchor { min, mean };
const char* anchor_name(EloAnchor a);  // "min" | "mean"

struct EloOptions {
  double smoothing = 0.01;      // pseudo-score added to every W_ij, i != j
  int max_iterations = 100000;  // MM iterations at most
  double tolerance = 1e-10;     // stop when max |Δγ| < tolerance (γ normalized to sum 1)
  double scale = 400;           // Elo scale factor
  EloAnchor anchor = EloAnchor::min;
};

struct BradleyTerryFit {
  std::vector<double> gamma;   // strengths, sum 1
  std::vector<double> rating;  // scale · log10 γ (not shifted)
  int iterations = 0;
  bool converged = false;
};

// score[i][j]: wins + ½ draws of i against j (diagonal ignored). Square.
BradleyTerryFit fit_bradley_terry(const Matrix& score, const EloOptions& o = {});

// Ratings shifted so that min (or mean) is 0.
std::vector<double> anchor_ratings(std::vector<double> r, EloAnchor a);

// Convenience on win (and draw) matrices: fit, then shift over the players.
std::vector<double> elo_ratings(const Matrix& wins, const Matrix& draws = {}, const EloOptions& o = {});

// Quantile q in [0, 1] with linear interpolation between order statistics
// (Hyndman–Fan type 7). NaN for an empty sample.
double quantile(std::vector<double> xs, double q);

// How a bootstrap's replicates are computed: `one(r)` gives replicate r's
// numbers (a pure function of r and the data); the runner returns them for
// r = 0 .. R - 1 in that order.
using ReplicateFn = std::function<std::vector<double>(int r)>;
using ReplicateRunner = std::function<std::vector<std::vector<double>>(int R, const ReplicateFn& one)>;

struct BootstrapOptions {
  int replicates = 1000;  // 0: no intervals
  uint64_t seed = 0;
  int threads = 0;        // <= 0: one per hardware core
  double level = 0.95;    // interval = [(1 − level)/2, (1 + level)/2] quantiles
  // Empty: the replicates run on `threads` threads of this process. The
  // experiment's report under MPI shares them over the ranks (every rank
  // evaluates the same games with the same options, in the same order).
  ReplicateRunner runner = {};
};

// The replicates through b.runner, or on b.threads threads.
std::vector<std::vector<double>> run_replicates(const BootstrapOptions& b, int R, const ReplicateFn& one);

struct Interval {
  double lo = kNaN, hi = kNaN;
};

struct EloResult {
  std::vector<Player> players;
  std::vector<double> player_rating;    // point estimate, same shift as the methods
  std::vector<Interval> player_ci;
  std::vector<std::string> methods;
  std::vector<double> method_rating;    // mean of the method's seeds' ratings
  std::vector<double> method_seed_std;  // sample std of those seeds' ratings
  std::vector<Interval> method_ci;
  // above[a][b]: fraction of bootstrap replicates in which method a's rating
  // exceeds method b's (NaN without replicates).
  std::vector<std::vector<double>> above;
  int replicates = 0;
  int iterations = 0;            // of the point fit
  bool converged = false;        // of the point fit
  int unconverged_replicates = 0;
  EloOptions options;
  BootstrapOptions bootstrap;
};

EloResult rate_pool(const PairTable& t, const EloOptions& o = {}, const BootstrapOptions& b = {});

}  // namespace s2c::eval
