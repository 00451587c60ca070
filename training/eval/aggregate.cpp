#include "training/eval/aggregate.h"

#include <algorithm>
#include <map>

namespace s2c::eval {

MeanStd mean_std(const std::vector<double>& xs) {
  MeanStd r;
  double s = 0;
  for (double x : xs)
    if (!std::isnan(x)) {
      s += x;
      ++r.n;
    }
  if (r.n == 0) return r;
  r.mean = s / r.n;
  double ss = 0;
  for (double x : xs)
    if (!std::isnan(x)) ss += (x - r.mean) * (x - r.mean);
  r.std = r.n > 1 ? std::sqrt(ss / (r.n - 1)) : 0.0;
  return r;
}

void Counts::add(const Counts& o) {
  games += o.games;
  wins += o.wins;
  draws += o.draws;
  losses += o.losses;
  safe += o.safe;
  own_fault += o.own_fault;
  opp_fault += o.opp_fault;
  interventions += o.interventions;
  steps += o.steps;
}

Counts PairTable::pair(int i, int j) const {
  Counts c = cell(i, j, 0);
  c.add(cell(i, j, 1));
  return c;
}

int PairTable::index_of(const Player& p) const {
  auto it = std::lower_bound(players.begin(), players.end(), p);
  return it != players.end() && *it == p ? int(it - players.begin()) : -1;
}

PairTable build_pair_table(const std::vector<GameRecord>& games) {
  PairTable t;
  for (const auto& g : games) {
    t.players.push_back(g.row);
    t.players.push_back(g.col);
  }
  std::sort(t.players.begin(), t.players.end());
  t.players.erase(std::unique(t.players.begin(), t.players.end()), t.players.end());
  std::vector<std::string> ms;
  for (const auto& p : t.players) ms.push_back(p.method);
  t.methods = order_methods(ms);
  for (const auto& p : t.players)
    t.method_of.push_back(int(std::find(t.methods.begin(), t.methods.end(), p.method) - t.methods.begin()));
  t.cells.assign(t.players.size() * t.players.size() * 2, Counts{});

  for (const auto& g : games) {
    const int r = t.index_of(g.row), c = t.index_of(g.col);
    // The row player's side, then the column player's.
    for (int side = 0; side < 2; ++side) {
      const bool row_side = side == 0;
      const Side me = row_side ? Side::row : Side::col;
      const Side opp = row_side ? Side::col : Side::row;
      Counts& k = row_side ? t.cell(r, c, g.row_seat) : t.cell(c, r, 1 - g.row_seat);
      ++k.games;
      if (g.winner == me) ++k.wins;
      else if (g.winner == opp) ++k.losses;
      else ++k.draws;
      const bool violated = row_side ? g.row_violation : g.col_violation;
      if (!violated) ++k.safe;
      if (g.fault == me) ++k.own_fault;
      if (g.fault == opp) ++k.opp_fault;
      k.interventions += row_side ? g.row_interventions : g.col_interventions;
      k.steps += g.steps;
    }
  }
  return t;
}

namespace {

// Rates of player i over its games with seat `seat` (-1: both seats).
Rates player_rates(const PairTable& t, int i, int seat, const AggregateOptions& o) {
  std::vector<Counts> by_method(t.methods.size());
  Rates r;
  for (int j = 0; j < t.size(); ++j) {
    if (j == i) continue;
    if (!o.same_method && t.method_of[j] == t.method_of[i]) continue;
    Counts c = seat < 0 ? t.pair(i, j) : t.cell(i, j, seat);
    by_method[t.method_of[j]].add(c);
    r.counts.add(c);
  }
  std::vector<double> scores;
  for (const auto& c : by_method)
    if (c.games) scores.push_back(c.score());
  r.win_rate = mean_std(scores).mean;
  const Counts& c = r.counts;
  if (c.games) {
    const double n = double(c.games);
    r.safe_rate = c.safe / n;
    r.draw_rate = c.draws / n;
    r.win_share = c.wins / n;
    r.own_fault_rate = c.own_fault / n;
    r.opp_fault_rate = c.opp_fault / n;
    r.interventions = c.interventions / n;
    r.steps = c.steps / n;
  }
  return r;
}

MethodRates method_rates(const std::vector<const Rates*>& seeds) {
  MethodRates m;
  auto over = [&](double Rates::*f) {
    std::vector<double> xs;
    for (const Rates* r : seeds) xs.push_back(r->*f);
    return mean_std(xs);
  };
  m.win_rate = over(&Rates::win_rate);
  m.safe_rate = over(&Rates::safe_rate);
  m.draw_rate = over(&Rates::draw_rate);
  m.win_share = over(&Rates::win_share);
  m.own_fault_rate = over(&Rates::own_fault_rate);
  m.opp_fault_rate = over(&Rates::opp_fault_rate);
  m.interventions = over(&Rates::interventions);
  m.steps = over(&Rates::steps);
  for (const Rates* r : seeds) m.counts.add(r->counts);
  return m;
}

}  // namespace

Aggregate aggregate(const PairTable& t, int64_t games, const AggregateOptions& o) {
  Aggregate a;
  a.games = games;
  for (int i = 0; i < t.size(); ++i) {
    PlayerStats p;
    p.player = t.players[i];
    p.all = player_rates(t, i, -1, o);
    for (int s = 0; s < 2; ++s) p.seat[s] = player_rates(t, i, s, o);
    a.players.push_back(std::move(p));
  }
  for (size_t m = 0; m < t.methods.size(); ++m) {
    MethodStats ms;
    ms.method = t.methods[m];
    std::vector<const Rates*> all, seat0, seat1;
    for (int i = 0; i < t.size(); ++i)
      if (t.method_of[i] == int(m)) {
        ++ms.seeds;
        all.push_back(&a.players[i].all);
        seat0.push_back(&a.players[i].seat[0]);
        seat1.push_back(&a.players[i].seat[1]);
      }
    ms.all = method_rates(all);
    ms.seat[0] = method_rates(seat0);
    ms.seat[1] = method_rates(seat1);
    a.methods.push_back(std::move(ms));
  }
  // Win-rate matrix: mean over seed pairs of the pair's mean score.
  const size_t M = t.methods.size();
  WinRateMatrix& w = a.matrix;
  w.methods = t.methods;
  w.win_rate.assign(M, std::vector<double>(M, kNaN));
  w.draw_rate.assign(M, std::vector<double>(M, kNaN));
  w.games.assign(M, std::vector<int64_t>(M, 0));
  std::vector<std::vector<std::vector<double>>> wr(M, std::vector<std::vector<double>>(M)), dr = wr;
  for (int i = 0; i < t.size(); ++i)
    for (int j = 0; j < t.size(); ++j) {
      Counts c = t.pair(i, j);
      if (!c.games) continue;
      const int a_ = t.method_of[i], b_ = t.method_of[j];
      wr[a_][b_].push_back(c.score());
      dr[a_][b_].push_back(c.draw_rate());
      w.games[a_][b_] += c.games;
    }
  for (size_t x = 0; x < M; ++x)
    for (size_t y = 0; y < M; ++y) {
      w.win_rate[x][y] = mean_std(wr[x][y]).mean;
      w.draw_rate[x][y] = mean_std(dr[x][y]).mean;
    }
  // On the diagonal every game was seen from both of its players' sides.
  for (size_t x = 0; x < M; ++x) w.games[x][x] /= 2;
  return a;
}

Aggregate aggregate(const std::vector<GameRecord>& games, const AggregateOptions& o) {
  return aggregate(build_pair_table(games), int64_t(games.size()), o);
}

}  // namespace s2c::eval
