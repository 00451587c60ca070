// `s2c trials list|show|annotate|export|export-log|identify`: look at, annotate and
// export the trial store the console writes (backend/trial), and its rounds' LCM
// logs (as MCAP for Foxglove). Opens the store as a tool: never creates it, never
// disturbs a console that is running a round.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/comm/log.h"
#include "backend/comm/mcap.h"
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
  std::string out_dir;          // export-log: one file per round
  bool all = false;             // export-log: every round of the store
  bool force = false;           // export-log: replace existing files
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

// ---- export-log: a round's LCM log as MCAP (for Foxglove) or as it is -----

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string opt_num(const std::optional<double>& v) { return v ? num(*v) : ""; }

// The field as the round's session configured it (its stored resolved
// config): size, the goal lines and end zones, spawns, the robot.
comm::McapMap field_metadata(const std::optional<trial::SessionInfo>& si, const trial::RoundRecord& r) {
  comm::McapMap m;
  m["game"] = r.game;
  m["robot_role"] = r.role;
  m["robot_seat"] = (r.role == "attacker" || r.role == "player0") ? "player0" : "player1";
  if (si) {
    m["robot"] = si->robot;
    m["twin"] = si->twin ? "true" : "false";
  }
  Config c;
  try {
    if (!si) throw InputError("the store has no row for session " + std::to_string(r.session));
    config::load_text(si->config, "session " + std::to_string(r.session) + " config", c);
  } catch (const std::exception& e) {
    m["geometry"] = std::string("unknown: the session's stored config does not load (") + e.what() + ")";
    return m;
  }
  const game::Rules& g = c.game;
  m["frame"] = "the console's world frame: x along the field, y across it (m), yaw about z (rad)";
  m["variant"] = g.variant;
  m["field_length_m"] = num(g.field_length);
  m["field_width_m"] = num(g.field_width);
  m["center_x_m"] = num(g.center_x());
  m["x_min_m"] = num(g.xmin());
  m["x_max_m"] = num(g.xmax());
  m["y_min_m"] = num(g.ymin());
  m["y_max_m"] = num(g.ymax());
  m["episode_s"] = num(g.episode_s);
  for (int p = 0; p < 2; ++p) {
    const std::string k = "player" + std::to_string(p);
    const game::Pose2 sp = g.spawn(p);
    m[k + "_spawn"] = num(sp.x) + "," + num(sp.y) + "," + num(sp.yaw);
    if (g.kind() == game::Variant::Asymmetric) m[k + "_role"] = p == 0 ? "attacker" : "defender";
    const int d = g.goal_direction(p);
    if (d == 0) {
      m[k + "_goal"] = "none (scores by holding the attacker off until time out)";
      continue;
    }
    const double x = g.goal_x(p);
    m[k + "_goal_x_m"] = num(x);
    m[k + "_end_zone_x_m"] = d > 0 ? num(x) + "," + num(g.xmax()) : num(g.xmin()) + "," + num(x);
  }
  return m;
}

comm::McapMap round_metadata(const trial::TrialStore& s, const trial::RoundRecord& r) {
  const auto v = trial::apply_annotations(r, s.annotations(r.id));
  comm::McapMap m;
  m["store"] = s.path();
  m["session"] = std::to_string(r.session);
  m["round"] = std::to_string(r.id);
  m["method"] = r.method;
  m["robot_role"] = r.role;
  m["game"] = r.game;
  m["state"] = trial::to_string(r.state);
  m["armed_utc"] = trial::utc_iso(r.armed_us);
  m["started_utc"] = r.started_us ? trial::utc_iso(*r.started_us) : "";
  m["finished_utc"] = r.finished_us ? trial::utc_iso(*r.finished_us) : "";
  m["winner"] = r.winner;
  m["cause"] = r.cause;
  m["fault"] = r.fault;
  m["robot_safe"] = r.robot_safe ? (*r.robot_safe ? "true" : "false") : "";
  m["duration_s"] = opt_num(r.duration_s);
  m["hps_m_s"] = opt_num(r.hps);
  m["hpa_m_s2"] = opt_num(r.hpa);
  m["interventions"] = std::to_string(r.interventions);
  m["aborted_reason"] = r.aborted_reason;
  m["annotations"] = std::to_string(v.annotations.size());
  m["effective_winner"] = v.is_void ? "void" : v.winner;
  m["effective_cause"] = v.is_void ? "" : v.cause;
  m["log"] = r.log_path;
  return m;
}

// `export-log`: --round N (0: the last) to --out FILE or into --out-dir, or
// --session S / --all into --out-dir as round_R.mcap (.lcmlog). Every target
// is checked before anything is written; each file is written atomically.
void run_export_log(const TrialsOptions& o, bool round_given, bool session_given) {
  const char* where = "s2c trials export-log";
  if (o.format != "mcap" && o.format != "lcm") throw_input("--format", "format", o.format, "expected mcap|lcm");
  if (int(round_given) + int(session_given) + int(o.all) != 1)
    throw_input(where, "rounds", "", "give one of --round N, --session S or --all");
  if (!round_given && !o.out.empty())
    throw_input("--out", "out", o.out, "--session and --all write one file per round: give --out-dir");
  if (o.out.empty() == o.out_dir.empty())
    throw_input(where, "--out/--out-dir", o.out + o.out_dir, "give either --out FILE or --out-dir DIR");

  trial::TrialStore s(o.store, trial::StoreMode::tool);
  std::vector<trial::RoundRecord> rounds;
  if (round_given) {
    rounds.push_back(*s.round(resolve_round(s, o.round)));
  } else {
    trial::RoundFilter f;
    if (session_given) {
      if (o.session <= 0 || !s.session(o.session))
        throw_input(s.path(), "session", std::to_string(o.session), "no such session");
      f.session = o.session;
    }
    rounds = s.rounds(f);
    if (rounds.empty())
      throw_input(s.path(), session_given ? "session" : "rounds", session_given ? std::to_string(o.session) : "",
                  "no rounds to export");
  }

  const std::string ext = o.format == "mcap" ? ".mcap" : ".lcmlog";
  struct Job {
    trial::RoundRecord round;
    std::string out;
  };
  std::vector<Job> jobs;
  int skipped = 0;
  for (const auto& r : rounds) {
    const std::string rid = "round " + std::to_string(r.id);
    if (r.log_path.empty() || !file_exists(r.log_path)) {
      const std::string why = r.log_path.empty() ? "the round has no LCM log" : "cannot open the round's LCM log";
      if (round_given) throw_input(r.log_path.empty() ? s.path() : r.log_path, rid + " log_path", r.log_path, why);
      std::fprintf(stderr, "s2c trials: %s skipped: %s%s\n", rid.c_str(), why.c_str(),
                   r.log_path.empty() ? "" : (" " + r.log_path).c_str());
      ++skipped;
      continue;
    }
    std::string out = o.out;
    if (out.empty()) out = (std::filesystem::path(o.out_dir) / ("round_" + std::to_string(r.id) + ext)).string();
    if (!o.force && std::filesystem::exists(out))
      throw_input(o.out.empty() ? "--out-dir" : "--out", "out", out, "exists (--force replaces it)");
    jobs.push_back({r, out});
  }
  if (jobs.empty()) throw_input(s.path(), "rounds", std::to_string(rounds.size()), "none has an LCM log");

  const std::string library = std::string("s2c ") + S2C_VERSION;
  for (const auto& j : jobs) {
    const auto& r = j.round;
    if (o.format == "lcm") {
      write_file_atomic(j.out, read_file(r.log_path));
      std::fprintf(stderr, "s2c trials: wrote %s (round %lld, a copy of %s)\n", j.out.c_str(), (long long)r.id,
                   r.log_path.c_str());
      continue;
    }
    const std::vector<comm::McapMetadata> meta = {{"s2c.field", field_metadata(s.session(r.session), r)},
                                                  {"s2c.round", round_metadata(s, r)}};
    const comm::McapExport e = comm::export_log_as_mcap(r.log_path, j.out, meta, library);
    std::string skip;
    if (e.skipped() > 0)
      skip = "; " + std::to_string(e.skipped()) + " event(s) not exported: " + std::to_string(e.unknown_type) +
             " of no s2c type, " + std::to_string(e.undecodable) + " undecodable, " + std::to_string(e.bad_time) +
             " with a bad time; first: " + e.first_skipped;
    std::fprintf(stderr, "s2c trials: wrote %s (round %lld: %lld of %lld events as messages on %zu channel(s)%s)\n",
                 j.out.c_str(), (long long)r.id, (long long)e.messages, (long long)e.events, e.per_channel.size(),
                 skip.c_str());
  }
  if (!round_given)
    std::fprintf(stderr, "s2c trials: %zu round(s) exported to %s%s\n", jobs.size(), o.out_dir.c_str(),
                 skipped ? (", " + std::to_string(skipped) + " without a log skipped").c_str() : "");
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
  auto* cmd = app.add_subcommand("trials", "List, show, annotate and export the rounds in a trial store, and their LCM logs");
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

  auto* xl = cmd->add_subcommand(
      "export-log",
      "A round's LCM log as MCAP (JSON messages, field and round metadata: open it in Foxglove) or a copy");
  static CLI::Option* xl_round = xl->add_option("--round", o.round, "this round (0: the last round)");
  static CLI::Option* xl_session = xl->add_option("--session", o.session, "every round of this session (id)");
  xl->add_flag("--all", o.all, "every round of the store");
  xl->add_option("--format", o.format, "mcap (default) | lcm (a copy of the log)")->default_str("mcap");
  xl->add_option("--out", o.out, "the file to write (with --round)");
  xl->add_option("--out-dir", o.out_dir, "write round_R.mcap (or .lcmlog) here, one per round");
  xl->add_flag("--force", o.force, "replace existing files");
  xl->callback([] {
    if (o.format.empty()) o.format = "mcap";
    run_export_log(o, xl_round->count() > 0, xl_session->count() > 0);
  });

  auto* id = cmd->add_subcommand(
      "identify", "Fit the robot's velocity response (dead time, lag) per axis from rounds' LCM logs");
  id->add_option("ROUND", o.rounds, "round ids whose logs to use (0 or none: the last round)");
  id->add_option("--tracker", o.tracker, "the robot's TRACKER_POSE id (console.robot_tracker)");
  id->add_option("--physics-dt", o.physics_dt, "sim.physics_dt the latency suggestion is counted in (s)");
  id->add_option("--half-window", o.half_window_s, "the velocity difference spans this much each side of a pose (s)");
  id->callback([] { run_identify(o); });
}

}  // namespace s2c::app
