#include "training/eval/games.h"

#include <algorithm>
#include <charconv>
#include <map>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/game/referee.h"
#include "training/safe/registry.h"

namespace s2c::eval {

std::string player_label(const Player& p) {
  return method_display(p.method) + "/s" + std::to_string(p.seed);
}

const char* winner_name(Side s) { return s == Side::row ? "row" : s == Side::col ? "col" : "draw"; }
const char* fault_name(Side s) { return s == Side::row ? "row" : s == Side::col ? "col" : ""; }

const std::vector<std::string>& games_header() {
  static const std::vector<std::string> h = {
      "row_method", "row_seed",      "col_method",    "col_seed",          "row_seat",
      "episode",    "start_seed",    "winner",        "cause",             "fault",
      "row_violation", "col_violation", "row_interventions", "col_interventions", "steps"};
  return h;
}

std::vector<std::string> game_fields(const GameRecord& g) {
  return {g.row.method,
          std::to_string(g.row.seed),
          g.col.method,
          std::to_string(g.col.seed),
          std::to_string(g.row_seat),
          std::to_string(g.episode),
          std::to_string(g.start_seed),
          winner_name(g.winner),
          g.cause,
          fault_name(g.fault),
          g.row_violation ? "1" : "0",
          g.col_violation ? "1" : "0",
          std::to_string(g.row_interventions),
          std::to_string(g.col_interventions),
          std::to_string(g.steps)};
}

std::string games_csv(const std::vector<GameRecord>& games) {
  std::string s = csv_line(games_header());
  for (const auto& g : games) s += csv_line(game_fields(g));
  return s;
}

namespace {

bool valid_cause(const std::string& c) {
  using game::Cause;
  for (Cause k : {Cause::Touchdown, Cause::Contact, Cause::Fell, Cause::OutOfBounds, Cause::TimeOut,
                  Cause::Draw})
    if (c == game::cause_name(k)) return true;
  return false;
}

bool valid_method(const std::string& m) {
  if (m.empty()) return false;
  for (char c : m) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '-' || c == '+' || c == '.';
    if (!ok) return false;
  }
  return true;
}

template <class Int>
bool parse_int(const std::string& s, Int& out) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Splits text into (line number, line) pairs; the CSV of games never has
// quoted newlines, so physical lines are records.
std::vector<std::pair<int, std::string>> lines_of(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  int n = 0;
  size_t i = 0;
  while (i <= text.size()) {
    size_t j = text.find('\n', i);
    if (j == std::string::npos) j = text.size();
    std::string line = text.substr(i, j - i);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++n;
    if (!line.empty()) out.emplace_back(n, line);
    if (j == text.size()) break;
    i = j + 1;
  }
  return out;
}

}  // namespace

std::vector<GameRecord> parse_games(const std::string& text, const std::string& where) {
  auto lines = lines_of(text);
  const auto& header = games_header();
  if (lines.empty()) throw_input(where + ":1", "header", "", "empty file; expected the games.csv header");
  {
    auto h = csv_parse(lines[0].second);
    if (h.empty() || h[0] != header) {
      std::string want;
      for (size_t i = 0; i < header.size(); ++i) want += (i ? "," : "") + header[i];
      throw_input(where + ":" + std::to_string(lines[0].first), "header", lines[0].second,
                  "expected the columns " + want);
    }
  }
  std::vector<GameRecord> games;
  games.reserve(lines.size() - 1);
  for (size_t li = 1; li < lines.size(); ++li) {
    const std::string at = where + ":" + std::to_string(lines[li].first);
    auto rows = csv_parse(lines[li].second);
    if (rows.size() != 1 || rows[0].size() != header.size())
      throw_input(at, "fields", std::to_string(rows.empty() ? 0 : rows[0].size()),
                  "expected " + std::to_string(header.size()) + " comma-separated fields");
    const auto& f = rows[0];
    GameRecord g;
    auto method = [&](int i, std::string& m) {
      if (!valid_method(f[i])) throw_input(at, header[i], f[i], "expected a method name ([A-Za-z0-9_.+-]+)");
      m = f[i];
    };
    auto integer = [&](int i, auto& v, long long lo, const char* what) {
      if (!parse_int(f[i], v) || static_cast<long long>(v) < lo) throw_input(at, header[i], f[i], what);
    };
    auto flag = [&](int i, bool& b) {
      if (f[i] != "0" && f[i] != "1") throw_input(at, header[i], f[i], "expected 0 or 1");
      b = f[i] == "1";
    };
    method(0, g.row.method);
    integer(1, g.row.seed, 0, "expected a seed (integer >= 0)");
    method(2, g.col.method);
    integer(3, g.col.seed, 0, "expected a seed (integer >= 0)");
    if (f[4] != "0" && f[4] != "1") throw_input(at, header[4], f[4], "expected 0 or 1");
    g.row_seat = f[4] == "1";
    integer(5, g.episode, 0, "expected an episode index (integer >= 0)");
    if (!parse_int(f[6], g.start_seed)) throw_input(at, header[6], f[6], "expected an unsigned integer");
    if (f[7] == "row") g.winner = Side::row;
    else if (f[7] == "col") g.winner = Side::col;
    else if (f[7] == "draw") g.winner = Side::none;
    else throw_input(at, header[7], f[7], "expected row|col|draw");
    if (!valid_cause(f[8]))
      throw_input(at, header[8], f[8], "expected touchdown|contact|fell|out_of_bounds|time_out|draw");
    g.cause = f[8];
    if (f[9] == "row") g.fault = Side::row;
    else if (f[9] == "col") g.fault = Side::col;
    else if (f[9].empty()) g.fault = Side::none;
    else throw_input(at, header[9], f[9], "expected row, col or empty");
    flag(10, g.row_violation);
    flag(11, g.col_violation);
    integer(12, g.row_interventions, 0, "expected a count (integer >= 0)");
    integer(13, g.col_interventions, 0, "expected a count (integer >= 0)");
    integer(14, g.steps, 0, "expected a step count (integer >= 0)");
    // The rules: a player at fault loses, and only a violation can be at fault.
    if (g.fault != Side::none) {
      Side loser_wins = g.fault == Side::row ? Side::col : Side::row;
      if (g.winner != loser_wins)
        throw_input(at, header[7], f[7],
                    std::string("expected ") + winner_name(loser_wins) + " (fault = " + f[9] +
                        " loses the game)");
      bool v = g.fault == Side::row ? g.row_violation : g.col_violation;
      if (!v)
        throw_input(at, g.fault == Side::row ? header[10] : header[11], "0",
                    "expected 1 (fault = " + f[9] + " needs a violation)");
    }
    games.push_back(std::move(g));
  }
  return games;
}

std::vector<GameRecord> read_games(const std::string& path) { return parse_games(read_file(path), path); }

void write_games(const std::string& path, const std::vector<GameRecord>& games) {
  write_file_atomic(path, games_csv(games));
}

std::vector<GameRecord> merge_games(const std::vector<GameSource>& parts) {
  struct Entry {
    const GameRecord* g;
    const std::string* source;
  };
  using Key = std::tuple<Player, Player, int, int64_t>;
  std::map<Key, Entry> by_key;
  for (const auto& part : parts) {
    for (const auto& g : part.games) {
      Key k{g.row, g.col, g.row_seat, g.episode};
      auto [it, fresh] = by_key.emplace(k, Entry{&g, &part.name});
      if (fresh || *it->second.g == g) continue;
      // Report the conflict the same way whatever the order of the parts.
      std::string a = *it->second.source, b = part.name;
      if (b < a) std::swap(a, b);
      throw_input(a + " and " + b, "game",
                  player_label(g.row) + " vs " + player_label(g.col) + " seat " +
                      std::to_string(g.row_seat) + " episode " + std::to_string(g.episode),
                  "the same game is recorded with different outcomes");
    }
  }
  std::vector<GameRecord> out;
  out.reserve(by_key.size());
  for (const auto& [k, e] : by_key) out.push_back(*e.g);
  return out;
}

std::vector<GameRecord> read_and_merge_games(const std::vector<std::string>& paths) {
  std::vector<GameSource> parts;
  for (const auto& p : paths) parts.push_back({p, read_games(p)});
  return merge_games(parts);
}

// --- method names -----------------------------------------------------------

bool is_filtered_variant(const std::string& m) {
  return m.size() > 2 && m.compare(m.size() - 2, 2, "+f") == 0;
}

std::string base_method(const std::string& m) {
  return is_filtered_variant(m) ? m.substr(0, m.size() - 2) : m;
}

std::string method_display(const std::string& m) { return safe::display_name(m); }

std::vector<std::string> order_methods(std::vector<std::string> methods) {
  std::sort(methods.begin(), methods.end());
  methods.erase(std::unique(methods.begin(), methods.end()), methods.end());
  const int registered = int(safe::method_names().size());
  auto rank = [&](const std::string& m) {
    const int r = safe::method_rank(base_method(m));
    return r < 0 ? 1 << 20 : r + (is_filtered_variant(m) ? registered : 0);
  };
  std::stable_sort(methods.begin(), methods.end(),
                   [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  return methods;
}

}  // namespace s2c::eval
