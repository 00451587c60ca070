// Exports of the trial store: rounds as CSV or JSON (originals kept, outcome
// overrides applied beside them) and the report — the paper's Table II
// analogue per method and robot role: touchdown rate (robot attacking, and
// either seat of the symmetric game) or timeout rate (robot defending), safe
// rate, human peak speed and acceleration mean ± std, n.
//
// Override rules (docs/CONSOLE.md): the latest annotation with an outcome
// override wins. "void" drops the round from the report. robot|human|draw
// replace the winner; when that changes the winner, the effective cause is
// "override" (the recorded cause no longer explains the outcome), so an
// override never invents a touchdown or a time out. Only finished rounds
// count; aborted ones are listed but never counted.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "backend/trial/store.h"

namespace s2c::trial {

struct RoundView {
  RoundRecord round;                    // as stored: the original outcome
  std::vector<Annotation> annotations;  // oldest first
  std::string outcome_override;         // the one applied ("" none)
  std::string winner;                   // effective winner ("" when not finished)
  std::string cause;                    // effective cause
  bool is_void = false;
  bool counted = false;                 // finished and not void: enters the report
};

RoundView apply_annotations(const RoundRecord& r, const std::vector<Annotation>& annotations);
std::vector<RoundView> load_rounds(const TrialStore& store, const RoundFilter& f = {});

// "touchdown" for attacker/player0/player1, "time_out" for defender.
const char* completion_cause(const std::string& role);

struct ReportRow {
  std::string method;
  std::string role;
  std::string task;        // "TDR" or "TOR"
  int n = 0;               // counted rounds
  int left_out = 0;        // aborted, void or unfinished rounds of this method and role
  double task_rate = 0;    // fraction of counted rounds the robot won by its completion cause
  double win_rate = 0;     // fraction the robot won (any cause)
  double safe_rate = 0;    // fraction with robot_safe
  int hps_n = 0, hpa_n = 0;  // counted rounds with a measured HPS / HPA
  double hps_mean = 0, hps_std = 0, hpa_mean = 0, hpa_std = 0;  // sample std (n - 1); 0 when n = 1
};

// Mean and sample standard deviation (n - 1 in the denominator; 0 for one value).
std::pair<double, double> mean_std(const std::vector<double>& v);

// Rows ordered by role (attacker, defender, player0, player1), then method name.
std::vector<ReportRow> compute_report(const std::vector<RoundView>& rounds);
std::string report_markdown(const std::vector<ReportRow>& rows, const std::string& title = "");

std::string rounds_csv(const std::vector<RoundView>& rounds);
// {"format": "s2c-trials", "version": 1, "rounds": [...], "report": [...]}
std::string rounds_json(const std::vector<RoundView>& rounds);

enum class ExportFormat { csv, json, report };
// InputError naming `where` for an unknown format.
ExportFormat parse_export_format(const std::string& s, const std::string& where = "--format");
std::string export_text(const std::vector<RoundView>& rounds, ExportFormat f);

// "2024-05-01T12:00:00.123Z" (UTC, milliseconds).
std::string utc_iso(int64_t utime);

}  // namespace s2c::trial
