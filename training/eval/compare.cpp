#include "training/eval/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "backend/base/error.h"

namespace s2c::eval {

const char* agreement_name(ClaimCompare::Agreement a) {
  switch (a) {
    case ClaimCompare::Agreement::agree: return "agree";
    case ClaimCompare::Agreement::consistent: return "consistent";
    case ClaimCompare::Agreement::contradict: return "contradict";
  }
  return "?";
}

namespace {

int index_in(const std::vector<std::string>& v, const std::string& x) {
  auto it = std::find(v.begin(), v.end(), x);
  return it == v.end() ? -1 : int(it - v.begin());
}

// The interval of reps_a[r][i] − reps_b[r][j] over the replicates where both
// are finite.
Interval cross_difference(const std::vector<std::vector<double>>& ra, int i,
                          const std::vector<std::vector<double>>& rb, int j, double level) {
  std::vector<double> d;
  const size_t n = std::min(ra.size(), rb.size());
  for (size_t r = 0; r < n; ++r) {
    const double x = ra[r][size_t(i)], y = rb[r][size_t(j)];
    if (std::isfinite(x) && std::isfinite(y)) d.push_back(x - y);
  }
  if (d.empty()) return {};
  return {quantile(d, (1 - level) / 2), quantile(d, (1 + level) / 2)};
}

bool excludes_zero(const Interval& c) { return std::isfinite(c.lo) && std::isfinite(c.hi) && (c.lo > 0 || c.hi < 0); }

CompareValue compare_value(double a, double b, const Interval& ca, const Interval& cb, const Interval& diff,
                           bool tested) {
  CompareValue v;
  v.a = a;
  v.b = b;
  v.ci_a = ca;
  v.ci_b = cb;
  v.diff = diff;
  v.tested = tested;
  v.differs = tested && excludes_zero(diff);
  return v;
}

std::vector<int> ranks_of(const std::vector<double>& x) {
  std::vector<int> order(x.size());
  for (size_t i = 0; i < x.size(); ++i) order[i] = int(i);
  std::stable_sort(order.begin(), order.end(), [&](int p, int q) { return x[size_t(p)] > x[size_t(q)]; });
  std::vector<int> rank(x.size());
  for (size_t k = 0; k < order.size(); ++k) rank[size_t(order[k])] = int(k) + 1;
  return rank;
}

std::string num(double x, const char* f) {
  if (!std::isfinite(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}
std::string iv(const Interval& c, const char* f) {
  if (!std::isfinite(c.lo) || !std::isfinite(c.hi)) return "";
  return " [" + num(c.lo, f) + ", " + num(c.hi, f) + "]";
}

}  // namespace

GameCompare compare_runs(const GameEvaluation& a, const GameEvaluation& b, const std::string& where_b) {
  if (a.game != b.game) throw_input(where_b, "game", b.game, "the other run's game is " + a.game);
  std::vector<std::string> ma = a.table.methods, mb = b.table.methods;
  std::sort(ma.begin(), ma.end());
  std::sort(mb.begin(), mb.end());
  if (ma != mb) {
    std::string missing;
    for (const auto& m : a.table.methods)
      if (!std::binary_search(mb.begin(), mb.end(), m)) missing += (missing.empty() ? "" : ",") + m;
    for (const auto& m : b.table.methods)
      if (!std::binary_search(ma.begin(), ma.end(), m)) missing += (missing.empty() ? "+" : ",+") + m;
    throw_input(where_b, "methods", missing,
                "both runs must hold the same methods (Elo is relative to the pool it was fitted on)");
  }
  GameCompare g;
  g.game = a.game;
  g.level = a.level;
  const auto& M = a.table.methods;
  const int n = int(M.size());
  const size_t N = M.size();
  std::vector<int> ib(N);
  for (int k = 0; k < n; ++k) ib[size_t(k)] = index_in(b.table.methods, M[size_t(k)]);
  std::vector<double> elo_a(N), elo_b(N);
  for (int k = 0; k < n; ++k) {
    elo_a[size_t(k)] = a.elo.method_rating[size_t(k)];
    elo_b[size_t(k)] = b.elo.method_rating[size_t(ib[size_t(k)])];
  }
  const auto rank_a = ranks_of(elo_a), rank_b = ranks_of(elo_b);
  // Bonferroni over the 3 n per-method tests, so that "no method differs" is
  // a statement at the run's level, not 3 n chances of a false alarm.
  g.method_level = 1 - (1 - g.level) / (3.0 * n);
  for (int k = 0; k < n; ++k) {
    const int j = ib[size_t(k)];
    MethodCompare mc;
    mc.method = M[size_t(k)];
    mc.seeds_a = a.seeds.seeds[size_t(k)];
    mc.seeds_b = b.seeds.seeds[size_t(j)];
    const bool tested = mc.seeds_a >= 2 && mc.seeds_b >= 2;
    const auto& sa = a.agg.methods[size_t(k)].all;
    const auto& sb = b.agg.methods[size_t(j)].all;
    mc.elo = compare_value(elo_a[size_t(k)], elo_b[size_t(k)], a.seeds.elo[size_t(k)], b.seeds.elo[size_t(j)],
                           cross_difference(a.seeds.elo_reps, k, b.seeds.elo_reps, j, g.method_level), tested);
    mc.wr = compare_value(sa.win_rate.mean, sb.win_rate.mean, a.seeds.wr[size_t(k)], b.seeds.wr[size_t(j)],
                          cross_difference(a.seeds.wr_reps, k, b.seeds.wr_reps, j, g.method_level), tested);
    mc.sr = compare_value(sa.safe_rate.mean, sb.safe_rate.mean, a.seeds.sr[size_t(k)], b.seeds.sr[size_t(j)],
                          cross_difference(a.seeds.sr_reps, k, b.seeds.sr_reps, j, g.method_level), tested);
    mc.rank_a = rank_a[size_t(k)];
    mc.rank_b = rank_b[size_t(k)];
    if (mc.elo.differs || mc.wr.differs || mc.sr.differs) ++g.differing;
    g.methods.push_back(mc);
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double da = elo_a[size_t(i)] - elo_a[size_t(j)], db = elo_b[size_t(i)] - elo_b[size_t(j)];
      if (!(da * db < 0)) continue;  // same order (or a tie) in both runs
      const int hi = da > 0 ? i : j, lo = da > 0 ? j : i;
      OrderFlip f;
      f.above_a = M[size_t(hi)];
      f.above_b = M[size_t(lo)];
      f.diff_a = std::abs(da);
      f.diff_b = -std::abs(db);
      f.ci_a = difference_interval(a.seeds.elo_reps, hi, lo, g.level);
      f.ci_b = difference_interval(b.seeds.elo_reps, ib[size_t(hi)], ib[size_t(lo)], g.level);
      const bool tested = std::min({a.seeds.seeds[size_t(hi)], a.seeds.seeds[size_t(lo)],
                                    b.seeds.seeds[size_t(ib[size_t(hi)])], b.seeds.seeds[size_t(ib[size_t(lo)])]}) >= 2;
      f.contradiction = tested && f.ci_a.lo > 0 && f.ci_b.hi < 0;
      if (f.contradiction) ++g.contradictions;
      g.flips.push_back(f);
    }
  const auto ca = headline_claims(a), cb = headline_claims(b);
  for (const auto& x : ca) {
    auto it = std::find_if(cb.begin(), cb.end(), [&](const Claim& y) { return y.id == x.id; });
    if (it == cb.end()) continue;
    ClaimCompare cc;
    cc.id = x.id;
    cc.statement = x.statement;
    cc.a = x.verdict;
    cc.b = it->verdict;
    cc.versus_a = x.versus;
    cc.versus_b = it->versus;
    const bool decided_a = cc.a == Verdict::holds || cc.a == Verdict::fails;
    const bool decided_b = cc.b == Verdict::holds || cc.b == Verdict::fails;
    if (cc.a == cc.b) cc.agreement = ClaimCompare::Agreement::agree;
    else if (decided_a && decided_b) cc.agreement = ClaimCompare::Agreement::contradict;
    else cc.agreement = ClaimCompare::Agreement::consistent;
    if (cc.agreement == ClaimCompare::Agreement::contradict) ++g.contradictions;
    g.claims.push_back(cc);
  }
  return g;
}

std::string compare_markdown(const std::vector<GameCompare>& games, const std::string& A, const std::string& B) {
  std::ostringstream s;
  for (const auto& g : games) {
    const int pct = int(std::lround(100 * g.level));
    s << "## " << g.game << " game: " << A << " vs " << B << "\n\n";
    int flips_noise = 0;
    for (const auto& f : g.flips) flips_noise += f.contradiction ? 0 : 1;
    if (g.contradictions == 0)
      s << "**The two runs agree within seed-level noise**: no claim holds in one run and fails in the other, and "
        << (g.flips.empty() ? std::string("both order the methods the same by Elo")
                            : std::to_string(g.flips.size()) + " Elo order flip" + (g.flips.size() > 1 ? "s are" : " is") +
                                  " within noise (at least one run cannot tell the pair apart)")
        << ". " << g.differing << " of " << g.methods.size()
        << " methods differ between the runs in Elo, WR or SR beyond their seed-level intervals.\n\n";
    else
      s << "**The two runs contradict each other** in " << g.contradictions
        << " place(s) (below): a result that depends on the build or machine, not only on the seeds. "
        << flips_noise << " further order flip(s) are within noise; " << g.differing << " of " << g.methods.size()
        << " methods differ beyond their seed-level intervals.\n\n";
    s << "Elo anchored at the mean method in both runs; intervals " << pct
      << " %, cluster bootstrap over training seeds. A − B: from the two runs' independent replicates, at "
      << num(100 * g.method_level, "%.2f") << " % each (Bonferroni over the " << 3 * g.methods.size()
      << " per-method comparisons), so a method that differs is a finding of the run, not one chance in "
      << 3 * g.methods.size() << ".\n\n";
    s << "| method | seeds | Elo " << A << " | Elo " << B << " | Elo " << A << " − " << B << " | rank | WR " << A << " | WR " << B
      << " | SR " << A << " | SR " << B << " | differs |\n";
    s << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const auto& m : g.methods) {
      std::string d;
      if (!m.elo.tested) d = "not tested (< 2 seeds)";
      else {
        if (m.elo.differs) d += "Elo ";
        if (m.wr.differs) d += "WR ";
        if (m.sr.differs) d += "SR ";
        d = d.empty() ? "no" : "**" + d.substr(0, d.size() - 1) + "**";
      }
      auto pc = [](double x) { return num(100 * x, "%.1f"); };
      auto pci = [](const Interval& c) { return iv({100 * c.lo, 100 * c.hi}, "%.1f"); };
      s << "| " << method_display(m.method) << " | " << m.seeds_a << " / " << m.seeds_b << " | "
        << num(m.elo.a, "%.0f") << iv(m.elo.ci_a, "%.0f") << " | " << num(m.elo.b, "%.0f") << iv(m.elo.ci_b, "%.0f")
        << " | " << num(m.elo.a - m.elo.b, "%+.0f") << iv(m.elo.diff, "%+.0f") << " | " << m.rank_a << " / "
        << m.rank_b << " | " << pc(m.wr.a) << pci(m.wr.ci_a) << " | " << pc(m.wr.b) << pci(m.wr.ci_b) << " | "
        << pc(m.sr.a) << pci(m.sr.ci_a) << " | " << pc(m.sr.b) << pci(m.sr.ci_b) << " | " << d << " |\n";
    }
    s << "\n";
    if (!g.flips.empty()) {
      s << "Elo order flips (Elo difference of the pair in each run, with its seed-level interval):\n\n";
      for (const auto& f : g.flips)
        s << "- " << method_display(f.above_a) << " above " << method_display(f.above_b) << " in " << A << " by "
          << num(f.diff_a, "%.0f") << iv(f.ci_a, "%+.0f") << ", below it in " << B << " by "
          << num(-f.diff_b, "%.0f") << " (" << num(f.diff_b, "%+.0f") << iv(f.ci_b, "%+.0f") << "): "
          << (f.contradiction ? "**contradiction** (both runs are sure, and disagree)" : "within noise") << "\n";
      s << "\n";
    }
    if (!g.claims.empty()) {
      s << "| claim | " << A << " | " << B << " | |\n|---|---|---|---|\n";
      for (const auto& c : g.claims) {
        auto vs = [](Verdict v, const std::string& versus) {
          std::string t = verdict_name(v);
          return versus.empty() ? t : t + " (vs " + method_display(versus) + ")";
        };
        s << "| " << c.statement << " | " << vs(c.a, c.versus_a) << " | " << vs(c.b, c.versus_b) << " | "
          << (c.agreement == ClaimCompare::Agreement::contradict ? "**contradict**" : agreement_name(c.agreement))
          << " |\n";
      }
      s << "\n";
    }
  }
  return s.str();
}

}  // namespace s2c::eval
