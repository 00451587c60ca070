#include "training/eval/seedstats.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"

namespace s2c::eval {

namespace {

std::vector<double> finite(const std::vector<double>& xs) {
  std::vector<double> out;
  for (double x : xs)
    if (std::isfinite(x)) out.push_back(x);
  return out;
}

Interval percentile_interval(const std::vector<double>& xs, double level) {
  auto f = finite(xs);
  if (f.empty()) return {};
  return {quantile(f, (1 - level) / 2), quantile(f, (1 + level) / 2)};
}

}  // namespace

double sign_flip_p(const std::vector<double>& d, uint64_t seed, int samples) {
  const size_t n = d.size();
  if (n == 0) return kNaN;
  double obs = 0, scale = 0;
  for (double x : d) obs += x, scale += std::abs(x);
  // Sums that differ by rounding only count as equal.
  const double eps = 1e-12 * std::max(1.0, scale);
  if (n <= 20) {
    const uint64_t total = uint64_t(1) << n;
    uint64_t at_least = 0;
    for (uint64_t mask = 0; mask < total; ++mask) {
      double s = 0;
      for (size_t k = 0; k < n; ++k) s += ((mask >> k) & 1) ? -std::abs(d[k]) : std::abs(d[k]);
      if (s >= obs - eps) ++at_least;
    }
    return double(at_least) / double(total);
  }
  Rng rng(derive_seed(seed, 0x516EF11Bull));
  uint64_t at_least = 0;
  for (int r = 0; r < samples; ++r) {
    double s = 0;
    for (size_t k = 0; k < n; ++k) s += (rng.next() >> 63) ? -std::abs(d[k]) : std::abs(d[k]);
    if (s >= obs - eps) ++at_least;
  }
  return double(1 + at_least) / double(1 + std::max(0, samples));
}

Interval bootstrap_mean_interval(const std::vector<double>& d, const BootstrapOptions& b) {
  if (d.empty() || b.replicates <= 0) return {};
  std::vector<double> means(size_t(b.replicates));
  for (int r = 0; r < b.replicates; ++r) {
    Rng rng(derive_seed(b.seed, 0xBA1DEDull, uint64_t(r)));
    double s = 0;
    for (size_t k = 0; k < d.size(); ++k) s += d[size_t(rng.below(d.size()))];
    means[size_t(r)] = s / double(d.size());
  }
  return percentile_interval(means, b.level);
}

PairedComparison paired_by_seed(const PairTable& t, const std::vector<double>& x, const std::string& a,
                                const std::string& b, const BootstrapOptions& bo) {
  if (x.size() != size_t(t.size())) throw std::invalid_argument("paired_by_seed: one value per player expected");
  PairedComparison c;
  c.a = a;
  c.b = b;
  std::map<int, double> xa, xb;
  for (int i = 0; i < t.size(); ++i) {
    if (t.players[size_t(i)].method == a) xa[t.players[size_t(i)].seed] = x[size_t(i)];
    if (t.players[size_t(i)].method == b) xb[t.players[size_t(i)].seed] = x[size_t(i)];
  }
  for (const auto& [s, v] : xa) {
    auto it = xb.find(s);
    if (it == xb.end() || !std::isfinite(v) || !std::isfinite(it->second)) continue;
    c.seeds.push_back(s);
    c.diff.push_back(v - it->second);
  }
  if (c.diff.empty()) return c;
  c.mean = mean_std(c.diff).mean;
  c.ci = bootstrap_mean_interval(c.diff, bo);
  c.p = sign_flip_p(c.diff, bo.seed);
  return c;
}

SeedStats seed_bootstrap(const PairTable& t, const EloOptions& eo, const AggregateOptions& ao,
                         const BootstrapOptions& b) {
  const int n = t.size();
  const size_t M = t.methods.size();
  SeedStats st;
  st.methods = t.methods;
  st.bootstrap = b;
  std::vector<std::vector<int>> members(M);
  for (int i = 0; i < n; ++i) members[size_t(t.method_of[size_t(i)])].push_back(i);
  for (const auto& m : members) st.seeds.push_back(int(m.size()));
  st.elo.assign(M, Interval{});
  st.wr = st.sr = st.elo;
  const int R = std::max(0, b.replicates);
  st.replicates = R;
  if (R == 0 || n == 0) return st;

  // Both seats pooled, once per ordered pair.
  std::vector<Counts> pair(size_t(n) * size_t(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) pair[size_t(i) * size_t(n) + size_t(j)] = t.pair(i, j);
  auto P = [&](int i, int j) -> const Counts& { return pair[size_t(i) * size_t(n) + size_t(j)]; };

  st.elo_reps.assign(size_t(R), std::vector<double>(M, kNaN));
  st.wr_reps = st.sr_reps = st.elo_reps;
  std::vector<char> converged(size_t(R), 1);
  // Replicate r as numbers: [converged, Elo (M), WR (M), SR (M)].
  auto one = [&](int r) {
    std::vector<double> out(1 + 3 * M, kNaN);
    {
      Rng rng(derive_seed(b.seed, 0xC1A5ull, uint64_t(r)));
      std::vector<int> copy_of;  // copy -> player
      std::vector<int> copy_method;
      for (size_t m = 0; m < M; ++m)
        for (size_t k = 0; k < members[m].size(); ++k) {
          copy_of.push_back(members[m][size_t(rng.below(members[m].size()))]);
          copy_method.push_back(int(m));
        }
      const size_t C = copy_of.size();
      // Elo on the resampled pool.
      Matrix score(C, std::vector<double>(C, 0.0));
      for (size_t a = 0; a < C; ++a)
        for (size_t c = 0; c < C; ++c)
          if (copy_of[a] != copy_of[c]) {
            const Counts& k = P(copy_of[a], copy_of[c]);
            score[a][c] = double(k.wins) + 0.5 * double(k.draws);
          }
      auto fit = fit_bradley_terry(score, eo);
      out[0] = fit.converged ? 1.0 : 0.0;
      std::vector<double> sum(M, 0.0), wr_sum(M, 0.0), sr_sum(M, 0.0);
      std::vector<int> cnt(M, 0), wr_cnt(M, 0), sr_cnt(M, 0);
      for (size_t a = 0; a < C; ++a) {
        sum[size_t(copy_method[a])] += fit.rating[a];
        ++cnt[size_t(copy_method[a])];
      }
      std::vector<double> ratings(M);
      for (size_t m = 0; m < M; ++m) ratings[m] = sum[m] / cnt[m];
      ratings = anchor_ratings(ratings, eo.anchor);
      // WR and SR of every copy over the copies it meets (aggregate.h's definitions).
      for (size_t a = 0; a < C; ++a) {
        const int i = copy_of[a], mi = copy_method[a];
        std::vector<Counts> by_method(M);
        Counts all;
        for (size_t c = 0; c < C; ++c) {
          if (copy_of[c] == i) continue;
          if (!ao.same_method && copy_method[c] == mi) continue;
          const Counts& k = P(i, copy_of[c]);
          by_method[size_t(copy_method[c])].add(k);
          all.add(k);
        }
        std::vector<double> scores;
        for (const auto& k : by_method)
          if (k.games) scores.push_back(k.score());
        const double wr = mean_std(scores).mean;
        if (std::isfinite(wr)) wr_sum[size_t(mi)] += wr, ++wr_cnt[size_t(mi)];
        if (all.games) sr_sum[size_t(mi)] += all.safe_rate(), ++sr_cnt[size_t(mi)];
      }
      for (size_t m = 0; m < M; ++m) {
        out[1 + m] = ratings[m];
        out[1 + M + m] = wr_cnt[m] ? wr_sum[m] / wr_cnt[m] : kNaN;
        out[1 + 2 * M + m] = sr_cnt[m] ? sr_sum[m] / sr_cnt[m] : kNaN;
      }
    }
    return out;
  };
  {
    const auto packed = run_replicates(b, R, one);
    for (int r = 0; r < R; ++r) {
      const std::vector<double>& v = packed[size_t(r)];
      if (v.size() != 1 + 3 * M) throw std::logic_error("seed_bootstrap: a replicate of another size");
      converged[size_t(r)] = v[0] != 0;
      for (size_t m = 0; m < M; ++m) {
        st.elo_reps[size_t(r)][m] = v[1 + m];
        st.wr_reps[size_t(r)][m] = v[1 + M + m];
        st.sr_reps[size_t(r)][m] = v[1 + 2 * M + m];
      }
    }
  }
  for (size_t m = 0; m < M; ++m) {
    std::vector<double> e, w, s;
    for (int r = 0; r < R; ++r) {
      e.push_back(st.elo_reps[size_t(r)][m]);
      w.push_back(st.wr_reps[size_t(r)][m]);
      s.push_back(st.sr_reps[size_t(r)][m]);
    }
    st.elo[m] = percentile_interval(e, b.level);
    st.wr[m] = percentile_interval(w, b.level);
    st.sr[m] = percentile_interval(s, b.level);
  }
  for (char c : converged) st.unconverged_replicates += !c;
  return st;
}

Interval difference_interval(const std::vector<std::vector<double>>& reps, int a, int b, double level) {
  std::vector<double> d;
  for (const auto& r : reps) {
    if (a < 0 || b < 0 || size_t(a) >= r.size() || size_t(b) >= r.size()) return {};
    d.push_back(r[size_t(a)] - r[size_t(b)]);
  }
  return percentile_interval(d, level);
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::holds: return "holds";
    case Verdict::fails: return "does not hold";
    case Verdict::undecided: return "undecided";
    case Verdict::untested: break;
  }
  return "not tested";
}

Verdict decide_above(const Interval& diff, double p, double level, int seeds) {
  if (seeds < 2 || !std::isfinite(diff.lo) || !std::isfinite(diff.hi)) return Verdict::undecided;
  if (diff.lo > 0 && std::isfinite(p) && p < 1 - level) return Verdict::holds;
  if (diff.hi < 0) return Verdict::fails;
  return Verdict::undecided;
}

Verdict decide_below(const Interval& x, double bound, int seeds) {
  if (seeds < 2 || !std::isfinite(x.lo) || !std::isfinite(x.hi)) return Verdict::undecided;
  if (x.hi < bound) return Verdict::holds;
  if (x.lo > bound) return Verdict::fails;
  return Verdict::undecided;
}

}  // namespace s2c::eval
