#include "training/eval/elo.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"

namespace s2c::eval {

const char* anchor_name(EloAnchor a) { return a == EloAnchor::min ? "min" : "mean"; }

BradleyTerryFit fit_bradley_terry(const Matrix& score, const EloOptions& o) {
  const size_t n = score.size();
  for (const auto& row : score)
    if (row.size() != n) throw std::invalid_argument("fit_bradley_terry: score matrix is not square");
  BradleyTerryFit f;
  if (n == 0) {
    f.converged = true;
    return f;
  }
  Matrix W(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      if (i != j) W[i][j] = score[i][j] + o.smoothing;
  std::vector<double> total(n, 0.0);
  Matrix N(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      if (i != j) {
        total[i] += W[i][j];
        N[i][j] = W[i][j] + W[j][i];
      }
  std::vector<double> g(n, 1.0 / double(n)), next(n);
  for (f.iterations = 1; f.iterations <= o.max_iterations; ++f.iterations) {
    for (size_t i = 0; i < n; ++i) {
      double denom = 0;
      for (size_t j = 0; j < n; ++j)
        if (i != j && N[i][j] > 0) denom += N[i][j] / (g[i] + g[j]);
      next[i] = denom > 0 ? total[i] / denom : g[i];
    }
    double sum = 0;
    for (double x : next) sum += x;
    double delta = 0;
    for (size_t i = 0; i < n; ++i) {
      next[i] = std::max(next[i] / sum, 1e-300);
      delta = std::max(delta, std::abs(next[i] - g[i]));
    }
    g.swap(next);
    if (delta < o.tolerance) {
      f.converged = true;
      break;
    }
  }
  if (f.iterations > o.max_iterations) f.iterations = o.max_iterations;
  f.gamma = g;
  f.rating.resize(n);
  for (size_t i = 0; i < n; ++i) f.rating[i] = o.scale * std::log10(g[i]);
  return f;
}

std::vector<double> anchor_ratings(std::vector<double> r, EloAnchor a) {
  if (r.empty()) return r;
  double c = 0;
  if (a == EloAnchor::min) {
    c = *std::min_element(r.begin(), r.end());
  } else {
    for (double x : r) c += x;
    c /= double(r.size());
  }
  for (double& x : r) x -= c;
  return r;
}

std::vector<double> elo_ratings(const Matrix& wins, const Matrix& draws, const EloOptions& o) {
  Matrix s = wins;
  if (!draws.empty()) {
    if (draws.size() != wins.size()) throw std::invalid_argument("elo_ratings: draws and wins differ in size");
    for (size_t i = 0; i < s.size(); ++i) {
      if (draws[i].size() != s[i].size())
        throw std::invalid_argument("elo_ratings: draws and wins differ in size");
      for (size_t j = 0; j < s[i].size(); ++j) s[i][j] += 0.5 * draws[i][j];
    }
  }
  return anchor_ratings(fit_bradley_terry(s, o).rating, o.anchor);
}

double quantile(std::vector<double> xs, double q) {
  if (xs.empty()) return kNaN;
  std::sort(xs.begin(), xs.end());
  const double h = q * double(xs.size() - 1);
  const size_t lo = size_t(std::floor(h));
  const size_t hi = std::min(lo + 1, xs.size() - 1);
  return xs[lo] + (h - double(lo)) * (xs[hi] - xs[lo]);
}

namespace {

// One resampling stratum: the games of players (i, j) with i in one seat,
// from i's side.
struct Stratum {
  int i, j;
  int64_t wins, losses, draws;
};

struct Rated {
  std::vector<double> players, methods;
  bool converged = false;
  int iterations = 0;
};

// Fit on a score matrix, average per method, shift over the methods.
Rated rate(const Matrix& score, const PairTable& t, const EloOptions& o) {
  auto fit = fit_bradley_terry(score, o);
  Rated r;
  r.converged = fit.converged;
  r.iterations = fit.iterations;
  const size_t M = t.methods.size();
  std::vector<double> sum(M, 0.0);
  std::vector<int> cnt(M, 0);
  for (int i = 0; i < t.size(); ++i) {
    sum[t.method_of[i]] += fit.rating[i];
    ++cnt[t.method_of[i]];
  }
  r.methods.resize(M);
  for (size_t m = 0; m < M; ++m) r.methods[m] = sum[m] / cnt[m];
  std::vector<double> shifted = anchor_ratings(r.methods, o.anchor);
  const double shift = M ? r.methods[0] - shifted[0] : 0.0;
  r.methods = shifted;
  r.players = fit.rating;
  for (double& x : r.players) x -= shift;
  return r;
}

}  // namespace

EloResult rate_pool(const PairTable& t, const EloOptions& o, const BootstrapOptions& b) {
  const int n = t.size();
  const size_t M = t.methods.size();
  EloResult res;
  res.players = t.players;
  res.methods = t.methods;
  res.options = o;
  res.bootstrap = b;

  std::vector<Stratum> strata;
  Matrix score(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int s = 0; s < 2; ++s) {
        const Counts& c = t.cell(i, j, s);
        if (!c.games) continue;
        strata.push_back({i, j, c.wins, c.losses, c.draws});
        score[i][j] += c.wins + 0.5 * c.draws;
        score[j][i] += c.losses + 0.5 * c.draws;
      }
  Rated point = rate(score, t, o);
  res.player_rating = point.players;
  res.method_rating = point.methods;
  res.iterations = point.iterations;
  res.converged = point.converged;
  res.method_seed_std.assign(M, kNaN);
  for (size_t m = 0; m < M; ++m) {
    std::vector<double> xs;
    for (int i = 0; i < n; ++i)
      if (t.method_of[i] == int(m)) xs.push_back(point.players[i]);
    res.method_seed_std[m] = mean_std(xs).std;
  }
  res.player_ci.assign(n, Interval{});
  res.method_ci.assign(M, Interval{});
  res.above.assign(M, std::vector<double>(M, kNaN));
  const int R = std::max(0, b.replicates);
  res.replicates = R;
  if (R == 0 || n == 0) return res;

  // Replicate r as numbers: [converged, players (n), methods (M)].
  auto one = [&](int r) {
    Matrix s(n, std::vector<double>(n, 0.0));
    {
      Rng rng(derive_seed(b.seed, 0xE10B0075ull, uint64_t(r)));
      for (const Stratum& st : strata) {
        const uint64_t games = uint64_t(st.wins + st.losses + st.draws);
        int64_t w = 0, l = 0, d = 0;
        for (uint64_t k = 0; k < games; ++k) {
          const uint64_t x = rng.below(games);
          if (x < uint64_t(st.wins)) ++w;
          else if (x < uint64_t(st.wins + st.losses)) ++l;
          else ++d;
        }
        s[st.i][st.j] += w + 0.5 * d;
        s[st.j][st.i] += l + 0.5 * d;
      }
    }
    const Rated x = rate(s, t, o);
    std::vector<double> out{x.converged ? 1.0 : 0.0};
    out.insert(out.end(), x.players.begin(), x.players.end());
    out.insert(out.end(), x.methods.begin(), x.methods.end());
    return out;
  };
  std::vector<Rated> reps(R);
  {
    const auto packed = run_replicates(b, R, one);
    for (int r = 0; r < R; ++r) {
      const std::vector<double>& v = packed[size_t(r)];
      if (v.size() != 1 + size_t(n) + M) throw std::logic_error("rate_pool: a replicate of another size");
      reps[size_t(r)].converged = v[0] != 0;
      reps[size_t(r)].players.assign(v.begin() + 1, v.begin() + 1 + n);
      reps[size_t(r)].methods.assign(v.begin() + 1 + n, v.end());
    }
  }

  const double qlo = (1 - b.level) / 2, qhi = (1 + b.level) / 2;
  std::vector<double> xs(R);
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < R; ++r) xs[r] = reps[r].players[i];
    res.player_ci[i] = {quantile(xs, qlo), quantile(xs, qhi)};
  }
  for (size_t m = 0; m < M; ++m) {
    for (int r = 0; r < R; ++r) xs[r] = reps[r].methods[m];
    res.method_ci[m] = {quantile(xs, qlo), quantile(xs, qhi)};
    for (size_t m2 = 0; m2 < M; ++m2) {
      int above = 0;
      for (int r = 0; r < R; ++r) above += reps[r].methods[m] > reps[r].methods[m2];
      res.above[m][m2] = double(above) / R;
    }
  }
  for (const auto& r : reps) res.unconverged_replicates += !r.converged;
  return res;
}

std::vector<std::vector<double>> run_replicates(const BootstrapOptions& b, int R, const ReplicateFn& one) {
  if (R <= 0) return {};
  if (b.runner) return b.runner(R, one);
  std::vector<std::vector<double>> out(static_cast<size_t>(R));
  ThreadPool pool(b.threads);
  pool.parallel_for(R, [&](int begin, int end, int) {
    for (int r = begin; r < end; ++r) out[size_t(r)] = one(r);
  });
  return out;
}

}  // namespace s2c::eval
