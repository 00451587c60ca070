#include "backend/trial/export.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "backend/base/csv.h"
#include "backend/base/error.h"

namespace s2c::trial {

namespace {

int role_rank(const std::string& role) {
  if (role == "attacker") return 0;
  if (role == "defender") return 1;
  if (role == "player0") return 2;
  if (role == "player1") return 3;
  return 4;
}

// Shortest text that reads back as the same double.
std::string num(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string opt_num(const std::optional<double>& v) { return v ? num(*v) : ""; }
std::string opt_time(const std::optional<int64_t>& v) { return v ? utc_iso(*v) : ""; }

nlohmann::json opt_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json opt_json(const std::optional<int64_t>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::string pct(double f) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 100.0 * f);
  return b;
}
std::string pm(double m, double s, int n) {
  if (n == 0) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.2f ± %.2f", m, s);
  return b;
}

}  // namespace

std::string utc_iso(int64_t utime) {
  int64_t sec = utime >= 0 ? utime / 1000000 : -((-utime + 999999) / 1000000);
  int64_t ms = (utime - sec * 1000000) / 1000;
  std::time_t t = static_cast<std::time_t>(sec);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[64];
  std::snprintf(b, sizeof b, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return b;
}

const char* completion_cause(const std::string& role) {
  return role == "defender" ? "time_out" : "touchdown";
}

RoundView apply_annotations(const RoundRecord& r, const std::vector<Annotation>& annotations) {
  RoundView v;
  v.round = r;
  v.annotations = annotations;
  for (const auto& a : annotations)
    if (!a.outcome_override.empty()) v.outcome_override = a.outcome_override;  // latest wins
  const bool finished = r.state == RoundState::finished;
  v.winner = finished ? r.winner : "";
  v.cause = finished ? r.cause : "";
  if (v.outcome_override == "void") {
    v.is_void = true;
  } else if (!v.outcome_override.empty() && finished && v.outcome_override != r.winner) {
    v.winner = v.outcome_override;
    v.cause = "override";
  }
  v.counted = finished && !v.is_void;
  return v;
}

std::vector<RoundView> load_rounds(const TrialStore& store, const RoundFilter& f) {
  std::vector<RoundView> out;
  for (const auto& r : store.rounds(f)) out.push_back(apply_annotations(r, store.annotations(r.id)));
  return out;
}

std::pair<double, double> mean_std(const std::vector<double>& v) {
  if (v.empty()) return {0.0, 0.0};
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  if (v.size() == 1) return {m, 0.0};
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return {m, std::sqrt(ss / static_cast<double>(v.size() - 1))};
}

std::vector<ReportRow> compute_report(const std::vector<RoundView>& rounds) {
  struct Acc {
    ReportRow row;
    int task = 0, wins = 0, safe = 0;
    std::vector<double> hps, hpa;
  };
  std::map<std::pair<std::string, std::string>, Acc> groups;
  for (const auto& v : rounds) {
    Acc& a = groups[{v.round.method, v.round.role}];
    a.row.method = v.round.method;
    a.row.role = v.round.role;
    a.row.task = v.round.role == "defender" ? "TOR" : "TDR";
    if (!v.counted) {
      a.row.left_out++;
      continue;
    }
    a.row.n++;
    if (v.winner == "robot") {
      a.wins++;
      if (v.cause == completion_cause(v.round.role)) a.task++;
    }
    if (v.round.robot_safe.value_or(false)) a.safe++;
    if (v.round.hps) a.hps.push_back(*v.round.hps);
    if (v.round.hpa) a.hpa.push_back(*v.round.hpa);
  }
  std::vector<ReportRow> rows;
  for (auto& [key, a] : groups) {
    ReportRow r = a.row;
    if (r.n > 0) {
      r.task_rate = static_cast<double>(a.task) / r.n;
      r.win_rate = static_cast<double>(a.wins) / r.n;
      r.safe_rate = static_cast<double>(a.safe) / r.n;
    }
    r.hps_n = static_cast<int>(a.hps.size());
    r.hpa_n = static_cast<int>(a.hpa.size());
    std::tie(r.hps_mean, r.hps_std) = mean_std(a.hps);
    std::tie(r.hpa_mean, r.hpa_std) = mean_std(a.hpa);
    rows.push_back(r);
  }
  std::stable_sort(rows.begin(), rows.end(), [](const ReportRow& x, const ReportRow& y) {
    if (role_rank(x.role) != role_rank(y.role)) return role_rank(x.role) < role_rank(y.role);
    if (x.role != y.role) return x.role < y.role;
    return x.method < y.method;
  });
  return rows;
}

std::string report_markdown(const std::vector<ReportRow>& rows, const std::string& title) {
  std::ostringstream s;
  s << "# " << (title.empty() ? "Hardware trials against a human opponent" : title) << "\n\n";
  if (rows.empty()) {
    s << "No rounds.\n";
    return s.str();
  }
  int counted = 0, left = 0;
  for (const auto& r : rows) {
    counted += r.n;
    left += r.left_out;
  }
  s << counted << " rounds counted, " << left
    << " left out (aborted, void or unfinished). Outcome overrides from annotations are applied.\n";
  std::string role;
  for (const auto& r : rows) {
    if (r.role != role) {
      role = r.role;
      const char* head = role == "attacker"   ? "Robot attacking"
                         : role == "defender" ? "Robot defending"
                         : role == "player0"  ? "Robot as player 0 (symmetric)"
                         : role == "player1"  ? "Robot as player 1 (symmetric)"
                                              : role.c_str();
      s << "\n## " << head << "\n\n"
        << "| Method | " << r.task << " (%) | SR (%) | Win (%) | HPS (m/s) | HPA (m/s²) | n | left out |\n"
        << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
    }
    s << "| " << r.method << " | " << (r.n ? pct(r.task_rate) : "–") << " | "
      << (r.n ? pct(r.safe_rate) : "–") << " | " << (r.n ? pct(r.win_rate) : "–") << " | "
      << pm(r.hps_mean, r.hps_std, r.hps_n) << " | " << pm(r.hpa_mean, r.hpa_std, r.hpa_n) << " | "
      << r.n << " | " << r.left_out << " |\n";
  }
  s << "\nTDR/TOR: touchdown/timeout rate (robot won by touchdown / by time out). SR: safe rate "
       "(no robot safety violation). HPS/HPA: the human's peak speed / acceleration per round, "
       "mean ± sample std over rounds.\n";
  return s.str();
}

std::string rounds_csv(const std::vector<RoundView>& rounds) {
  std::string out = csv_line({"id", "session", "method", "role", "game", "state", "armed_utc",
                              "started_utc", "finished_utc", "winner", "cause", "fault",
                              "robot_safe", "duration_s", "hps", "hpa", "interventions",
                              "log_path", "aborted_reason", "outcome_override",
                              "effective_winner", "effective_cause", "void", "counted",
                              "annotations"});
  for (const auto& v : rounds) {
    const RoundRecord& r = v.round;
    std::string notes;
    for (const auto& a : v.annotations) {
      if (a.text.empty()) continue;
      if (!notes.empty()) notes += " | ";
      notes += a.text;
    }
    out += csv_line({std::to_string(r.id), std::to_string(r.session), r.method, r.role, r.game,
                     to_string(r.state), utc_iso(r.armed_us), opt_time(r.started_us),
                     opt_time(r.finished_us), r.winner, r.cause, r.fault,
                     r.robot_safe ? (*r.robot_safe ? "1" : "0") : "", opt_num(r.duration_s),
                     opt_num(r.hps), opt_num(r.hpa), std::to_string(r.interventions), r.log_path,
                     r.aborted_reason, v.outcome_override, v.winner, v.cause,
                     v.is_void ? "1" : "0", v.counted ? "1" : "0", notes});
  }
  return out;
}

std::string rounds_json(const std::vector<RoundView>& rounds) {
  nlohmann::json j;
  j["format"] = "s2c-trials";
  j["version"] = 1;
  j["rounds"] = nlohmann::json::array();
  for (const auto& v : rounds) {
    const RoundRecord& r = v.round;
    nlohmann::json a = nlohmann::json::array();
    for (const auto& n : v.annotations)
      a.push_back({{"id", n.id}, {"time_us", n.time_us}, {"text", n.text},
                   {"outcome_override", n.outcome_override}});
    j["rounds"].push_back({
        {"id", r.id},
        {"session", r.session},
        {"method", r.method},
        {"role", r.role},
        {"game", r.game},
        {"state", to_string(r.state)},
        {"armed_us", r.armed_us},
        {"started_us", opt_json(r.started_us)},
        {"finished_us", opt_json(r.finished_us)},
        {"winner", r.winner},
        {"cause", r.cause},
        {"fault", r.fault},
        {"robot_safe", r.robot_safe ? nlohmann::json(*r.robot_safe) : nlohmann::json(nullptr)},
        {"duration_s", opt_json(r.duration_s)},
        {"hps", opt_json(r.hps)},
        {"hpa", opt_json(r.hpa)},
        {"interventions", r.interventions},
        {"log_path", r.log_path},
        {"aborted_reason", r.aborted_reason},
        {"annotations", a},
        {"effective",
         {{"winner", v.winner},
          {"cause", v.cause},
          {"outcome_override", v.outcome_override},
          {"void", v.is_void},
          {"counted", v.counted}}},
    });
  }
  j["report"] = nlohmann::json::array();
  for (const auto& r : compute_report(rounds))
    j["report"].push_back({{"method", r.method},
                           {"role", r.role},
                           {"task", r.task},
                           {"n", r.n},
                           {"left_out", r.left_out},
                           {"task_rate", r.task_rate},
                           {"win_rate", r.win_rate},
                           {"safe_rate", r.safe_rate},
                           {"hps_n", r.hps_n},
                           {"hps_mean", r.hps_mean},
                           {"hps_std", r.hps_std},
                           {"hpa_n", r.hpa_n},
                           {"hpa_mean", r.hpa_mean},
                           {"hpa_std", r.hpa_std}});
  return j.dump(2) + "\n";
}

ExportFormat parse_export_format(const std::string& s, const std::string& where) {
  if (s == "csv") return ExportFormat::csv;
  if (s == "json") return ExportFormat::json;
  if (s == "report") return ExportFormat::report;
  throw_input(where, "format", s, "expected csv|json|report");
}

std::string export_text(const std::vector<RoundView>& rounds, ExportFormat f) {
  switch (f) {
    case ExportFormat::csv: return rounds_csv(rounds);
    case ExportFormat::json: return rounds_json(rounds);
    case ExportFormat::report: return report_markdown(compute_report(rounds));
  }
  return "";
}

}  // namespace s2c::trial
