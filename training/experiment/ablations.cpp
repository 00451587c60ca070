#include "training/experiment/ablations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "backend/base/error.h"
#include "training/eval/aggregate.h"

namespace s2c::experiment {
namespace {

std::string fill(std::string s, const std::string& value) {
  for (size_t p = s.find('%'); p != std::string::npos; p = s.find('%', p + value.size()))
    s.replace(p, 1, value);
  return s;
}

[[noreturn]] void bad(const std::string& entry, const std::string& why) {
  throw_input("config", "experiment.ablations", entry, why);
}

std::string known_list() {
  std::string s;
  for (const auto& k : ablation_registry()) s += (s.empty() ? "" : " | ") + k.name + (k.takes_value ? "=X" : "");
  return s;
}

std::string num(double x, int digits = 1) {
  if (!std::isfinite(x)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}
std::string pct(double x) { return std::isfinite(x) ? num(100 * x, 1) : "–"; }
std::string signed_num(double x) {
  if (!std::isfinite(x)) return "–";
  x = std::round(x);
  if (x == 0) x = 0;  // no "-0"
  char b[32];
  std::snprintf(b, sizeof b, "%+.0f", x);
  return b;
}
std::string cnum(double x) {
  if (!std::isfinite(x)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

}  // namespace

// The registry: one line per ablation (docs/EVALUATION.md "Ablations").
const std::vector<AblationKind>& ablation_registry() {
  static const std::vector<AblationKind> r = {
      {"no_pool", false, "S2C−pool", {"train.pool.prob=0"}, "pure self-play: no opponent pool (p = 0)"},
      {"uniform_pool", false, "S2C−PFSP", {"train.pool.sampling=uniform"},
       "pool opponents drawn uniformly instead of by PFSP"},
      {"shield", false, "S2C shield", {"filter.kind=shield"},
       "the value shield instead of the Q-CBF, in training and deployment"},
      {"kappa", true, "S2C κ=%", {"filter.kappa=%"}, "the Q-CBF's certification level κ = %"},
      {"hull_margin", false, "S2C hull", {"synthesis.closing_weight=0"},
       "stage 1 on the plain hull-distance margin (no fault-attributed closing term), S2C trained and "
       "deployed behind that filter"},
  };
  return r;
}

bool Ablation::own_filter() const {
  for (const auto& o : overrides)
    if (o.rfind("synthesis.", 0) == 0) return true;
  return false;
}

Ablation parse_ablation(const std::string& entry) {
  const size_t eq = entry.find('=');
  const std::string name = entry.substr(0, eq);
  const bool has_value = eq != std::string::npos;
  const std::string value = has_value ? entry.substr(eq + 1) : std::string();
  const AblationKind* kind = nullptr;
  for (const auto& k : ablation_registry())
    if (k.name == name) kind = &k;
  if (!kind) bad(entry, "unknown ablation (expected " + known_list() + ")");
  if (kind->takes_value && (!has_value || value.empty())) bad(entry, "needs a value: " + name + "=X");
  if (!kind->takes_value && has_value) bad(entry, "takes no value: write " + name);
  // The value becomes part of a method name and a folder name.
  for (char c : value)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '.' || c == '-' ||
          c == '_'))
      bad(entry, "the value may hold only letters, digits, '.', '-' and '_'");
  Ablation a;
  a.entry = entry;
  a.id = "s2c-" + name + value;
  a.display = fill(kind->display, value);
  a.what = fill(kind->what, value);
  for (const auto& o : kind->overrides) a.overrides.push_back(fill(o, value));
  // The config keys judge the value (their ranges and choices).
  try {
    AblationTarget t;
    config::apply_overrides(a.overrides, t);
  } catch (const InputError& e) {
    bad(entry, std::string("refused by the config: ") + e.what());
  }
  return a;
}

std::vector<Ablation> parse_ablations(const std::vector<std::string>& entries) {
  std::vector<Ablation> out;
  for (const auto& e : entries) {
    Ablation a = parse_ablation(e);
    for (const auto& b : out)
      if (b.id == a.id) bad(e, "listed twice");
    out.push_back(std::move(a));
  }
  return out;
}

AblationTarget apply_ablation(const Ablation& a, AblationTarget base) {
  config::apply_overrides(a.overrides, base);
  return base;
}

void require_effect(const Ablation& a, const AblationTarget& base) {
  AblationTarget b = base, t = apply_ablation(a, base);
  if (config::to_yaml(t) == config::to_yaml(b))
    bad(a.entry, "changes nothing in this config (it sets " + a.overrides.front() +
                     ", which the config already has): it would only retrain S2C under another name");
}

AblationTables ablation_tables(const std::string& game, const std::vector<Ablation>& ablations,
                               const std::vector<eval::GameRecord>& main_games,
                               const std::vector<eval::GameRecord>& ablation_games, const eval::EloOptions& elo,
                               const eval::BootstrapOptions& boot) {
  using eval::GameRecord;
  // Elo: one fit of the main pool's games and the ablation games.
  std::vector<GameRecord> all = main_games;
  all.insert(all.end(), ablation_games.begin(), ablation_games.end());
  const eval::EloResult er = eval::rate_pool(eval::build_pair_table(all), elo, boot);
  auto method_elo = [&](const std::string& m, double& r, eval::Interval& ci) {
    r = eval::kNaN;
    ci = {};
    for (size_t k = 0; k < er.methods.size(); ++k)
      if (er.methods[k] == m) {
        r = er.method_rating[k];
        if (k < er.method_ci.size()) ci = er.method_ci[k];
      }
  };
  auto player_elo = [&](const eval::Player& p) {
    for (size_t k = 0; k < er.players.size(); ++k)
      if (er.players[k] == p) return er.player_rating[k];
    return eval::kNaN;
  };

  // WR and SR: full S2C from the main tournament; an ablation from its games
  // against the main pool's methods other than S2C (the same opponents).
  struct Row {
    std::string id, display, what;
    eval::MethodStats ms;
    std::vector<eval::PlayerStats> seeds;
    double h2h = eval::kNaN;           // score against full S2C (draws ½), all seeds pooled
    std::map<int, double> h2h_seed;
    double elo = eval::kNaN;
    eval::Interval ci;
  };
  std::vector<Row> rows;
  auto fill_rates = [](Row& row, const eval::Aggregate& ag) {
    for (const auto& m : ag.methods)
      if (m.method == row.id) row.ms = m;
    for (const auto& p : ag.players)
      if (p.player.method == row.id) row.seeds.push_back(p);
  };
  {
    Row s;
    s.id = "s2c";
    s.display = "S2C (full)";
    s.what = "the full method";
    fill_rates(s, eval::aggregate(main_games));
    method_elo("s2c", s.elo, s.ci);
    rows.push_back(std::move(s));
  }
  for (const auto& a : ablations) {
    Row r;
    r.id = a.id;
    r.display = a.display;
    r.what = a.what;
    std::vector<GameRecord> vs_others;
    std::map<int, std::pair<double, double>> h2h;  // seed -> (score, games)
    double sc = 0, n = 0;
    for (const auto& g : ablation_games) {
      if (g.row.method != a.id) continue;
      if (g.col.method == "s2c") {
        const double x = g.winner == eval::Side::row ? 1.0 : g.winner == eval::Side::none ? 0.5 : 0.0;
        sc += x;
        n += 1;
        h2h[g.row.seed].first += x;
        h2h[g.row.seed].second += 1;
      } else {
        vs_others.push_back(g);
      }
    }
    if (n > 0) r.h2h = sc / n;
    for (const auto& [seed, v] : h2h) r.h2h_seed[seed] = v.first / v.second;
    if (!vs_others.empty()) fill_rates(r, eval::aggregate(vs_others));
    method_elo(a.id, r.elo, r.ci);
    rows.push_back(std::move(r));
  }

  std::ostringstream md, csv;
  const bool intervals = er.replicates > 0;
  md << "Each ablation changes one part of S2C (the config overrides of its registry line) and is trained for "
        "every seed like a method, then plays every member of the main pool, both seats, "
     << "the tournament's games per cell from the same start states, outside the main tournament (the tables "
        "above are the pool's alone). WR and SR are against the pool's methods other than S2C (the opponents of "
        "S2C's own WR); \"vs S2C\" is the ablation's score against full S2C (wins + ½ draws, all seeds); Elo is "
        "one fit of the main pool's games and the ablation games"
     << (intervals ? " with a " + num(100 * boot.level, 0) + " % bootstrap interval" : "")
     << ", Δ against full S2C in that fit. A negative Δ (and a score below 50 % against S2C) says the part "
        "the ablation removes helps.\n\n";
  md << "| variant | what it changes | seeds | WR % | SR % | vs S2C % | Elo" << (intervals ? " [CI]" : "")
     << " | Δ Elo | per seed: WR % / Elo |\n|---|---|---|---|---|---|---|---|---|\n";
  csv << "game,variant,id,seed,wr,sr,score_vs_s2c,elo,elo_lo,elo_hi\n";
  const double s2c_elo = rows.front().elo;
  for (const auto& r : rows) {
    std::string ms = pct(r.ms.all.win_rate.mean);
    if (r.ms.seeds > 1) ms += " ± " + pct(r.ms.all.win_rate.std);
    std::string ss = pct(r.ms.all.safe_rate.mean);
    if (r.ms.seeds > 1) ss += " ± " + pct(r.ms.all.safe_rate.std);
    std::string per;
    for (const auto& p : r.seeds)
      per += (per.empty() ? "" : "; ") + std::string("s") + std::to_string(p.player.seed) + ": " +
             pct(p.all.win_rate) + " / " + num(player_elo(p.player), 0);
    md << "| " << r.display << " | " << r.what << " | " << r.ms.seeds << " | " << ms << " | " << ss << " | "
       << (r.id == "s2c" ? std::string("–") : pct(r.h2h)) << " | " << num(r.elo, 0)
       << (intervals ? " [" + num(r.ci.lo, 0) + ", " + num(r.ci.hi, 0) + "]" : "") << " | "
       << (r.id == "s2c" ? std::string("–") : signed_num(r.elo - s2c_elo)) << " | " << per << " |\n";
    csv << game << "," << r.display << "," << r.id << ",all," << cnum(r.ms.all.win_rate.mean) << ","
        << cnum(r.ms.all.safe_rate.mean) << "," << cnum(r.h2h) << "," << cnum(r.elo) << "," << cnum(r.ci.lo) << ","
        << cnum(r.ci.hi) << "\n";
    for (const auto& p : r.seeds) {
      auto h = r.h2h_seed.find(p.player.seed);
      csv << game << "," << r.display << "," << r.id << "," << p.player.seed << "," << cnum(p.all.win_rate) << ","
          << cnum(p.all.safe_rate) << "," << (h == r.h2h_seed.end() ? "" : cnum(h->second)) << ","
          << cnum(player_elo(p.player)) << ",,\n";
    }
  }
  return {md.str(), csv.str()};
}

}  // namespace s2c::experiment
