// `s2c trials list|show|annotate|export|identify`: look at, annotate and export the
// trial store the console writes (backend/trial). Opens the store as a tool:
// never creates it, never disturbs a console that is running a round.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "app/commands.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/comm/log.h"
#include "backend/comm/messages.h"
#include "backend/trial/export.h"
#include "backend/trial/response.h"
#include "backend/trial/store.h"

namespace s2c::app {

namespace {

struct TrialsOptions {
  std::string store;
  int64_t session = 0;  // 0: any
  std::string method;
  std::string role;
  std::string state;
  int64_t round = 0;  // 0: the last round
  std::string text;
  std::string outcome;
  std::string format;
  std::string out;
  std::vector<int64_t> rounds;  // identify: 0 = the last round
  std::string tracker = "robot";
  double physics_dt = 0.005;
  double half_window_s = 0.05;
};

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string fixed(const std::optional<double>& v, int digits) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, *v);
  return b;
}

trial::RoundFilter filter_of(const TrialsOptions& o) {
  trial::RoundFilter f;
  if (o.session > 0) f.session = o.session;
  f.method = o.method;
  if (!o.role.empty() && !trial::valid_role(o.role))
    throw_input("--role", "role", o.role, "expected attacker|defender|player0|player1");
  f.role = o.role;
  if (!o.state.empty()) f.state = trial::parse_round_state(o.state, "--state");
  return f;
}

int64_t resolve_round(const trial::TrialStore& s, int64_t id) {
  if (id < 0) throw_input("ROUND", "round", std::to_string(id), "expected a round id (0: the last)");
  int64_t r = id == 0 ? s.last_round_id() : id;
  if (r == 0 || !s.round(r))
    throw_input(s.path(), "round", std::to_string(id), "no such round");
  return r;
}

void run_list(const TrialsOptions& o) {
  trial::TrialStore s(o.store, trial::StoreMode::tool);
  auto views = trial::load_rounds(s, filter_of(o));
  // Session ids are random 16-digit numbers (docs/CONSOLE.md).
  std::printf("%5s %16s %-10s %-9s %-9s %-7s %-14s %-4s %6s %6s %6s  %s\n", "round", "session", "method",
              "role", "state", "winner", "cause", "safe", "HPS", "HPA", "dur_s", "started (UTC)");
  for (const auto& v : views) {
    const auto& r = v.round;
    std::string winner = v.is_void ? "void" : v.winner;
    if (!v.outcome_override.empty() && !v.is_void && v.winner != r.winner) winner += "*";
    std::printf("%5lld %16lld %-10s %-9s %-9s %-7s %-14s %-4s %6s %6s %6s  %s\n",
                static_cast<long long>(r.id), static_cast<long long>(r.session), r.method.c_str(),
                r.role.c_str(), trial::to_string(r.state), winner.empty() ? "-" : winner.c_str(),
                v.cause.empty() ? (r.aborted_reason.empty() ? "-" : "aborted") : v.cause.c_str(),
                r.robot_safe ? (*r.robot_safe ? "yes" : "no") : "-", fixed(r.hps, 2).c_str(),
                fixed(r.hpa, 2).c_str(), fixed(r.duration_s, 1).c_str(),
                r.started_us ? trial::utc_iso(*r.started_us).c_str() : "-");
  }
  bool starred = false;
  for (const auto& v : views)
    if (!v.is_void && !v.outcome_override.empty() && v.winner != v.round.winner) starred = true;
  std::printf("%zu round(s)%s\n", views.size(),
              starred ? "; * = winner changed by an annotation's outcome override" : "");
}

void run_show(const TrialsOptions& o) {
  trial::TrialStore s(o.store, trial::StoreMode::tool);
  int64_t id = resolve_round(s, o.round);
  auto r = *s.round(id);
  auto v = trial::apply_annotations(r, s.annotations(id));
  auto line = [](const char* k, const std::string& val) {
    std::printf("%-16s %s\n", k, val.empty() ? "-" : val.c_str());
  };
  line("round", std::to_string(r.id));
  line("session", std::to_string(r.session));
  line("method", r.method);
  line("robot role", r.role);
  line("game", r.game);
  line("state", trial::to_string(r.state));
  line("armed", trial::utc_iso(r.armed_us));
  line("started", r.started_us ? trial::utc_iso(*r.started_us) : "");
  line("finished", r.finished_us ? trial::utc_iso(*r.finished_us) : "");
  line("winner", r.winner);
  line("cause", r.cause);
  line("fault", r.fault);
  line("robot safe", r.robot_safe ? (*r.robot_safe ? "yes" : "no") : "");
  line("duration (s)", fixed(r.duration_s, 2));
  line("HPS (m/s)", fixed(r.hps, 3));
  line("HPA (m/s^2)", fixed(r.hpa, 3));
  line("interventions", std::to_string(r.interventions));
  line("log", r.log_path);
  line("aborted reason", r.aborted_reason);
  if (!v.outcome_override.empty())
    line("override", v.outcome_override + " (effective winner " + (v.is_void ? "void" : v.winner) +
                         ", cause " + (v.is_void ? "-" : v.cause) + ")");
  std::printf("annotations      %zu\n", v.annotations.size());
  for (const auto& a : v.annotations)
    std::printf("  %s  %s%s\n", trial::utc_iso(a.time_us).c_str(), a.text.c_str(),
                a.outcome_override.empty() ? "" : (" [outcome: " + a.outcome_override + "]").c_str());
  auto ev = s.events(id);
  std::printf("events           %zu\n", ev.size());
  for (const auto& e : ev)
    std::printf("  %s  %-10s %s\n", trial::utc_iso(e.time_us).c_str(), e.kind.c_str(), e.payload.c_str());
}

void run_annotate(const TrialsOptions& o) {
  if (!trial::valid_override(o.outcome))
    throw_input("--outcome", "outcome", o.outcome, "expected robot|human|draw|void");
  if (o.text.empty() && o.outcome.empty())
    throw_input("--text", "text", o.text, "give a note with --text and/or --outcome");
  trial::TrialStore s(o.store, trial::StoreMode::tool);
  int64_t id = resolve_round(s, o.round);
  int64_t aid = s.annotate(id, now_us(), o.text, o.outcome);
  std::printf("annotated round %lld (annotation %lld)%s\n", static_cast<long long>(id),
              static_cast<long long>(aid),
              o.outcome.empty() ? "" : (", outcome override: " + o.outcome).c_str());
}

void run_export(const TrialsOptions& o) {
  trial::ExportFormat f = trial::parse_export_format(o.format, "--format");
  trial::TrialStore s(o.store, trial::StoreMode::tool);
  auto views = trial::load_rounds(s, filter_of(o));
  std::string text = trial::export_text(views, f);
  if (o.out.empty()) {
    std::cout << text << std::flush;
    return;
  }
  write_file_atomic(o.out, text);
  std::fprintf(stderr, "s2c trials: wrote %s (%zu rounds)\n", o.out.c_str(), views.size());
}

void add_filters(CLI::App* c, TrialsOptions& o) {
  c->add_option("--session", o.session, "only this session (id)");
  c->add_option("--method", o.method, "only this method");
  c->add_option("--role", o.role, "only this robot role: attacker|defender|player0|player1");
  c->add_option("--state", o.state, "only rounds in this state: armed|countdown|running|finished|aborted");
}

// `identify`: the rounds' logs -> per axis, the commanded and the measured
// body velocity over every running stretch (ROBOT_CMD MODE_VELOCITY without
// a gap over 0.2 s, at least 1 s long).
void run_identify(const TrialsOptions& o) {
  using s2c_lcm::robot_cmd_t;
  if (!(o.half_window_s > 0) || o.half_window_s > 1)
    throw_input("s2c trials identify", "--half-window", std::to_string(o.half_window_s), "expected (0, 1] s");
  if (!(o.physics_dt > 0) || o.physics_dt > 0.1)
    throw_input("s2c trials identify", "--physics-dt", std::to_string(o.physics_dt), "expected (0, 0.1] s");
  trial::TrialStore store(o.store, trial::StoreMode::tool);
  std::vector<int64_t> ids = o.rounds.empty() ? std::vector<int64_t>{0} : o.rounds;
  std::array<std::vector<trial::ResponseSegment>, 3> axes;
  int64_t cmds_total = 0, poses_total = 0;
  for (int64_t& id : ids) {
    id = resolve_round(store, id);
    auto r = *store.round(id);
    if (r.log_path.empty())
      throw_input(o.store, "round " + std::to_string(id) + " log_path", "", "the round has no LCM log");
    comm::LogReader log(r.log_path);
    struct Cmd {
      double t;
      std::array<double, 3> v;
    };
    std::vector<Cmd> cmds;
    std::vector<trial::PlanarPose> poses;
    while (auto ev = log.next()) {
      if (ev->channel == comm::channel::kRobotCmd) {
        robot_cmd_t c;
        if (ev->decode_as(c) != comm::DecodeStatus::ok || c.mode != robot_cmd_t::MODE_VELOCITY) continue;
        cmds.push_back({double(c.utime > 0 ? c.utime : ev->utime) * 1e-6, {c.dq[0], c.dq[1], c.dq[2]}});
      } else if (ev->channel == comm::channel::kTrackerPose) {
        s2c_lcm::tracker_pose_t p;
        if (ev->decode_as(p) != comm::DecodeStatus::ok || !p.valid || p.tracker_id != o.tracker) continue;
        const double w = p.orientation[0], x = p.orientation[1], y = p.orientation[2], z = p.orientation[3];
        poses.push_back({double(p.utime > 0 ? p.utime : ev->utime) * 1e-6, p.position[0], p.position[1],
                         std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))});
      }
    }
    std::sort(cmds.begin(), cmds.end(), [](const Cmd& a, const Cmd& b) { return a.t < b.t; });
    std::sort(poses.begin(), poses.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
    cmds_total += int64_t(cmds.size());
    poses_total += int64_t(poses.size());
    const auto vel = trial::body_velocities(poses, o.half_window_s);
    // Running stretches.
    size_t a = 0;
    while (a < cmds.size()) {
      size_t b = a;
      while (b + 1 < cmds.size() && cmds[b + 1].t - cmds[b].t < 0.2) ++b;
      const double t0 = cmds[a].t, t1 = cmds[b].t;
      if (t1 - t0 >= 1.0)
        for (int k = 0; k < 3; ++k) {
          trial::ResponseSegment seg;
          for (size_t i = a; i <= b; ++i) seg.cmd.push_back({cmds[i].t, cmds[i].v[size_t(k)]});
          for (const auto& v : vel)
            if (v.t >= t0 && v.t <= t1)
              seg.meas.push_back({v.t, k == 0 ? v.forward : k == 1 ? v.lateral : v.yaw_rate});
          if (!seg.meas.empty()) axes[size_t(k)].push_back(std::move(seg));
        }
      a = b + 1;
    }
  }
  if (axes[0].empty())
    throw_input(o.store, "rounds", std::to_string(ids.size()) + " round(s)",
                "no running stretch with velocity commands and '" + o.tracker + "' tracker poses (" +
                    std::to_string(cmds_total) + " MODE_VELOCITY commands, " + std::to_string(poses_total) +
                    " poses)");
  std::printf("velocity response, first order plus dead time y' = (u(t - L) - y) / tau, from %zu round(s), "
              "%zu running stretch(es); measured: TRACKER_POSE '%s' differentiated over +-%.3f s\n",
              ids.size(), axes[0].size(), o.tracker.c_str(), o.half_window_s);
  std::printf("%-9s %8s %8s %9s %14s %9s %10s\n", "axis", "L (s)", "tau (s)", "RMS", "RMS no model", "samples",
              "cmd range");
  const char* names[3] = {"forward", "lateral", "yaw"};
  std::array<trial::FopdtFit, 3> fits;
  for (int k = 0; k < 3; ++k) {
    fits[size_t(k)] = trial::fit_fopdt(axes[size_t(k)]);
    const auto& f = fits[size_t(k)];
    std::printf("%-9s %8.2f %8.2f %9.3f %14.3f %9lld %10.2f%s\n", names[k], f.latency_s, f.tau_s, f.rms,
                f.rms_hold, (long long)f.samples, f.cmd_range,
                f.cmd_range < 0.2 ? "  (commands barely change: not identified)" : "");
  }
  const auto& fw = fits[0];
  double lmax = 0;
  for (const auto& f : fits)
    if (f.cmd_range >= 0.2) lmax = std::max(lmax, f.latency_s);
  std::printf("\nsettings (docs/HARDWARE.md, \"Identifying the velocity response\"):\n");
  std::printf("  go2_bridge.sport.sim_latency_s = %.2f, go2_bridge.sport.sim_tau_s = %.2f  (the twin's sport "
              "response, forward axis)\n", fw.latency_s, fw.tau_s);
  std::printf("  sim.randomization.max_latency_substeps >= %d  (largest L %.2f s / physics_dt %.4f s)\n",
              int(std::ceil(lmax / o.physics_dt - 1e-9)), lmax, o.physics_dt);
  if (fw.tau_s > 0)
    std::printf("  sim.robots.planar.max_accel ~ %.1f m/s^2  (a 1.5 m/s step in about 2 tau)\n",
                1.5 / (2 * fw.tau_s));
}

}  // namespace

void add_trials_command(CLI::App& app) {
  static TrialsOptions o;
  auto* cmd = app.add_subcommand("trials", "List, show, annotate and export the rounds in a trial store");
  cmd->require_subcommand(1);
  cmd->add_option("--store", o.store, "the trial store (SQLite) the console writes")->required();
  cmd->fallthrough();  // `s2c trials list --store X` works as well as `s2c trials --store X list`

  auto* list = cmd->add_subcommand("list", "One line per round (outcome overrides applied)");
  add_filters(list, o);
  list->callback([] { run_list(o); });

  auto* show = cmd->add_subcommand("show", "Every field, annotation and event of one round");
  show->add_option("ROUND", o.round, "round id (0: the last round)")->required();
  show->callback([] { run_show(o); });

  auto* annotate = cmd->add_subcommand(
      "annotate", "Add a note and/or an outcome override to a round (the original outcome is kept)");
  annotate->add_option("ROUND", o.round, "round id (0: the last round)")->required();
  annotate->add_option("--text", o.text, "the note");
  annotate->add_option("--outcome", o.outcome, "override the outcome in reports: robot|human|draw|void");
  annotate->callback([] { run_annotate(o); });

  auto* exp = cmd->add_subcommand("export", "Rounds as CSV or JSON, or the Table II report (Markdown)");
  exp->add_option("--format", o.format, "csv | json | report")->required();
  exp->add_option("--out", o.out, "write this file (atomically) instead of standard output");
  add_filters(exp, o);
  exp->callback([] { run_export(o); });

  auto* id = cmd->add_subcommand(
      "identify", "Fit the robot's velocity response (dead time, lag) per axis from rounds' LCM logs");
  id->add_option("ROUND", o.rounds, "round ids whose logs to use (0 or none: the last round)");
  id->add_option("--tracker", o.tracker, "the robot's TRACKER_POSE id (console.robot_tracker)");
  id->add_option("--physics-dt", o.physics_dt, "sim.physics_dt the latency suggestion is counted in (s)");
  id->add_option("--half-window", o.half_window_s, "the velocity difference spans this much each side of a pose (s)");
  id->callback([] { run_identify(o); });
}

}  // namespace s2c::app
