#include "training/eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "training/eval/paper.h"
#include "training/eval/plots.h"

namespace s2c::eval {

namespace {

const char* kDash = "\u2013";  // en dash: missing value

std::string fixed(double x, int digits) {
  if (!std::isfinite(x)) return kDash;
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  std::string s = b;
  if (s == "-0" || s.rfind("-0.", 0) == 0) {  // no "-0.0"
    bool zero = true;
    for (char c : s.substr(1))
      if (c != '0' && c != '.') zero = false;
    if (zero) s = s.substr(1);
  }
  return s;
}

// A fraction as percent, mean ± std.
std::string pct(const MeanStd& m, int digits = 1) {
  if (!std::isfinite(m.mean)) return kDash;
  return fixed(100 * m.mean, digits) + " ± " + fixed(100 * (std::isfinite(m.std) ? m.std : 0), digits);
}
std::string pct(double x, int digits = 1) { return std::isfinite(x) ? fixed(100 * x, digits) : kDash; }
std::string plain(const MeanStd& m, int digits) {
  if (!std::isfinite(m.mean)) return kDash;
  return fixed(m.mean, digits) + " ± " + fixed(std::isfinite(m.std) ? m.std : 0, digits);
}
std::string paper_cell(const std::optional<paper::Cell>& c) {
  if (!c) return kDash;
  return fixed(c->mean, 1) + " ± " + fixed(c->std, 1);
}
std::string elo_ci(double r, const Interval& ci) {
  if (!std::isfinite(r)) return kDash;
  std::string s = fixed(r, 0);
  if (std::isfinite(ci.lo)) s += " [" + fixed(ci.lo, 0) + ", " + fixed(ci.hi, 0) + "]";
  return s;
}

std::string split_ci(const SplitExploit& x) {
  if (!std::isfinite(x.value)) return kDash;
  std::string s = fixed(x.value, 2);
  if (std::isfinite(x.ci.lo)) s += " [" + fixed(x.ci.lo, 2) + ", " + fixed(x.ci.hi, 2) + "]";
  return s;
}

// CSV number: empty when missing.
std::string cnum(double x) {
  if (!std::isfinite(x)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::string md_row(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const auto& c : cells) s += " " + c + " |";
  return s + "\n";
}
std::string md_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                     const std::string& align = "") {
  std::string s = md_row(header) + "|";
  for (size_t i = 0; i < header.size(); ++i) s += (i == 0 || align == "left") ? "---|" : "---:|";
  s += "\n";
  for (const auto& r : rows) s += md_row(r);
  return s;
}

std::string game_title(const std::string& g) {
  return g == "asymmetric" ? "Asymmetric game" : g == "symmetric" ? "Symmetric game" : g;
}

int method_index(const GameEvaluation& e, const std::string& m) {
  auto it = std::find(e.table.methods.begin(), e.table.methods.end(), m);
  return it == e.table.methods.end() ? -1 : int(it - e.table.methods.begin());
}

// Method indices sorted by a key, descending (NaN last).
std::vector<int> rank_by(const std::vector<double>& key, bool descending = true) {
  std::vector<int> idx(key.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = int(i);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
    const double x = key[a], y = key[b];
    if (!std::isfinite(x)) return false;
    if (!std::isfinite(y)) return true;
    return descending ? x > y : x < y;
  });
  return idx;
}

std::vector<double> method_wr(const GameEvaluation& e) {
  std::vector<double> v;
  for (const auto& m : e.agg.methods) v.push_back(m.all.win_rate.mean);
  return v;
}
std::vector<double> method_sr(const GameEvaluation& e) {
  std::vector<double> v;
  for (const auto& m : e.agg.methods) v.push_back(m.all.safe_rate.mean);
  return v;
}
// The split-sample estimate (the one the report leads with).
std::vector<double> method_expl(const GameEvaluation& e) {
  std::vector<double> v;
  for (const auto& m : e.split.method) v.push_back(m.mean);
  return v;
}

std::string ordinal(int k) {
  static const char* w[] = {"first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth", "ninth", "tenth"};
  return k >= 1 && k <= 10 ? w[k - 1] : std::to_string(k) + "th";
}

int rank_of(const std::vector<int>& order, int m) {
  for (size_t i = 0; i < order.size(); ++i)
    if (order[i] == m) return int(i) + 1;
  return -1;
}

std::string latex_method(const std::string& m) {
  std::string base = method_display(base_method(m)), out;
  for (char c : base) {
    if (c == '_' || c == '&' || c == '%' || c == '#' || c == '$') out += '\\';
    out += c;
  }
  return is_filtered_variant(m) ? out + "\\dag{}" : out;
}

// Filtered-ablation pairs (base, base+f) present in a game.
std::vector<std::pair<int, int>> ablation_pairs(const GameEvaluation& e) {
  std::vector<std::pair<int, int>> out;
  for (size_t m = 0; m < e.table.methods.size(); ++m) {
    const std::string& name = e.table.methods[m];
    if (is_filtered_variant(name)) continue;
    int f = method_index(e, name + "+f");
    if (f >= 0) out.emplace_back(int(m), f);
  }
  return out;
}

struct PairStats {
  int64_t min = 0, max = 0;
  int pairs = 0;
};
// Games per pair of distinct players that met.
PairStats pair_stats(const PairTable& t) {
  PairStats s;
  for (int i = 0; i < t.size(); ++i)
    for (int j = i + 1; j < t.size(); ++j) {
      int64_t n = t.pair(i, j).games;
      if (!n) continue;
      s.min = s.pairs ? std::min(s.min, n) : n;
      s.max = std::max(s.max, n);
      ++s.pairs;
    }
  return s;
}

// Player indices in report order: by method (order_methods), then seed.
std::vector<int> players_in_order(const PairTable& t) {
  std::vector<int> idx(t.size());
  for (int i = 0; i < t.size(); ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
    return std::pair(t.method_of[a], t.players[a].seed) < std::pair(t.method_of[b], t.players[b].seed);
  });
  return idx;
}

std::vector<const GameEvaluation*> in_table_order(const std::vector<GameEvaluation>& evals) {
  std::vector<const GameEvaluation*> v;
  for (const char* g : {"asymmetric", "symmetric"})
    for (const auto& e : evals)
      if (e.game == g) v.push_back(&e);
  for (const auto& e : evals)
    if (!valid_game_name(e.game)) v.push_back(&e);
  return v;
}

std::vector<std::string> all_methods(const std::vector<const GameEvaluation*>& evals) {
  std::vector<std::string> ms;
  for (const auto* e : evals) ms.insert(ms.end(), e->table.methods.begin(), e->table.methods.end());
  return order_methods(ms);
}

}  // namespace

bool valid_game_name(const std::string& g) { return g == "symmetric" || g == "asymmetric"; }

std::string seat_label(const std::string& game, int seat) {
  if (game == "asymmetric") return seat == 0 ? "attacker" : "defender";
  return "seat " + std::to_string(seat);
}

GameEvaluation evaluate(const GameResults& r, const ReportOptions& o) {
  if (!valid_game_name(r.game)) throw_input(r.source.empty() ? "report" : r.source, "game", r.game,
                                            "expected symmetric|asymmetric");
  if (r.games.empty()) throw_input(r.source.empty() ? "report" : r.source, "games", "0", "expected at least one game record");
  GameEvaluation e;
  e.game = r.game;
  e.source = r.source;
  e.table = build_pair_table(r.games);
  e.agg = aggregate(e.table, int64_t(r.games.size()), o.aggregate);
  e.elo = rate_pool(e.table, o.elo, o.bootstrap);
  e.expl = exploitability(e.table);
  e.split = split_exploitability(e.table, r.games, o.bootstrap);
  e.seeds = seed_bootstrap(e.table, o.elo, o.aggregate, o.bootstrap);
  e.trained = trained_exploitability(e.table, r.responses, o.bootstrap);
  e.trained_about = r.responses_about;
  e.level = o.bootstrap.level;
  e.curves = curve_bands(r.curves, o.curve_points);
  return e;
}

// --- seed-level claims -----------------------------------------------------------

int min_seeds(const GameEvaluation& e) {
  int k = 1 << 30;
  for (const auto& m : e.agg.methods) k = std::min(k, m.seeds);
  return e.agg.methods.empty() ? 0 : k;
}

namespace {

std::vector<double> player_values(const GameEvaluation& e, const char* what) {
  std::vector<double> v;
  for (int i = 0; i < e.table.size(); ++i) {
    const std::string w = what;
    if (w == "elo") v.push_back(e.elo.player_rating[size_t(i)]);
    else if (w == "wr") v.push_back(e.agg.players[size_t(i)].all.win_rate);
    else if (w == "sr") v.push_back(e.agg.players[size_t(i)].all.safe_rate);
    else if (w == "trained") v.push_back(e.trained.player[size_t(i)]);
    else v.push_back(e.split.player[size_t(i)].value);
  }
  return v;
}

// The best method other than `skip` by key (highest, or lowest), -1 none.
int best_other(const std::vector<double>& key, int skip, bool highest) {
  int best = -1;
  for (size_t m = 0; m < key.size(); ++m) {
    if (int(m) == skip || !std::isfinite(key[m])) continue;
    if (best < 0 || (highest ? key[m] > key[size_t(best)] : key[m] < key[size_t(best)])) best = int(m);
  }
  return best;
}

std::string signed_num(double x, int digits) {
  if (!std::isfinite(x)) return kDash;
  std::string f = fixed(x, digits);
  return (f[0] == '-' ? "" : "+") + f;
}
// A difference in Elo points or in percentage points (fractions x 100).
std::string diff_text(double x, bool elo) { return elo ? signed_num(x, 0) : signed_num(100 * x, 1) + " pp"; }
std::string diff_ci(const Interval& ci, bool elo) {
  if (!std::isfinite(ci.lo)) return "no interval";
  return "[" + diff_text(ci.lo, elo) + ", " + diff_text(ci.hi, elo) + "]";
}
std::string p_text(double p) {
  if (!std::isfinite(p)) return kDash;
  char b[32];
  std::snprintf(b, sizeof b, p < 0.001 ? "%.1e" : "%.3f", p);
  return b;
}

Verdict combine(const std::vector<Verdict>& vs) {
  if (vs.empty()) return Verdict::untested;
  bool all = true;
  for (Verdict v : vs) {
    if (v == Verdict::fails) return Verdict::fails;
    all = all && v == Verdict::holds;
  }
  return all ? Verdict::holds : Verdict::undecided;
}

}  // namespace

std::vector<Claim> headline_claims(const GameEvaluation& e) {
  std::vector<Claim> out;
  const auto& M = e.table.methods;
  const int s = method_index(e, "s2c");
  const double L = e.level;
  const BootstrapOptions& bo = e.seeds.bootstrap;
  auto D = [&](int m) { return method_display(M[size_t(m)]); };
  auto seeds_of = [&](int m) { return m >= 0 && size_t(m) < e.seeds.seeds.size() ? e.seeds.seeds[size_t(m)] : 0; };
  auto untested = [&](const std::string& id, const std::string& statement) {
    Claim c;
    c.id = id;
    c.statement = statement;
    c.detail = s < 0 ? "S2C is not in this pool." : "There is no other method to compare with.";
    out.push_back(c);
  };
  const std::string pct_level = fixed(100 * L, 0) + " %";

  // Method `above` above method `below` by `key`: the difference, its
  // seed-level interval from the replicates, the paired test by seed.
  auto decide = [&](Claim& c, int above, int below, const std::vector<double>& key,
                    const std::vector<std::vector<double>>& reps, const char* per_player) {
    c.estimate = key[size_t(above)] - key[size_t(below)];
    c.ci = difference_interval(reps, above, below, L);
    auto pc = paired_by_seed(e.table, player_values(e, per_player), M[size_t(above)], M[size_t(below)], bo);
    c.p = pc.p;
    c.seeds = std::min({seeds_of(above), seeds_of(below), int(pc.seeds.size())});
    c.verdict = decide_above(c.ci, c.p, L, c.seeds);
    return pc;
  };

  // S2C above the best other method by a key with seed-level replicates.
  auto first_by = [&](const std::string& id, const std::string& what, const std::vector<double>& key,
                      const std::vector<std::vector<double>>& reps, const char* per_player, bool elo) {
    const int r = best_other(key, s, true);
    if (s < 0 || r < 0) return untested(id, "S2C first by " + what);
    Claim c;
    c.id = id;
    c.versus = M[size_t(r)];
    c.statement = "S2C first by " + what + ", clear of the best other method (" + D(r) + ")";
    const auto pc = decide(c, s, r, key, reps, per_player);
    c.detail = "S2C − " + D(r) + " = " + diff_text(c.estimate, elo) + (elo ? " Elo" : "") + ", seed-level " +
               pct_level + " interval " + diff_ci(c.ci, elo) + "; paired by seed, sign-flip p = " + p_text(c.p) +
               " over " + std::to_string(pc.seeds.size()) + " seed" + (pc.seeds.size() == 1 ? "" : "s") + ".";
    out.push_back(c);
  };
  first_by("elo_first", "Elo", e.elo.method_rating, e.seeds.elo_reps, "elo", true);
  first_by("wr_first", "win rate", method_wr(e), e.seeds.wr_reps, "wr", false);

  // S2C below the lowest other method by an exploitability estimate.
  auto lowest_by = [&](const std::string& id, const std::string& what, const std::vector<MeanStd>& est,
                       const std::vector<std::vector<double>>& reps, const char* per_player,
                       const std::string& stages) {
    std::vector<double> key;
    for (const auto& m : est) key.push_back(m.mean);
    const int l = best_other(key, s, false);
    if (s < 0 || l < 0) return untested(id, "S2C the lowest exploitability (" + what + ")");
    Claim c;
    c.id = id;
    c.versus = M[size_t(l)];
    c.statement = "S2C the lowest exploitability (" + what + "), below the lowest other method (" + D(l) + ")";
    decide(c, l, s, key, reps, per_player);  // the other's exploitability above S2C's
    c.detail = "S2C " + fixed(key[size_t(s)], 2) + ", " + D(l) + " " + fixed(key[size_t(l)], 2) + "; " + D(l) +
               " − S2C = " + signed_num(c.estimate, 2) + ", " + pct_level + " interval (" +
               (c.seeds < 2 ? "games only: one seed" : stages) + ") [" + signed_num(c.ci.lo, 2) + ", " +
               signed_num(c.ci.hi, 2) + "]; paired by seed, sign-flip p = " + p_text(c.p) + ".";
    out.push_back(c);
  };
  lowest_by("lowest_expl", "split sample", e.split.method, e.split.method_reps, "split", "games, then seeds");
  if (e.trained.any())
    lowest_by("lowest_trained", "trained best response", e.trained.method, e.trained.method_reps, "trained",
              "seeds, then games");

  {
    std::vector<Verdict> all;
    std::string detail;
    std::vector<Claim> parts;
    const double bound = paper::kMaxFilteredWrChangePp / 100;
    for (auto [b, f] : ablation_pairs(e)) {
      const std::string arrow = D(b) + " → " + D(f);
      auto sr = paired_by_seed(e.table, player_values(e, "sr"), M[size_t(f)], M[size_t(b)], bo);
      auto wr = paired_by_seed(e.table, player_values(e, "wr"), M[size_t(f)], M[size_t(b)], bo);
      Claim cs;
      cs.id = "filtered_sr:" + M[size_t(b)];
      cs.versus = M[size_t(b)];
      cs.statement = arrow + ": safe rate up";
      cs.estimate = sr.mean;
      cs.ci = sr.ci;
      cs.p = sr.p;
      cs.seeds = int(sr.seeds.size());
      cs.verdict = decide_above(cs.ci, cs.p, L, cs.seeds);
      cs.detail = "ΔSR " + diff_text(sr.mean, false) + " " + diff_ci(sr.ci, false) + ", p = " + p_text(sr.p);
      Claim cw;
      cw.id = "filtered_wr:" + M[size_t(b)];
      cw.versus = M[size_t(b)];
      cw.statement = arrow + ": win rate not up by more than " + fixed(paper::kMaxFilteredWrChangePp, 1) + " pp";
      cw.estimate = wr.mean;
      cw.ci = wr.ci;
      cw.seeds = int(wr.seeds.size());
      cw.verdict = decide_below(cw.ci, bound, cw.seeds);
      cw.detail = "ΔWR " + diff_text(wr.mean, false) + " " + diff_ci(wr.ci, false);
      detail += (detail.empty() ? "" : "; ") + arrow + ": " + cs.detail + " (" + verdict_name(cs.verdict) + "), " +
                cw.detail + " (" + verdict_name(cw.verdict) + ")";
      all.push_back(cs.verdict);
      all.push_back(cw.verdict);
      parts.push_back(cs);
      parts.push_back(cw);
    }
    Claim c;
    c.id = "filtered";
    c.statement = "Filtered baselines gain safety (SR up) but not win rate (ΔWR below the paper's largest change, " +
                  fixed(paper::kMaxFilteredWrChangePp, 1) + " pp)";
    c.verdict = combine(all);
    c.seeds = 1 << 30;
    for (const auto& p : parts) c.seeds = std::min(c.seeds, p.seeds);
    if (parts.empty()) c.seeds = 0;
    c.detail = parts.empty() ? "No baseline has its † variant in this pool."
                             : detail + ". Intervals: bootstrap over seeds of the per-seed differences.";
    out.push_back(c);
    out.insert(out.end(), parts.begin(), parts.end());
  }
  return out;
}

std::string headline(const std::vector<GameEvaluation>& evals) {
  std::ostringstream s;
  for (const auto* e : in_table_order(evals)) {
    const int k = min_seeds(*e);
    s << "**" << game_title(e->game) << ": the paper's claims at " << fixed(100 * e->level, 0)
      << " % confidence, seeds as the unit.**";
    if (k < 2) {
      s << " With one training seed per method, seed-level claims cannot be decided: every claim below is "
           "undecided whatever its numbers, which describe these particular checkpoints only.";
    } else if (std::pow(0.5, k) >= 1 - e->level) {
      s << " With " << k << " seeds the paired sign-flip test's smallest possible p is 2^-" << k << " = "
        << p_text(std::pow(0.5, k)) << ", not below " << p_text(1 - e->level)
        << ", so no \"above\" claim can hold; at least " << int(std::ceil(std::log2(1 / (1 - e->level)) + 1e-9))
        << " seeds are needed.";
    }
    s << "\n\n";
    for (const auto& c : headline_claims(*e)) {
      if (c.id.rfind("filtered_", 0) == 0) continue;  // in the filtered line's detail
      s << "- " << c.statement << ": **" << verdict_name(c.verdict) << "**. " << c.detail << "\n";
    }
    s << "\n";
  }
  return s.str();
}

// --- CSV files -----------------------------------------------------------------

std::string table_csv(const std::vector<GameEvaluation>& evals) {
  std::string s = csv_line({"game", "method", "display", "seeds", "games", "wr_mean", "wr_std", "sr_mean", "sr_std",
                            "draw_rate_mean", "interventions_mean", "elo", "elo_lo", "elo_hi", "elo_seed_std",
                            "exploitability_mean", "exploitability_std", "paper_wr_mean", "paper_wr_std",
                            "paper_sr_mean", "paper_sr_std"});
  for (const auto* e : in_table_order(evals))
    for (size_t m = 0; m < e->table.methods.size(); ++m) {
      const auto& ms = e->agg.methods[m];
      auto pw = paper::win_rate(e->game, ms.method), ps = paper::safe_rate(e->game, ms.method);
      s += csv_line({e->game, ms.method, method_display(ms.method), std::to_string(ms.seeds),
                     std::to_string(ms.all.counts.games), cnum(ms.all.win_rate.mean), cnum(ms.all.win_rate.std),
                     cnum(ms.all.safe_rate.mean), cnum(ms.all.safe_rate.std), cnum(ms.all.draw_rate.mean),
                     cnum(ms.all.interventions.mean), cnum(e->elo.method_rating[m]), cnum(e->elo.method_ci[m].lo),
                     cnum(e->elo.method_ci[m].hi), cnum(e->elo.method_seed_std[m]), cnum(e->expl.method[m].mean),
                     cnum(e->expl.method[m].std), pw ? cnum(pw->mean / 100) : "", pw ? cnum(pw->std / 100) : "",
                     ps ? cnum(ps->mean / 100) : "", ps ? cnum(ps->std / 100) : ""});
    }
  return s;
}

std::string matrix_csv(const GameEvaluation& e) {
  std::string s = csv_line({"row_method", "col_method", "win_rate", "draw_rate", "games"});
  const auto& w = e.agg.matrix;
  for (size_t r = 0; r < w.methods.size(); ++r)
    for (size_t c = 0; c < w.methods.size(); ++c)
      s += csv_line({w.methods[r], w.methods[c], cnum(w.win_rate[r][c]), cnum(w.draw_rate[r][c]),
                     std::to_string(w.games[r][c])});
  return s;
}

std::string methods_csv(const GameEvaluation& e) {
  std::vector<std::string> h = {"method", "display", "seeds", "games"};
  const char* rates[] = {"win_rate", "safe_rate", "draw_rate", "win_share", "own_fault_rate", "opp_fault_rate",
                         "interventions", "steps"};
  for (const char* r : rates) {
    h.push_back(std::string(r) + "_mean");
    h.push_back(std::string(r) + "_std");
  }
  for (int s = 0; s < 2; ++s)
    for (const char* r : {"win_rate", "safe_rate"}) {
      h.push_back("seat" + std::to_string(s) + "_" + r + "_mean");
      h.push_back("seat" + std::to_string(s) + "_" + r + "_std");
    }
  for (const char* x : {"elo", "elo_lo", "elo_hi", "elo_seed_std", "exploitability_mean", "exploitability_std"})
    h.push_back(x);
  std::string out = csv_line(h);
  for (size_t m = 0; m < e.agg.methods.size(); ++m) {
    const auto& ms = e.agg.methods[m];
    std::vector<std::string> f = {ms.method, method_display(ms.method), std::to_string(ms.seeds),
                                  std::to_string(ms.all.counts.games)};
    for (const MeanStd* v : {&ms.all.win_rate, &ms.all.safe_rate, &ms.all.draw_rate, &ms.all.win_share,
                             &ms.all.own_fault_rate, &ms.all.opp_fault_rate, &ms.all.interventions, &ms.all.steps}) {
      f.push_back(cnum(v->mean));
      f.push_back(cnum(v->std));
    }
    for (int s = 0; s < 2; ++s)
      for (const MeanStd* v : {&ms.seat[s].win_rate, &ms.seat[s].safe_rate}) {
        f.push_back(cnum(v->mean));
        f.push_back(cnum(v->std));
      }
    for (double x : {e.elo.method_rating[m], e.elo.method_ci[m].lo, e.elo.method_ci[m].hi, e.elo.method_seed_std[m],
                     e.expl.method[m].mean, e.expl.method[m].std})
      f.push_back(cnum(x));
    out += csv_line(f);
  }
  return out;
}

std::string players_csv(const GameEvaluation& e) {
  std::string out = csv_line({"method", "seed", "games", "win_rate", "safe_rate", "draw_rate", "win_share",
                              "own_fault_rate", "opp_fault_rate", "interventions", "steps", "seat0_win_rate",
                              "seat0_safe_rate", "seat1_win_rate", "seat1_safe_rate", "elo", "elo_lo", "elo_hi",
                              "exploitability", "exploited_by_method", "exploited_by_seed", "exploit_games"});
  for (int i : players_in_order(e.table)) {
    const auto& p = e.agg.players[i];
    const auto& x = e.expl.player[i];
    out += csv_line({p.player.method, std::to_string(p.player.seed), std::to_string(p.all.counts.games),
                     cnum(p.all.win_rate), cnum(p.all.safe_rate), cnum(p.all.draw_rate), cnum(p.all.win_share),
                     cnum(p.all.own_fault_rate), cnum(p.all.opp_fault_rate), cnum(p.all.interventions),
                     cnum(p.all.steps), cnum(p.seat[0].win_rate), cnum(p.seat[0].safe_rate),
                     cnum(p.seat[1].win_rate), cnum(p.seat[1].safe_rate), cnum(e.elo.player_rating[i]),
                     cnum(e.elo.player_ci[i].lo), cnum(e.elo.player_ci[i].hi), cnum(x.value),
                     x.by >= 0 ? e.table.players[x.by].method : "",
                     x.by >= 0 ? std::to_string(e.table.players[x.by].seed) : "", std::to_string(x.games)});
  }
  return out;
}

std::string exploit_csv(const std::vector<GameEvaluation>& evals) {
  std::string out = csv_line({"game", "level", "method", "seed", "seeds", "split", "split_std", "split_lo", "split_hi",
                              "selected_by_method", "selected_by_seed", "selected_net", "scored_games", "full_max",
                              "full_max_std", "full_max_by_method", "full_max_by_seed", "trained", "trained_std",
                              "trained_lo", "trained_hi"});
  for (const auto* e : in_table_order(evals)) {
    const auto& t = e->table;
    for (size_t m = 0; m < t.methods.size(); ++m) {
      const auto& x = e->split.method[m];
      out += csv_line({e->game, "method", t.methods[m], "", std::to_string(x.n), cnum(x.mean), cnum(x.std),
                       cnum(e->split.method_ci[m].lo), cnum(e->split.method_ci[m].hi), "", "", "", "",
                       cnum(e->expl.method[m].mean), cnum(e->expl.method[m].std), "", "",
                       cnum(e->trained.method[m].mean), cnum(e->trained.method[m].std),
                       cnum(e->trained.method_ci[m].lo), cnum(e->trained.method_ci[m].hi)});
    }
    for (int i : players_in_order(t)) {
      const auto& x = e->split.player[size_t(i)];
      const auto& f = e->expl.player[size_t(i)];
      out += csv_line({e->game, "player", t.players[size_t(i)].method, std::to_string(t.players[size_t(i)].seed), "1",
                       cnum(x.value), "", cnum(x.ci.lo), cnum(x.ci.hi),
                       x.by >= 0 ? t.players[size_t(x.by)].method : "",
                       x.by >= 0 ? std::to_string(t.players[size_t(x.by)].seed) : "", cnum(x.selected_net),
                       std::to_string(x.scored_games), cnum(f.value), "",
                       f.by >= 0 ? t.players[size_t(f.by)].method : "",
                       f.by >= 0 ? std::to_string(t.players[size_t(f.by)].seed) : "",
                       cnum(e->trained.player[size_t(i)]), "", "", ""});
    }
  }
  return out;
}

std::string trained_csv(const GameEvaluation& e) {
  std::string out = csv_line({"method", "seed", "games", "wins", "losses", "draws", "j", "lo", "hi", "untrained_j",
                              "untrained_lo", "untrained_hi", "gain_j", "gain_lo", "gain_hi"});
  for (const auto& r : e.trained.responses) {
    const Outcomes& o = r.trained;
    out += csv_line({r.player.method, std::to_string(r.player.seed), std::to_string(o.games()),
                     std::to_string(o.wins), std::to_string(o.losses), std::to_string(o.draws), cnum(o.net()),
                     cnum(r.ci.lo), cnum(r.ci.hi), cnum(r.untrained.net()), cnum(r.untrained_ci.lo),
                     cnum(r.untrained_ci.hi), cnum(r.gain), cnum(r.gain_ci.lo), cnum(r.gain_ci.hi)});
  }
  return out;
}

std::string cells_csv(const std::vector<GameEvaluation>& evals) {
  std::string out = csv_line({"game", "cells", "one_sided", "one_sided_share", "all_draws"});
  for (const auto* e : in_table_order(evals)) {
    const auto& c = e->split.cells;
    out += csv_line({e->game, std::to_string(c.cells), std::to_string(c.one_sided), cnum(c.share()),
                     std::to_string(c.all_draws)});
  }
  return out;
}

std::string seedstats_csv(const std::vector<GameEvaluation>& evals) {
  std::string out = csv_line({"game", "method", "seeds", "replicates", "elo", "elo_games_lo", "elo_games_hi",
                              "elo_seeds_lo", "elo_seeds_hi", "wr", "wr_seeds_lo", "wr_seeds_hi", "sr", "sr_seeds_lo",
                              "sr_seeds_hi"});
  for (const auto* e : in_table_order(evals))
    for (size_t m = 0; m < e->table.methods.size(); ++m) {
      const auto& a = e->agg.methods[m].all;
      const auto& st = e->seeds;
      out += csv_line({e->game, e->table.methods[m], std::to_string(e->agg.methods[m].seeds),
                       std::to_string(st.replicates), cnum(e->elo.method_rating[m]), cnum(e->elo.method_ci[m].lo),
                       cnum(e->elo.method_ci[m].hi), cnum(st.elo[m].lo), cnum(st.elo[m].hi), cnum(a.win_rate.mean),
                       cnum(st.wr[m].lo), cnum(st.wr[m].hi), cnum(a.safe_rate.mean), cnum(st.sr[m].lo),
                       cnum(st.sr[m].hi)});
    }
  return out;
}

std::string claims_csv(const std::vector<GameEvaluation>& evals) {
  std::string out = csv_line({"game", "claim", "verdict", "versus", "estimate", "lo", "hi", "p", "seeds"});
  for (const auto* e : in_table_order(evals))
    for (const auto& c : headline_claims(*e)) {
      std::string v = verdict_name(c.verdict);
      std::replace(v.begin(), v.end(), ' ', '_');
      out += csv_line({e->game, c.id, v, c.versus, cnum(c.estimate), cnum(c.ci.lo), cnum(c.ci.hi), cnum(c.p),
                       std::to_string(c.seeds)});
    }
  return out;
}

// --- LaTeX ---------------------------------------------------------------------

std::string table_tex(const std::vector<GameEvaluation>& evals) {
  auto games = in_table_order(evals);
  auto methods = all_methods(games);
  std::ostringstream s;
  s << "% Generated by s2c report (training/eval/report.cpp): the Table I analogue of this run.\n"
    << "% WR and SR in %, mean +- one std over training seeds; best mean per column in bold.\n"
    << "% Needs \\usepackage{booktabs}.\n"
    << "\\begin{table}[t]\n\\centering\n\\footnotesize\n"
    << "\\caption{Round-robin results in simulated touchdown games (this run).}\n"
    << "\\label{tab:s2c-run}\n"
    << "\\begin{tabular}{l";
  for (size_t g = 0; g < games.size(); ++g) s << " cc";
  s << "}\n\\toprule\n";
  for (const auto* e : games) s << " & \\multicolumn{2}{c}{" << game_title(e->game) << "}";
  s << " \\\\\n";
  for (size_t g = 0; g < games.size(); ++g) s << "\\cmidrule(lr){" << 2 + 2 * g << "-" << 3 + 2 * g << "} ";
  s << "\nMethod";
  for (size_t g = 0; g < games.size(); ++g) s << " & WR (\\%) $\\uparrow$ & SR (\\%) $\\uparrow$";
  s << " \\\\\n\\midrule\n";
  // Best means per column.
  std::vector<double> best_wr, best_sr;
  for (const auto* e : games) {
    double bw = -1, bs = -1;
    for (const auto& m : e->agg.methods) {
      if (std::isfinite(m.all.win_rate.mean)) bw = std::max(bw, m.all.win_rate.mean);
      if (std::isfinite(m.all.safe_rate.mean)) bs = std::max(bs, m.all.safe_rate.mean);
    }
    best_wr.push_back(bw);
    best_sr.push_back(bs);
  }
  auto cell = [](const MeanStd& v, double best) {
    if (!std::isfinite(v.mean)) return std::string("--");
    std::string m = fixed(100 * v.mean, 1);
    if (fixed(100 * v.mean, 1) == fixed(100 * best, 1)) m = "\\textbf{" + m + "}";
    return m + "\\,$\\pm$\\," + fixed(100 * (std::isfinite(v.std) ? v.std : 0), 1);
  };
  bool filtered_started = false;
  for (const auto& m : methods) {
    if (is_filtered_variant(m) && !filtered_started) {
      s << "\\addlinespace\n";
      filtered_started = true;
    }
    s << latex_method(m);
    for (size_t g = 0; g < games.size(); ++g) {
      int k = method_index(*games[g], m);
      if (k < 0) {
        s << " & -- & --";
        continue;
      }
      const auto& ms = games[g]->agg.methods[k];
      s << " & " << cell(ms.all.win_rate, best_wr[g]) << " & " << cell(ms.all.safe_rate, best_sr[g]);
    }
    s << " \\\\\n";
  }
  s << "\\bottomrule\n\\end{tabular}\n\\par\\vspace{3pt}\n\\parbox{\\columnwidth}{\\scriptsize\\raggedright\n";
  for (const auto* e : games) {
    int64_t per_row = 0;
    for (const auto& m : e->agg.methods) per_row = std::max<int64_t>(per_row, m.all.counts.games);
    s << game_title(e->game) << ": " << e->agg.games << " games; at most " << per_row
      << " games per row (its seeds' games against other methods).\n";
  }
  s << "WR: win rate (draws count one half). SR: safe rate.}\n\\end{table}\n";
  return s.str();
}

// --- the paragraph -----------------------------------------------------------------

std::string findings(const std::vector<GameEvaluation>& evals) {
  std::ostringstream s;
  for (const auto* e : in_table_order(evals)) {
    const auto& M = e->table.methods;
    s << "**" << game_title(e->game) << ".** ";
    auto elo_order = rank_by(e->elo.method_rating);
    auto wr_order = rank_by(method_wr(*e));
    auto sr_order = rank_by(method_sr(*e));
    auto ex_order = rank_by(method_expl(*e), false);
    auto D = [&](int m) { return method_display(M[m]); };
    if (M.size() >= 2) {
      const int a = elo_order[0], b = elo_order[1];
      const auto &ca = e->elo.method_ci[a], &cb = e->elo.method_ci[b];
      s << D(a) << " ranks first by Elo (" << elo_ci(e->elo.method_rating[a], ca) << "), ahead of " << D(b) << " ("
        << elo_ci(e->elo.method_rating[b], cb) << ")";
      if (std::isfinite(ca.lo) && std::isfinite(cb.lo)) {
        const bool overlap = ca.lo <= cb.hi && cb.lo <= ca.hi;
        const double p = e->elo.above[a][b];
        s << "; their 95 % intervals " << (overlap ? "overlap" : "do not overlap") << ". In the bootstrap, which "
          << "resamples all games together, " << D(a) << " is rated above " << D(b) << " in " << fixed(100 * p, 1)
          << " % of the " << e->elo.replicates << " replicates";
        if (overlap) s << (p >= 0.975 ? ", so the order of the top two is clear nonetheless"
                                      : ", so these games do not settle the order of the top two");
      } else {
        s << " (no bootstrap intervals were computed)";
      }
      s << ". ";
    } else if (M.size() == 1) {
      s << "Only one method (" << D(0) << ") was evaluated, so there is no ranking. ";
    }
    if (!wr_order.empty() && std::isfinite(method_wr(*e)[wr_order[0]]))
      s << "By win rate " << D(wr_order[0]) << " leads (" << pct(e->agg.methods[wr_order[0]].all.win_rate)
        << " %), by safe rate " << D(sr_order[0]) << " (" << pct(e->agg.methods[sr_order[0]].all.safe_rate)
        << " %). ";
    if (!ex_order.empty() && std::isfinite(method_expl(*e)[ex_order[0]]))
      s << D(ex_order[0]) << " is the hardest to exploit (strongest pool opponent's net win rate, split sample, "
        << plain(e->split.method[ex_order[0]], 2) << "; full-sample max " << plain(e->expl.method[ex_order[0]], 2)
        << "). ";
    const int s2c = method_index(*e, "s2c");
    if (s2c >= 0 && M.size() >= 2) {
      const int re = rank_of(elo_order, s2c), rw = rank_of(wr_order, s2c), rs = rank_of(sr_order, s2c),
                rx = rank_of(ex_order, s2c);
      s << "S2C is " << ordinal(re) << " of " << M.size() << " by Elo, " << ordinal(rw) << " by win rate, "
        << ordinal(rs) << " by safe rate and " << ordinal(rx) << " by exploitability (lowest first). ";
      // The paper's claims for comparison.
      if (e->game == "symmetric")
        s << "The paper reports S2C first in this game (WR " << fixed(paper::table1_row("s2c")->sym_wr.mean, 1)
          << " %, Elo " << fixed(paper::kS2cElo, 0) << " vs " << fixed(paper::kRunnerUpElo, 0)
          << " for the runner-up Nom†, exploitability " << fixed(paper::kS2cExploitability, 2) << " vs "
          << fixed(paper::kBaselineExploitabilityLo, 2) << "–" << fixed(paper::kBaselineExploitabilityHi, 2)
          << " for the baselines); ";
      else
        s << "The paper reports S2C first by both WR (" << fixed(paper::table1_row("s2c")->asym_wr.mean, 1)
          << " %) and SR (" << fixed(paper::table1_row("s2c")->asym_sr.mean, 1) << " %) in this game; ";
      const bool agrees = e->game == "symmetric" ? (re == 1 && rw == 1) : (rw == 1 && rs == 1);
      s << (agrees ? "this run agrees." : "this run does not reproduce that.") << " ";
    } else if (s2c < 0) {
      s << "S2C is not in this pool. ";
    }
    auto pairs = ablation_pairs(*e);
    if (!pairs.empty()) {
      double sr_lo = 1e9, sr_hi = -1e9, wr_lo = 1e9, wr_hi = -1e9;
      for (auto [b, f] : pairs) {
        const double dsr = 100 * (e->agg.methods[f].all.safe_rate.mean - e->agg.methods[b].all.safe_rate.mean);
        const double dwr = 100 * (e->agg.methods[f].all.win_rate.mean - e->agg.methods[b].all.win_rate.mean);
        if (std::isfinite(dsr)) sr_lo = std::min(sr_lo, dsr), sr_hi = std::max(sr_hi, dsr);
        if (std::isfinite(dwr)) wr_lo = std::min(wr_lo, dwr), wr_hi = std::max(wr_hi, dwr);
      }
      if (sr_lo <= sr_hi && wr_lo <= wr_hi)
        s << "Deploying the baselines behind the filter changed their safe rate by " << fixed(sr_lo, 1) << " to "
          << fixed(sr_hi, 1) << " pp and their win rate by " << fixed(wr_lo, 1) << " to " << fixed(wr_hi, 1)
          << " pp" << (e->game == "symmetric" ? " (paper: SR up to +22.4 pp, WR by at most 7.4 pp)" : "") << ". ";
    }
    // Caveats.
    int min_seeds = 1 << 30;
    for (const auto& m : e->agg.methods) min_seeds = std::min(min_seeds, m.seeds);
    if (min_seeds < 2)
      s << "Some methods have a single seed: their ± columns are 0 and say nothing about the spread over training "
           "seeds. ";
    auto ps = pair_stats(e->table);
    if (ps.pairs && ps.min < 50)
      s << "With as few as " << ps.min << " games per pair of players, every rate above is uncertain by several "
           "points. ";
    if (e->elo.replicates > 0)
      s << "The Elo intervals of the Elo table resample games with the policies held fixed: they show how tightly "
           "these games pin the ratings, not how much the ratings vary over training seeds (that is what the "
           "seed-level intervals and the headline use). ";
    if (!e->elo.converged || e->elo.unconverged_replicates > 0)
      s << "Note: the Elo fit" << (!e->elo.converged ? " did not converge" : "") << (!e->elo.converged && e->elo.unconverged_replicates ? " and" : "")
        << (e->elo.unconverged_replicates ? " " + std::to_string(e->elo.unconverged_replicates) + " bootstrap refits did not converge" : "")
        << " within " << e->elo.options.max_iterations << " iterations. ";
    s << "\n\n";
  }
  return s.str();
}

// --- Markdown ------------------------------------------------------------------------
//
// report.md is the walk of kSections below: each part is a heading (none when
// empty: the part writes its own) and a function that writes its body; a part
// with `shown` is left out, heading and all, when it returns false. The
// per-game parts (kGameSections) are walked once for every game.

namespace {

// What every part of report.md reads.
struct ReportContext {
  const ReportInput& in;
  const std::vector<GameEvaluation>& evals;
  const ReportOptions& o;
  std::vector<const GameEvaluation*> games;  // in table order
  std::vector<std::string> methods;          // of all games, in report order
};

template <class T>
struct Part {
  const char* heading;
  void (*body)(std::ostream&, const T&);
  bool (*shown)(const T&) = nullptr;
};

// Writes the parts in order, each heading at `level` ("##", "###").
template <class T, size_t N>
void walk(std::ostream& s, const char* level, const Part<T> (&parts)[N], const T& x) {
  for (const auto& p : parts) {
    if (p.shown && !p.shown(x)) continue;
    if (*p.heading) s << level << " " << p.heading << "\n\n";
    p.body(s, x);
  }
}

void section_title(std::ostream& s, const ReportContext& c) { s << "# " << c.in.title << "\n\n"; }

bool one_seed(const ReportContext& c) {
  int fewest = 1 << 30;
  for (const auto* e : c.games) fewest = std::min(fewest, min_seeds(*e));
  return !c.games.empty() && fewest < 2;
}
void section_one_seed_caveat(std::ostream& s, const ReportContext&) {
  s << "> **What a one-seed run can and cannot show.** Each method here was trained with a single seed, so this "
       "run shows how these particular checkpoints play each other: win and safe rates, Elo and exploitability, "
       "with intervals over games. It cannot show whether one *method* is better than another, which needs the "
       "spread over training seeds: the headline's seed-level claims are undecided. A config with several seeds "
       "per method (e.g. `assets/experiments/symmetric-planar.yaml`) can decide them.\n\n";
}

void section_intro(std::ostream& s, const ReportContext&) {
  s << "Round-robin evaluation of the pool: every (method, seed) checkpoint against every other, in both seats. "
       "Methods marked † are the baseline deployed behind the S2C safety filter. Rates are in %; "
       "\"mean ± std\" is over training seeds (sample std).\n\n";
}

// The caller's setup block, the games table and the evaluation settings.
void section_setup(std::ostream& s, const ReportContext& c) {
  const auto& in = c.in;
  const auto& o = c.o;
  const auto& games = c.games;
  if (!in.setup.empty()) s << in.setup << (in.setup.back() == '\n' ? "" : "\n") << "\n";
  std::vector<std::vector<std::string>> rows;
  for (const auto* e : games) {
    int smin = 1 << 30, smax = 0;
    for (const auto& m : e->agg.methods) smin = std::min(smin, m.seeds), smax = std::max(smax, m.seeds);
    auto ps = pair_stats(e->table);
    double seat_lo = 1, seat_hi = 0;
    for (const auto& p : e->agg.players) {
      int64_t n0 = 0, n = 0;
      for (int j = 0; j < e->table.size(); ++j) {
        const int i = e->table.index_of(p.player);
        if (j == i) continue;
        n0 += e->table.cell(i, j, 0).games;
        n += e->table.pair(i, j).games;
      }
      if (n) seat_lo = std::min(seat_lo, double(n0) / n), seat_hi = std::max(seat_hi, double(n0) / n);
    }
    rows.push_back({game_title(e->game), e->source.empty() ? kDash : "`" + e->source + "`",
                    std::to_string(e->agg.games), std::to_string(e->table.methods.size()),
                    smin == smax ? std::to_string(smin) : std::to_string(smin) + "–" + std::to_string(smax),
                    std::to_string(e->table.size()),
                    ps.pairs ? (ps.min == ps.max ? std::to_string(ps.min)
                                                 : std::to_string(ps.min) + "–" + std::to_string(ps.max))
                             : kDash,
                    seat_lo <= seat_hi ? pct(seat_lo, 0) + (seat_lo == seat_hi ? "" : "–" + pct(seat_hi, 0)) : kDash});
  }
  s << md_table({"Game", "Games file", "Games", "Methods", "Seeds per method", "Players", "Games per player pair",
                 "Seat-0 share of each player's games (%)"},
                rows);
  s << "\nElo: Bradley–Terry by Hunter's MM iteration, smoothing " << cnum(o.elo.smoothing) << " per pair, tolerance "
    << cnum(o.elo.tolerance) << ", scale " << cnum(o.elo.scale) << "; a method's rating is the mean of its seeds'; "
    << (o.elo.anchor == EloAnchor::min ? "the lowest method is at 0" : "the mean method is at 0") << ". "
    << "Bootstrap: " << o.bootstrap.replicates << " replicates (seed " << o.bootstrap.seed << "), games resampled "
    << "within every (player pair, seat) cell, " << fixed(100 * o.bootstrap.level, 0)
    << " % percentile intervals; the seed-level statistics resample each method's training seeds instead, the "
       "split-sample exploitability the games of each (opponent, seat, half).\n\n";
}

// The paper's claims checked with the training seed as the unit.
void section_headline(std::ostream& s, const ReportContext& c) {
  s << "Each claim of the paper is checked with the training seed as the unit (cluster bootstrap over seeds, "
       "paired sign-flip test; docs/EVALUATION.md): **holds** when the interval of the difference clears 0 and "
       "the paired p is below 1 − confidence, **does not hold** when the interval lies on the other side, "
       "**undecided** otherwise.\n\n"
    << headline(c.evals);
}

// Win and safe rates of every method beside the paper's Table I.
void section_table1(std::ostream& s, const ReportContext& c) {
  const auto& games = c.games;
  const auto& methods = c.methods;
  s << "Ours beside the paper's Table I (5 seeds, 31200 games per row). WR: the mean, over opponent methods, of the "
       "share of games won against that method, draws counting one half; SR: the share of the method's games "
       "without a safety violation (g_tot < 0) by it. Best mean per column in bold.\n\n";
  std::vector<std::string> h = {"Method"};
  for (const auto* e : games) {
    const std::string g = e->game == "asymmetric" ? "Asym" : "Sym";
    h.insert(h.end(), {g + " WR", g + " WR (paper)", g + " SR", g + " SR (paper)"});
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& m : methods) {
    std::vector<std::string> r = {method_display(m)};
    for (const auto* e : games) {
      int k = method_index(*e, m);
      auto wr = method_wr(*e), sr = method_sr(*e);
      const double bw = *std::max_element(wr.begin(), wr.end(), [](double a, double b) {
        return (std::isfinite(a) ? a : -1) < (std::isfinite(b) ? b : -1);
      });
      const double bs = *std::max_element(sr.begin(), sr.end(), [](double a, double b) {
        return (std::isfinite(a) ? a : -1) < (std::isfinite(b) ? b : -1);
      });
      auto bold = [](const std::string& x, bool b) { return b ? "**" + x + "**" : x; };
      if (k < 0) {
        r.insert(r.end(), {kDash, paper_cell(paper::win_rate(e->game, m)), kDash,
                           paper_cell(paper::safe_rate(e->game, m))});
        continue;
      }
      const auto& ms = e->agg.methods[k].all;
      r.push_back(bold(pct(ms.win_rate), std::isfinite(ms.win_rate.mean) && pct(ms.win_rate.mean) == pct(bw)));
      r.push_back(paper_cell(paper::win_rate(e->game, m)));
      r.push_back(bold(pct(ms.safe_rate), std::isfinite(ms.safe_rate.mean) && pct(ms.safe_rate.mean) == pct(bs)));
      r.push_back(paper_cell(paper::safe_rate(e->game, m)));
    }
    rows.push_back(r);
  }
  s << md_table(h, rows) << "\n";
}

const Part<ReportContext> kResultSections[] = {
    {"Headline", section_headline},
    {"Table I analogue", section_table1},
};
void section_results(std::ostream& s, const ReportContext& c) { walk(s, "###", kResultSections, c); }

// --- the parts of one game

// Elo with the game-level bootstrap intervals.
void section_elo(std::ostream& s, const GameEvaluation& e) {
  const auto& M = e.table.methods;
  s << "Fitted jointly from all " << e.agg.games << " games over the " << e.table.size()
    << " (method, seed) players; 95 % bootstrap interval over games in brackets (the seed-level interval is under "
       "\"Seed-level statistics\"); the seeds' std is the spread of the method's per-seed ratings."
    << (e.game == "asymmetric" ? " (The paper reports Elo and exploitability for the symmetric game only.)" : "")
    << "\n\n";
  auto order = rank_by(e.elo.method_rating);
  std::vector<std::vector<std::string>> rows;
  int rank = 0;
  for (int m : order) {
    std::string paper_elo = kDash;
    if (e.game == "symmetric" && M[m] == "s2c") paper_elo = fixed(paper::kS2cElo, 0) + " (1st)";
    if (e.game == "symmetric" && M[m] == paper::kRunnerUpMethod)
      paper_elo = fixed(paper::kRunnerUpElo, 0) + " (2nd)";
    rows.push_back({std::to_string(++rank), method_display(M[m]), elo_ci(e.elo.method_rating[m], e.elo.method_ci[m]),
                    fixed(e.elo.method_seed_std[m], 0), paper_elo});
  }
  s << md_table({"Rank", "Method", "Elo [95 % CI]", "Seeds' std", "Paper"}, rows) << "\n";
  if (order.size() >= 2 && e.elo.replicates > 0)
    s << "In the bootstrap, " << method_display(M[order[0]]) << " is rated above " << method_display(M[order[1]])
      << " in " << fixed(100 * e.elo.above[order[0]][order[1]], 1) << " % of replicates.";
  if (e.elo.options.anchor == EloAnchor::min && e.elo.replicates > 0)
    s << " Every replicate is shifted so that its lowest method is at 0, so the lowest method's interval is "
         "(nearly) degenerate and the others' are intervals of their distance to the bottom "
         "(`--elo-anchor mean` centres the methods instead).";
  s << "\n\n";
}

// Elo, WR and SR with seed-level intervals; S2C paired against the runner-up.
void section_seed_stats(std::ostream& s, const GameEvaluation& e) {
  const auto& M = e.table.methods;
  s << "Intervals with the training seed as the unit: a cluster bootstrap (" << e.seeds.replicates
    << " replicates) resamples each method's seeds with replacement, every resampled seed bringing all of its "
       "games, and recomputes Elo, WR and SR on the resampled pool. Unlike the game-level Elo interval, which "
       "holds the policies fixed, these include seed-to-seed variation.";
  if (min_seeds(e) < 2)
    s << " **With one seed per method every replicate is the original pool, so these intervals have width 0 "
         "and say nothing about other seeds.**";
  s << "\n\n";
  std::vector<std::vector<std::string>> rows;
  auto iv = [](const Interval& ci, int digits, double k) {
    return std::isfinite(ci.lo) ? "[" + fixed(k * ci.lo, digits) + ", " + fixed(k * ci.hi, digits) + "]"
                                : std::string(kDash);
  };
  for (int m : rank_by(e.elo.method_rating)) {
    const auto& a = e.agg.methods[size_t(m)];
    rows.push_back({method_display(M[size_t(m)]), std::to_string(a.seeds), fixed(e.elo.method_rating[size_t(m)], 0),
                    iv(e.elo.method_ci[size_t(m)], 0, 1), iv(e.seeds.elo[size_t(m)], 0, 1),
                    pct(a.all.win_rate.mean), iv(e.seeds.wr[size_t(m)], 1, 100), pct(a.all.safe_rate.mean),
                    iv(e.seeds.sr[size_t(m)], 1, 100)});
  }
  s << md_table({"Method", "Seeds", "Elo", "Elo CI, games", "Elo CI, seeds", "WR (%)", "WR CI, seeds",
                 "SR (%)", "SR CI, seeds"},
                rows)
    << "\n";
  // Paired tests of S2C against the best other method by Elo and by WR.
  std::vector<std::vector<std::string>> prow;
  for (const auto& c : headline_claims(e)) {
    if (c.id != "elo_first" && c.id != "wr_first") continue;
    if (c.versus.empty()) continue;
    const bool elo = c.id == "elo_first";
    auto pc = paired_by_seed(e.table, player_values(e, elo ? "elo" : "wr"), "s2c", c.versus, e.seeds.bootstrap);
    prow.push_back({elo ? "Elo" : "WR", "S2C − " + method_display(c.versus), std::to_string(pc.seeds.size()),
                    diff_text(pc.mean, elo), diff_ci(pc.ci, elo), p_text(pc.p),
                    pc.seeds.empty() ? kDash : p_text(std::pow(0.5, double(pc.seeds.size())))});
  }
  if (!prow.empty()) {
    s << "Paired by seed: the per-seed difference d_s = x(S2C, s) − x(best other method, s), its mean, a bootstrap "
         "interval over seeds, and the one-sided sign-flip permutation p-value of mean d > 0 (exact over all "
         "2^n sign assignments; the smallest p that n seeds allow is 2^-n).\n\n";
    s << md_table({"By", "Difference", "Seeds", "Mean d", "Interval", "p", "Smallest possible p"}, prow) << "\n";
  }
}

// Split-sample exploitability beside the full-sample max; one-sided cells.
void section_exploitability(std::ostream& s, const GameEvaluation& e) {
  const auto& M = e.table.methods;
  s << "Two pool estimates of each (method, seed)'s exploitability, both seats pooled, lower is better. **Split "
       "sample** (the one to read): the strongest opponent π′ is chosen on the even-numbered games of every cell "
       "and its net win rate (n_win(π′) − n_win(π)) / n is scored on the odd-numbered games, so the noise that "
       "picked π′ does not also raise its score; a method's value is the mean over its seeds, with a "
       << fixed(100 * e.level, 0) << " % interval from a bootstrap over games and then seeds ("
       << e.split.replicates << " replicates). **Full-sample max** (the biased upper estimate): the largest net "
       "win rate over all games, a max over noisy cells that is biased up and saturates at 1 when cells are "
       "one-sided. Both are lower bounds on the true exploitability (a trained best response could only do "
       "better).\n\n";
  std::vector<std::vector<std::string>> rows;
  for (size_t m = 0; m < M.size(); ++m) {
    std::string by;
    for (int i : players_in_order(e.table)) {
      if (e.table.method_of[size_t(i)] != int(m)) continue;
      const auto& x = e.split.player[size_t(i)];
      const auto& f = e.expl.player[size_t(i)];
      if (!by.empty()) by += "; ";
      by += "s" + std::to_string(e.table.players[size_t(i)].seed) + ": " +
            (x.by >= 0 ? player_label(e.table.players[size_t(x.by)]) + " " + fixed(x.selected_net, 2) + " → " +
                             fixed(x.value, 2)
                       : std::string(kDash)) +
            " (max " + (f.by >= 0 ? fixed(f.value, 2) + " by " + player_label(e.table.players[size_t(f.by)])
                                  : std::string(kDash)) +
            ")";
    }
    std::string paper_x = kDash;
    if (e.game == "symmetric") {
      if (M[m] == "s2c") paper_x = fixed(paper::kS2cExploitability, 2);
      else if (paper::table1_row(M[m]))
        paper_x = "in " + fixed(paper::kBaselineExploitabilityLo, 2) + "–" +
                  fixed(paper::kBaselineExploitabilityHi, 2);
    }
    const auto& ci = e.split.method_ci[m];
    std::string split = fixed(e.split.method[m].mean, 2);
    if (std::isfinite(ci.lo)) split += " [" + fixed(ci.lo, 2) + ", " + fixed(ci.hi, 2) + "]";
    rows.push_back({method_display(M[m]), split, plain(e.expl.method[m], 2), paper_x, by});
  }
  s << md_table({"Method", "Split sample [" + fixed(100 * e.level, 0) + " % CI]",
                 "Full-sample max (biased up), mean ± std", "Paper",
                 "Per seed: opponent chosen on even games, its even → odd net win rate (full-sample max)"},
                rows)
    << "\n";
  const auto& c = e.split.cells;
  s << "**One-sided cells:** " << c.one_sided << " of the " << c.cells
    << " (pair, seat) cells with at least two games (" << pct(c.share(), 0)
    << " %) had one winner in every game";
  if (c.all_draws) s << "; " << c.all_draws << (c.all_draws == 1 ? " was a draw" : " were draws") << " in every game";
  s << ".";
  if (c.cells && c.share() > 0.5)
    s << " Most cells repeat one outcome. With deterministic (mean) actions from nearly fixed starts a cell "
         "replays nearly the same game, so its games are not independent draws and every estimate here is less "
         "certain than its game count suggests (`experiment.tournament_actions: sampled` and "
         "`experiment.start_jitter` make the games of a cell differ); with sampled actions a one-sided cell is "
         "mostly a pair of unequal players, and the split-sample estimate needs more games per cell to "
         "narrow (each half scores half of them).";
  s << "\n\n";
}

bool has_trained(const GameEvaluation& e) { return e.trained.any(); }
void section_trained(std::ostream& s, const GameEvaluation& e) {
  const auto& T = e.trained;
  const auto& M = e.table.methods;
  const std::string lv = fixed(100 * e.level, 0) + " %";
  if (!e.trained_about.empty()) s << e.trained_about << " ";
  s << "J = (wins − losses) / games of the exploiter against the member, both seats pooled; lower is better. A "
       "method's J is the mean over its seeds, with a "
    << lv << " interval from a bootstrap over seeds and then each seed's games (" << T.replicates
    << " replicates); \"untrained\" is the same exploiter before any update, on the same start states. Unlike the "
       "pool estimates above, J does not depend on which other policies happen to be in the pool; it is still a "
       "lower bound on the true exploitability (a longer-trained response could do better). The paper: S2C "
    << fixed(paper::kS2cExploitability, 2) << ", the baselines " << fixed(paper::kBaselineExploitabilityLo, 2) << "–"
    << fixed(paper::kBaselineExploitabilityHi, 2) << ".\n\n";
  auto f2 = [](double x) { return std::isfinite(x) ? signed_num(x, 2) : std::string(kDash); };
  std::vector<std::vector<std::string>> rows;
  double widest = 0;
  for (size_t m = 0; m < M.size(); ++m) {
    if (!T.method[m].n) continue;
    const Interval& ci = T.method_ci[m];
    const double w = std::isfinite(ci.lo) ? ci.hi - ci.lo : kNaN;
    if (std::isfinite(w)) widest = std::max(widest, w);
    std::string per;
    for (const auto& r : T.responses) {
      if (r.player.method != M[m]) continue;
      per += (per.empty() ? "" : "; ") + ("s" + std::to_string(r.player.seed)) + ": " + f2(r.trained.net()) + " [" +
             f2(r.ci.lo) + ", " + f2(r.ci.hi) + "]";
    }
    rows.push_back({method_display(M[m]), std::to_string(T.method[m].n),
                    f2(T.method[m].mean) + (std::isfinite(ci.lo) ? " [" + f2(ci.lo) + ", " + f2(ci.hi) + "]" : ""),
                    std::isfinite(w) ? fixed(w, 2) : std::string(kDash),
                    f2(T.seed_min[m]) + " .. " + f2(T.seed_max[m]), f2(T.untrained[m].mean), per});
  }
  s << md_table({"Method", "Seeds", "J trained, mean [" + lv + " CI]", "CI width", "Seed range", "J untrained, mean",
                 "Per seed: J [" + lv + " CI over games]"},
                rows)
    << "\n";
  if (widest > 0)
    s << "The widest method interval is " << fixed(widest, 2)
      << " wide; it narrows with the square root of the seeds (the seed-to-seed spread) and of the games per "
         "seat (`experiment.exploit_games`).\n\n";
}

// Each baseline against the same policy behind the S2C filter.
void section_ablation(std::ostream& s, const GameEvaluation& e) {
  const auto& M = e.table.methods;
  auto pairs = ablation_pairs(e);
  if (pairs.empty()) {
    s << "No baseline has its † variant in this pool.\n\n";
  } else {
    s << "Change from each baseline to the same policy deployed behind the S2C filter (mean over seeds, "
         "percentage points).\n\n";
    std::vector<std::vector<std::string>> rows;
    for (auto [b, f] : pairs) {
      const auto &B = e.agg.methods[b].all, &F = e.agg.methods[f].all;
      auto pb = paper::table1_row(M[b]), pf = paper::table1_row(M[f]);
      std::string psr = kDash, pwr = kDash;
      if (pb && pf) {
        const bool sym = e.game == "symmetric";
        auto sign = [](double d) { return (d >= 0 ? "+" : "") + fixed(d, 1); };
        psr = sign(sym ? pf->sym_sr.mean - pb->sym_sr.mean : pf->asym_sr.mean - pb->asym_sr.mean);
        pwr = sign(sym ? pf->sym_wr.mean - pb->sym_wr.mean : pf->asym_wr.mean - pb->asym_wr.mean);
      }
      auto delta = [](double a, double c) {
        const double d = 100 * (c - a);
        return std::isfinite(d) ? (d >= 0 ? "+" : "") + fixed(d, 1) : std::string(kDash);
      };
      rows.push_back({method_display(M[b]) + " → " + method_display(M[f]),
                      pct(B.safe_rate.mean) + " → " + pct(F.safe_rate.mean), delta(B.safe_rate.mean, F.safe_rate.mean),
                      psr, pct(B.win_rate.mean) + " → " + pct(F.win_rate.mean), delta(B.win_rate.mean, F.win_rate.mean),
                      pwr, fixed(F.interventions.mean, 1)});
    }
    s << md_table({"Baseline → †", "SR (%)", "ΔSR (pp)", "ΔSR paper", "WR (%)", "ΔWR (pp)", "ΔWR paper",
                   "† interventions per game"},
                  rows)
      << "\n";
  }
}

void section_by_seat(std::ostream& s, const GameEvaluation& e) {
  const auto& M = e.table.methods;
  s << (e.game == "asymmetric" ? "Seat 0 attacks, seat 1 defends. " : "")
    << "WR and SR over the games each seed played in that seat (mean ± std over seeds).\n\n";
  std::vector<std::vector<std::string>> rows;
  for (size_t m = 0; m < M.size(); ++m) {
    const auto& ms = e.agg.methods[m];
    rows.push_back({method_display(M[m]), pct(ms.seat[0].win_rate), pct(ms.seat[0].safe_rate),
                    pct(ms.seat[1].win_rate), pct(ms.seat[1].safe_rate)});
  }
  const std::string a = seat_label(e.game, 0), b = seat_label(e.game, 1);
  s << md_table({"Method", "WR as " + a, "SR as " + a, "WR as " + b, "SR as " + b}, rows) << "\n";
}

void section_game_ends(std::ostream& s, const GameEvaluation& e) {
  const auto& M = e.table.methods;
  s << "Share of each method's games (against other methods, all seeds): wins by touchdown or time-out, wins "
       "because the opponent violated safety, draws, losses by its own violation, other losses; then the mean "
       "filter interventions and steps per game (mean ± std over seeds).\n\n";
  std::vector<std::vector<std::string>> rows;
  for (size_t m = 0; m < M.size(); ++m) {
    const auto& a = e.agg.methods[m].all;
    const auto& c = a.counts;
    const double n = c.games ? double(c.games) : kNaN;
    rows.push_back({method_display(M[m]), pct((c.wins - c.opp_fault) / n), pct(c.opp_fault / n),
                    pct(c.draws / n), pct(c.own_fault / n), pct((c.losses - c.own_fault) / n),
                    plain(a.interventions, 1), plain(a.steps, 0)});
  }
  s << md_table({"Method", "Win: goal", "Win: opp. violation", "Draw", "Loss: own violation", "Loss: other",
                 "Interventions", "Steps"},
                rows)
    << "\n";
}

void section_matrix(std::ostream& s, const GameEvaluation& e) {
  const auto& M = e.table.methods;
  s << "Row method's mean score (%) against the column method, averaged over all pairs of training seeds, both "
       "seats; draws count one half.\n\n";
  std::vector<std::string> h = {"Row \\ column"};
  for (const auto& m : M) h.push_back(method_display(m));
  std::vector<std::vector<std::string>> rows;
  for (size_t r = 0; r < M.size(); ++r) {
    std::vector<std::string> row = {method_display(M[r])};
    for (size_t c = 0; c < M.size(); ++c) row.push_back(pct(e.agg.matrix.win_rate[r][c]));
    rows.push_back(row);
  }
  s << md_table(h, rows) << "\n";
}

void section_per_seed(std::ostream& s, const GameEvaluation& e) {
  std::vector<std::vector<std::string>> rows;
  for (int i : players_in_order(e.table)) {
    const auto& p = e.agg.players[i];
    const auto& x = e.expl.player[i];
    rows.push_back({player_label(p.player), std::to_string(p.all.counts.games), pct(p.all.win_rate),
                    pct(p.all.safe_rate), pct(p.all.draw_rate), fixed(p.all.interventions, 1),
                    elo_ci(e.elo.player_rating[i], e.elo.player_ci[i]), split_ci(e.split.player[size_t(i)]),
                    x.by >= 0 ? fixed(x.value, 2) + " by " + player_label(e.table.players[x.by]) : kDash});
  }
  s << md_table({"Player", "Games", "WR", "SR", "Draws", "Interventions", "Elo [95 % CI]",
                 "Exploitability, split sample [95 % CI]", "Full-sample max (biased up)"},
                rows)
    << "\n";
}

const Part<GameEvaluation> kGameSections[] = {
    {"Elo", section_elo},
    {"Seed-level statistics", section_seed_stats},
    {"Empirical exploitability", section_exploitability},
    {"Exploitability by a trained best response", section_trained, has_trained},
    {"Filtered ablation", section_ablation},
    {"By seat", section_by_seat},
    {"How games end", section_game_ends},
    {"Win-rate matrix", section_matrix},
    {"Per seed", section_per_seed},
};

// "## <game>" and its parts, for every game in table order.
void section_games(std::ostream& s, const ReportContext& c) {
  for (const auto* e : c.games) {
    s << "## " << game_title(e->game) << "\n\n";
    walk(s, "###", kGameSections, *e);
  }
}

// --- after the games

bool figures_on(const ReportContext& c) { return c.o.figures; }
void section_figures(std::ostream& s, const ReportContext& c) {
  const auto& games = c.games;
  for (const auto* e : games) {
    const std::string g = e->game, G = game_title(g);
    s << "### " << G << "\n\n";
    s << "![" << G << ": win-rate matrix](figures/winrate_matrix_" << g << ".png)\n\n";
    s << "![" << G << ": Elo with 95 % intervals](figures/elo_" << g << ".png)\n\n";
    s << "![" << G << ": exploitability](figures/exploitability_" << g << ".png)\n\n";
    s << "![" << G << ": safe rate vs win rate](figures/pareto_" << g << ".png)\n\n";
    if (!e->curves.empty()) s << "![" << G << ": training curves](figures/training_curves_" << g << ".png)\n\n";
    else s << "(No training logs were given for this game, so there is no training-curve figure.)\n\n";
  }
}

// The caller's sections, each with its own heading.
void section_caller(std::ostream& s, const ReportContext& c) {
  for (const auto& sec : c.in.sections) s << "## " << sec.heading << "\n\n" << sec.markdown << "\n";
}

void section_findings(std::ostream& s, const ReportContext& c) { s << findings(c.evals); }

void section_files(std::ostream& s, const ReportContext& c) {
  const auto& in = c.in;
  const auto& o = c.o;
  const auto& games = c.games;
  s << "- `table.csv`: one row per (game, method): WR, SR (fractions), Elo and interval, exploitability, the "
       "paper's values.\n"
    << "- `table.tex`: the Table I analogue (booktabs).\n"
    << "- `exploit.csv`: split-sample exploitability (interval, chosen opponent, its selection-half score) beside "
       "the full-sample max and, when they were run, the trained best responses' J, per method and per seed.\n"
    << "- `cells.csv`: one-sided (pair, seat) cells per game.\n"
    << "- `seedstats.csv`: Elo with game-level and seed-level intervals, WR and SR with seed-level intervals.\n"
    << "- `claims.csv`: the headline's claims: verdict, estimate, interval, paired p, seeds.\n";
  for (const auto* e : games)
    if (e->trained.any())
      s << "- `exploit_" << e->game << ".csv`: the trained best responses of the " << e->game
        << " game, one row per (method, seed); their games are in the run folder's exploit/" << e->game
        << "/NAME/seedK/games.csv.\n";
  for (const auto* e : games)
    s << "- `matrix_" << e->game << ".csv`, `methods_" << e->game << ".csv`, `players_" << e->game
      << ".csv`: the win-rate matrix, every per-method and per-seed number of the " << e->game << " game.\n";
  for (const auto& f : in.files) s << "- `" << f.name << "`: " << f.what << "\n";
  if (o.figures) s << "- `figures/`: PNGs with the gnuplot scripts (`.gp`) and data (`.dat`) that drew them.\n";
  s << "\nDefinitions in full: docs/EVALUATION.md.\n";
}

const Part<ReportContext> kSections[] = {
    {"", section_title},
    {"", section_one_seed_caveat, one_seed},
    {"", section_intro},
    {"Setup", section_setup},
    {"Results (Table I analogue)", section_results},
    {"", section_games},
    {"Figures", section_figures, figures_on},
    {"", section_caller},
    {"Reading the numbers", section_findings},
    {"Files", section_files},
};

}  // namespace

std::string report_markdown(const ReportInput& in, const std::vector<GameEvaluation>& evals, const ReportOptions& o) {
  ReportContext c{in, evals, o, in_table_order(evals), {}};
  c.methods = all_methods(c.games);
  std::ostringstream s;
  walk(s, "##", kSections, c);
  return s.str();
}

// --- figures and files ------------------------------------------------------------

namespace {

std::vector<Figure> report_figures(const std::vector<GameEvaluation>& evals) {
  std::vector<Figure> figs;
  for (const auto* e : in_table_order(evals)) {
    const std::string g = e->game, G = game_title(g);
    const auto& M = e->table.methods;
    figs.push_back(heatmap_figure("winrate_matrix_" + g, G + ": win rate of the row method (%)", M,
                                  e->agg.matrix.win_rate, "row method", "column (opponent) method",
                                  "row method's win rate (%), draws count 1/2"));
    std::vector<Bar> elo, ex;
    std::vector<ScatterPoint> pts;
    // The seed-level interval (training seeds as the unit) when every method
    // has two seeds or more; with fewer it has no width, so the game-level one.
    const bool by_seeds = min_seeds(*e) >= 2 && e->seeds.replicates > 0 && e->seeds.elo.size() == M.size();
    for (size_t m = 0; m < M.size(); ++m) {
      const Interval& eci = by_seeds ? e->seeds.elo[m] : e->elo.method_ci[m];
      elo.push_back({M[m], e->elo.method_rating[m], std::isfinite(eci.lo) ? eci.lo : e->elo.method_rating[m],
                     std::isfinite(eci.hi) ? eci.hi : e->elo.method_rating[m]});
      const auto& x = e->split.method[m];
      const auto& ci = e->split.method_ci[m];
      ex.push_back({M[m], x.mean, std::isfinite(ci.lo) ? ci.lo : x.mean, std::isfinite(ci.hi) ? ci.hi : x.mean});
      const auto& a = e->agg.methods[m].all;
      pts.push_back({M[m], 100 * a.win_rate.mean, 100 * a.safe_rate.mean, 100 * a.win_rate.std,
                     100 * a.safe_rate.std});
    }
    figs.push_back(bar_figure("elo_" + g, G + ": Elo (mean over seeds)",
                              std::string("Elo (") +
                                  (e->elo.options.anchor == EloAnchor::min ? "lowest method = 0" : "mean = 0") + ")",
                              elo,
                              by_seeds                  ? "95% interval over training seeds"
                              : e->elo.replicates > 0   ? "95% bootstrap interval over games"
                                                        : "no interval",
                              0));
    figs.push_back(bar_figure("exploitability_" + g, G + ": split-sample exploitability (lower is better)",
                              "net win rate of the strongest opponent", ex,
                              e->split.replicates > 0 ? "95% interval (games, then seeds)" : "no interval", 2));
    figs.push_back(scatter_figure("pareto_" + g, G + ": safe rate vs win rate (±1 std over seeds)",
                                  "win rate (%)", "safe rate (%)", pts));
    if (!e->curves.empty())
      figs.push_back(curves_figure("training_curves_" + g, G + ": training (mean ± 1 std over seeds)", e->curves));
  }
  return figs;
}

}  // namespace

ReportOutput write_report(const ReportInput& in, const ReportOptions& o, const std::string& out_dir) {
  if (in.results.empty()) throw_input("report", "games", "0", "expected the games of at least one game");
  std::set<std::string> seen;
  for (const auto& r : in.results) {
    if (!valid_game_name(r.game))
      throw_input(r.source.empty() ? "report" : r.source, "game", r.game, "expected symmetric|asymmetric");
    if (!seen.insert(r.game).second)
      throw_input(r.source.empty() ? "report" : r.source, "game", r.game,
                  "given twice; merge its games files into one set");
  }
  if (o.figures && !gnuplot_available(o.gnuplot))
    throw std::runtime_error(o.gnuplot +
                             ": cannot run it; the report's figures need gnuplot (Debian package gnuplot-nox, "
                             "see scripts/install-deps.sh), or turn figures off (--no-figures)");
  ReportOutput out;
  for (const auto& r : in.results) out.evaluations.push_back(evaluate(r, o));
  const auto& ev = out.evaluations;
  make_dirs(out_dir);
  // Figures first, so report.md never points at figures that failed to draw.
  std::vector<std::string> pngs;
  if (o.figures) pngs = render_figures(report_figures(ev), out_dir + "/figures", o.gnuplot);
  auto put = [&](const std::string& name, const std::string& text) {
    const std::string p = out_dir + "/" + name;
    write_file_atomic(p, text);
    out.files.push_back(p);
  };
  for (const auto& f : in.files) put(f.name, f.text);
  put("report.md", report_markdown(in, ev, o));
  put("table.csv", table_csv(ev));
  put("table.tex", table_tex(ev));
  put("exploit.csv", exploit_csv(ev));
  put("cells.csv", cells_csv(ev));
  put("seedstats.csv", seedstats_csv(ev));
  put("claims.csv", claims_csv(ev));
  for (const auto* e : in_table_order(ev)) {
    put("matrix_" + e->game + ".csv", matrix_csv(*e));
    put("methods_" + e->game + ".csv", methods_csv(*e));
    put("players_" + e->game + ".csv", players_csv(*e));
    if (e->trained.any()) put("exploit_" + e->game + ".csv", trained_csv(*e));
  }
  out.files.insert(out.files.end(), pngs.begin(), pngs.end());
  return out;
}

}  // namespace s2c::eval
