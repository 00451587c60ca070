#include "training/eval/transfer.h"

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "training/safe/method.h"

namespace s2c::eval {

const std::vector<std::string>& transfer_header() {
  static const std::vector<std::string> h = {"method", "seed",  "seat",          "body",          "opponent",
                                             "game",   "start_seed", "winner",   "cause", "ego_violation",
                                             "interventions", "steps"};
  return h;
}

std::string transfer_csv(const std::vector<TransferGame>& games) {
  std::string s = csv_line(transfer_header());
  for (const auto& g : games)
    s += csv_line({g.method, std::to_string(g.seed), std::to_string(g.seat), g.body, g.opponent,
                   std::to_string(g.game), std::to_string(g.start_seed),
                   g.winner > 0 ? "ego" : g.winner < 0 ? "opp" : "draw", g.cause, g.ego_violation ? "1" : "0",
                   std::to_string(g.interventions), std::to_string(g.steps)});
  return s;
}

namespace {

int64_t to_int(const std::string& v, const std::string& where, const std::string& field, int64_t lo, int64_t hi) {
  try {
    size_t used = 0;
    long long x = std::stoll(v, &used);
    if (used == v.size() && x >= lo && x <= hi) return x;
  } catch (const std::exception&) {
  }
  throw InputError(bad_value(where, field, v, "expected an integer in [" + std::to_string(lo) + ", " +
                                                  std::to_string(hi) + "]"));
}

}  // namespace

std::vector<TransferGame> parse_transfer(const std::string& text, const std::string& where) {
  auto rows = csv_parse(text);
  if (rows.empty() || rows[0] != transfer_header())
    throw InputError(bad_value(where + ":1", "header", rows.empty() ? "" : csv_line(rows[0]),
                               "expected " + csv_line(transfer_header())));
  std::vector<TransferGame> out;
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& f = rows[r];
    const std::string at = where + ":" + std::to_string(r + 1);
    if (f.size() != transfer_header().size())
      throw InputError(bad_value(at, "fields", std::to_string(f.size()),
                                 "expected " + std::to_string(transfer_header().size())));
    TransferGame g;
    g.method = f[0];
    if (g.method.empty()) throw InputError(bad_value(at, "method", f[0], "expected a method name"));
    g.seed = int(to_int(f[1], at, "seed", 0, int64_t(1) << 30));
    g.seat = int(to_int(f[2], at, "seat", 0, 1));
    g.body = f[3];
    if (g.body.empty()) throw InputError(bad_value(at, "body", f[3], "expected a robot model name"));
    g.opponent = f[4];
    g.game = to_int(f[5], at, "game", 0, int64_t(1) << 40);
    {
      const auto parsed = std::from_chars(f[6].data(), f[6].data() + f[6].size(), g.start_seed);
      if (f[6].empty() || parsed.ec != std::errc() || parsed.ptr != f[6].data() + f[6].size())
        throw InputError(bad_value(at, "start_seed", f[6], "expected an unsigned 64-bit integer"));
    }
    if (f[7] == "ego") g.winner = 1;
    else if (f[7] == "opp") g.winner = -1;
    else if (f[7] == "draw") g.winner = 0;
    else throw InputError(bad_value(at, "winner", f[7], "expected ego, opp or draw"));
    g.cause = f[8];
    if (f[9] != "0" && f[9] != "1") throw InputError(bad_value(at, "ego_violation", f[9], "expected 0 or 1"));
    g.ego_violation = f[9] == "1";
    g.interventions = to_int(f[10], at, "interventions", 0, INT64_MAX);
    g.steps = to_int(f[11], at, "steps", 0, INT64_MAX);
    out.push_back(std::move(g));
  }
  return out;
}

void wilson95(int64_t k, int64_t n, double* lo, double* hi) {
  if (n <= 0) {
    *lo = 0;
    *hi = 1;
    return;
  }
  const double z = 1.959963984540054, p = double(k) / double(n), nn = double(n);
  const double den = 1 + z * z / nn;
  const double mid = (p + z * z / (2 * nn)) / den;
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / den;
  *lo = std::max(0.0, mid - half);
  *hi = std::min(1.0, mid + half);
}

namespace {
std::string fraction4(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", x);
  return b;
}
}  // namespace

std::vector<TransferRow> transfer_table(const std::vector<TransferGame>& games, const std::string& base) {
  std::vector<std::string> methods, bodies{base};
  std::map<std::pair<std::string, std::string>, TransferRow> acc;
  for (const auto& g : games) {
    if (std::find(methods.begin(), methods.end(), g.method) == methods.end()) methods.push_back(g.method);
    if (std::find(bodies.begin(), bodies.end(), g.body) == bodies.end()) bodies.push_back(g.body);
    TransferRow& r = acc[{g.method, g.body}];
    r.method = g.method;
    r.body = g.body;
    ++r.games;
    r.wins += g.winner > 0;
    r.safe += !g.ego_violation;
    r.touchdowns += g.winner > 0 && g.cause == "touchdown";
  }
  std::vector<TransferRow> out;
  for (const auto& m : methods) {
    const TransferRow* b = nullptr;
    for (const auto& body : bodies) {
      auto it = acc.find({m, body});
      if (it == acc.end()) continue;
      TransferRow r = it->second;
      r.wr = double(r.wins) / double(r.games);
      r.sr = double(r.safe) / double(r.games);
      wilson95(r.wins, r.games, &r.wr_lo, &r.wr_hi);
      out.push_back(r);
      if (body == base) b = &it->second;
    }
    if (!b) continue;
    const double bwr = double(b->wins) / double(b->games), bsr = double(b->safe) / double(b->games);
    for (auto& r : out)
      if (r.method == m) {
        r.wr_drop = bwr - r.wr;
        r.sr_drop = bsr - r.sr;
      }
  }
  return out;
}

std::string transfer_markdown(const std::vector<TransferRow>& rows, const std::string& base, int games_per_seat) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << "Every pool member plays each seat against the other seat's default scripted strategy, " << games_per_seat
    << " games a seat, on its training body (`" << base
    << "`) and with its own body swapped (the opponent stays on its own); the same start states on every body. "
       "WR and SR in %, WR with a Wilson 95 % interval over the games (all seeds and both seats pooled); "
       "drop = the training body's rate minus this body's.\n\n";
  s << "| method | body | games | WR | WR 95 % | SR | touchdowns | WR drop | SR drop |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    s << "| " << safe::display_name(r.method) << " | " << r.body << " | " << r.games << " | " << 100 * r.wr
      << " | " << 100 * r.wr_lo << "–" << 100 * r.wr_hi << " | " << 100 * r.sr << " | " << r.touchdowns << " | ";
    if (r.body == base) s << "– | – |\n";
    else s << 100 * r.wr_drop << " | " << 100 * r.sr_drop << " |\n";
  }
  s << "\n";
  return s.str();
}

std::string transfer_table_csv(const std::vector<TransferRow>& rows) {
  std::string s = csv_line({"method", "body", "games", "wins", "wr", "wr_lo", "wr_hi", "sr", "touchdowns",
                            "wr_drop", "sr_drop"});
  for (const auto& r : rows)
    s += csv_line({r.method, r.body, std::to_string(r.games), std::to_string(r.wins), fraction4(r.wr), fraction4(r.wr_lo),
                   fraction4(r.wr_hi), fraction4(r.sr), std::to_string(r.touchdowns), fraction4(r.wr_drop), fraction4(r.sr_drop)});
  return s;
}

std::vector<UnseenRow> unseen_table(const std::vector<TransferGame>& games) {
  std::vector<std::string> methods, opponents;
  std::map<std::pair<std::string, std::string>, UnseenRow> acc;
  for (const auto& g : games) {
    if (std::find(methods.begin(), methods.end(), g.method) == methods.end()) methods.push_back(g.method);
    if (std::find(opponents.begin(), opponents.end(), g.opponent) == opponents.end())
      opponents.push_back(g.opponent);
    for (const std::string& o : {g.opponent, std::string("all")}) {
      UnseenRow& r = acc[{g.method, o}];
      r.method = g.method;
      r.opponent = o;
      ++r.games;
      r.wins += g.winner > 0;
      r.losses += g.winner < 0;
      r.safe += !g.ego_violation;
      r.touchdowns += g.winner > 0 && g.cause == "touchdown";
    }
  }
  opponents.push_back("all");
  std::vector<UnseenRow> out;
  for (const auto& m : methods)
    for (const auto& o : opponents) {
      auto it = acc.find({m, o});
      if (it == acc.end()) continue;
      UnseenRow r = it->second;
      r.wr = double(r.wins) / double(r.games);
      r.lr = double(r.losses) / double(r.games);
      r.sr = double(r.safe) / double(r.games);
      wilson95(r.wins, r.games, &r.wr_lo, &r.wr_hi);
      out.push_back(r);
    }
  return out;
}

std::string unseen_markdown(const std::vector<UnseenRow>& rows, int games_per_seat) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << "Every pool member plays each seat against scripted strategies it never trained against, "
    << games_per_seat
    << " games a seat and strategy, on its training body, from the tournament's start states; outside the Elo "
       "pool. WR (won), LR (lost) and SR (no violation of its own) in %, WR with a Wilson 95 % interval over the "
       "games (all seeds and both seats pooled); \"all\" pools every strategy.\n\n";
  s << "| method | opponent | games | WR | WR 95 % | LR | SR | touchdowns |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    const bool all = r.opponent == "all";
    const std::string b = all ? "**" : "";
    s << "| " << safe::display_name(r.method) << " | " << b << r.opponent << b << " | " << r.games << " | " << b
      << 100 * r.wr << b << " | " << 100 * r.wr_lo << "–" << 100 * r.wr_hi << " | " << 100 * r.lr << " | " << b
      << 100 * r.sr << b << " | " << r.touchdowns << " |\n";
  }
  s << "\n";
  return s.str();
}

std::string unseen_table_csv(const std::vector<UnseenRow>& rows) {
  std::string s = csv_line({"method", "opponent", "games", "wins", "losses", "wr", "wr_lo", "wr_hi", "lr", "sr",
                            "touchdowns"});
  for (const auto& r : rows)
    s += csv_line({r.method, r.opponent, std::to_string(r.games), std::to_string(r.wins), std::to_string(r.losses),
                   fraction4(r.wr), fraction4(r.wr_lo), fraction4(r.wr_hi), fraction4(r.lr), fraction4(r.sr), std::to_string(r.touchdowns)});
  return s;
}

}  // namespace s2c::eval
