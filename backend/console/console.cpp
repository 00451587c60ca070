#include "backend/console/console.h"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "backend/sim/robots/go2walk/go2walk.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/rng.h"
#include "backend/base/text.h"
#include "backend/sim/observation.h"
#include "backend/sim/robots/registry.h"
#include "backend/trial/export.h"

namespace s2c::console {
namespace fs = std::filesystem;
using s2c_lcm::operator_cmd_t;
using s2c_lcm::round_event_t;
using s2c_lcm::trial_state_t;

namespace {

bool finite_all(const float* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

double quat_norm(const float* q) {
  return std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
}

std::string beside_store(const std::string& configured, const std::string& store, const char* name) {
  if (!configured.empty()) return configured;
  fs::path p = fs::path(store).parent_path();
  return (p.empty() ? fs::path(name) : p / name).string();
}

std::string self_exe() {
  char buf[4096];
  ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "s2c";
  buf[n] = 0;
  return buf;
}

}  // namespace

int64_t Console::wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Console::Console(const ConsoleSetup& s, comm::Bus& bus, trial::TrialStore& store)
    : s_(s),
      bus_(bus),
      store_(store),
      timing_(1e6 / s.console.control_hz),
      referee_(s.rules),
      variant_(s.rules.kind()) {
  const auto& cc = s_.console;
  if (std::fabs(1.0 / cc.control_hz - s_.rules.control_dt) > 1e-9)
    throw_input("config", "console.control_hz", std::to_string(cc.control_hz),
                "expected 1 / game.control_dt = " + std::to_string(1.0 / s_.rules.control_dt));
  if (s_.sim.robots.go2.kp.size() != 3 || s_.sim.robots.go2.kd.size() != 3)
    throw_input("config", "sim.robots.go2.kp/kd", "", "expected 3 values [hip, thigh, calf]");
  robot_model_ = sim::make_robot_model(cc.robot, s_.sim.robots);  // InputError for an unknown robot
  if (!s_.twin && !robot_model_->runs_on_hardware())
    throw_input("config", "console.robot", cc.robot,
                "hardware trials run a robot with a low-level driver (go2); " + cc.robot +
                    " needs a twin: --twin or --external-twin");
  s_.rules.validate("config");

  // The world gives the models, the go2 soft limits and the opponent's height.
  sim::SimConfig sc = s_.sim;
  sc.player0 = cc.robot;
  sc.player1 = cc.opponent;
  sc.randomization.enabled = false;
  world_ = sim::World::build(sc, s_.rules);
  auto opp_model = sim::make_robot_model(cc.opponent, sc.robots);
  double opp_height = 0.9;
  {
    mjData* d = mj_makeData(world_->model());
    auto r = world_->robot(1).bind(world_->model(), sim::World::prefix(1));
    r->reset(nullptr, world_->model(), d, s_.rules.spawn(1), {});
    mj_forward(world_->model(), d);
    sim::Measurement m;
    r->measure(world_->model(), d, m);
    opp_height = m.planar.height;
    mj_deleteData(d);
  }

  MethodContext ctx;
  ctx.robot = robot_model_->trained_as();  // go2walk runs planar-trained methods
  ctx.opponent = cc.opponent;
  ctx.variant = s_.rules.variant;
  ctx.policy_obs_dim = sim::policy_obs_dim(*robot_model_);
  ctx.filter_obs_dim = sim::filter_obs_dim(*robot_model_);
  ctx.action_dim = robot_model_->action_dim();
  ctx.opponent_action_dim = opp_model->action_dim();
  ctx.filter = s_.filter;
  methods_ = MethodSet::load(cc.deploy_dir, ctx);

  EstimatorParams ep;
  ep.robot_tracking = cc.robot_tracking;
  ep.human_tracking = cc.human_metrics;
  ep.foot_contact = cc.foot_contact;
  ep.joints = robot_model_->joint_dim();
  ep.robot_hull = robot_model_->hull();
  ep.human_hull = opp_model->hull();
  ep.human_height = opp_height;
  estimator_ = std::make_unique<Estimator>(ep);

  ControlSetup cs;
  cs.rules = s_.rules;
  cs.obs = sc.obs;
  cs.robot = robot_model_;
  cs.go2 = sc.robots.go2;
  // Velocity commands are scaled by the robot's own limits (the walker's for go2walk).
  if (const sim::PlanarParams* v = robot_model_->velocity_limits()) cs.planar = *v;
  robot_model_->joint_action_law(world_->model(), sim::World::prefix(0), cs.law);
  controller_ = std::make_unique<RobotController>(cs);

  // After every other setting is known good, so its errors come first.
  if (!s_.twin && cc.key_file.empty() && !cc.allow_unsigned)
    throw_input("config", "console.key_file", "",
                "a hardware trial needs an HMAC key for operator commands (console.key_file; "
                "openssl rand -hex 32 > console.key), or console.allow_unsigned / --allow-unsigned "
                "to let anyone on the network command the robot");
  if (!cc.key_file.empty()) auth_ = comm::CommandAuthenticator(comm::HmacKey::from_file(cc.key_file));
  auth_.set_window_us(int64_t(cc.command_window_s * 1e6));
  log_dir_ = beside_store(cc.log_dir, s_.store_path, "logs");
  export_dir_ = beside_store(cc.export_dir, s_.store_path, "exports");
  jobs_ = std::make_unique<JobRunner>(cc.s2c_exe.empty() ? self_exe() : cc.s2c_exe,
                                      beside_store(cc.jobs_dir, s_.store_path, "jobs"), cc.max_jobs);

  trial::SessionInfo si;
  si.started_us = wall_us();
  si.config = s_.config_text;
  si.robot = cc.robot;
  si.game = s_.rules.variant;
  si.twin = s_.twin;
  session_ = store_.create_session(si);
  io_ = std::make_unique<IoWorker>(store_);
  if (!store_.recovered_rounds().empty()) {
    std::fprintf(stderr, "console: %zu round(s) left live by an earlier console marked aborted (%s)\n",
                 store_.recovered_rounds().size(), trial::kInterruptedReason);
  }

  // Inputs. The handlers run on the loop's thread (run() dispatches).
  subs_.push_back(bus_.subscribe<s2c_lcm::robot_state_t>(
      comm::channel::kRobotState,
      [this](const s2c_lcm::robot_state_t& m, const comm::MessageInfo&) { return on_robot_state(m); }));
  subs_.push_back(bus_.subscribe<s2c_lcm::tracker_pose_t>(
      comm::channel::kTrackerPose,
      [this](const s2c_lcm::tracker_pose_t& m, const comm::MessageInfo& i) { return on_tracker(m, i.recv_utime); }));
  // Commands whose strings are not text still reach on_command (flagged): an
  // e-stop must stop the robot whatever else it carries.
  subs_.push_back(bus_.subscribe<operator_cmd_t>(
      comm::channel::kOperatorCmd,
      [this](const operator_cmd_t& m, const comm::MessageInfo& i) { return on_command(m, i.text_ok); },
      comm::TextPolicy::flag));

  robot_m_.q.assign(size_t(robot_model_->joint_dim()), 0.0);
  robot_m_.dq.assign(size_t(robot_model_->joint_dim()), 0.0);
  ts_.joint_position.assign(size_t(robot_model_->joint_dim()), 0.f);
  ts_.proposed.assign(size_t(controller_->action_dim()), 0.f);
  ts_.executed.assign(size_t(controller_->action_dim()), 0.f);
  standing_ = !robot_model_->joint_level();  // a joint-level robot lies down until stood up

  if (!cc.auto_round.empty()) {
    auto colon = cc.auto_round.find(':');
    auto_role_ = cc.auto_round.substr(0, colon);
    auto_method_ = colon == std::string::npos ? "" : cc.auto_round.substr(colon + 1);
    int seat = role_seat(auto_role_, variant_);
    const Method* m = methods_.find(auto_method_);
    if (seat < 0 || !m || !m->plays(seat))
      throw_input("config", "console.auto_round", cc.auto_round,
                  "expected ROLE:METHOD with a role of the " + s_.rules.variant + " game and a loaded method");
  }
}

Console::~Console() {
  stopping_ = true;  // an ARM still in flight is refused, opens no log
  for (auto id : subs_) bus_.unsubscribe(id);
  if (log_) close_log();
  close_retired_logs();
  io_->flush();
}

// ---------------------------------------------------------------- inputs

bool Console::on_robot_state(const s2c_lcm::robot_state_t& m) {
  bool ok = m.utime > 0 && finite_all(m.q, 12) && finite_all(m.dq, 12) && finite_all(m.tau_est, 12) &&
            finite_all(m.quaternion, 4) && finite_all(m.gyroscope, 3) &&
            finite_all(m.accelerometer, 3) && std::fabs(quat_norm(m.quaternion) - 1.0) < 0.05 &&
            m.mode >= 0 && m.mode <= 2;
  for (int i = 0; ok && i < 12; ++i) ok = std::fabs(m.q[i]) < 10 && std::fabs(m.dq[i]) < 1000;
  for (int i = 0; ok && i < 3; ++i) ok = std::fabs(m.gyroscope[i]) < 100;
  // Foot-force readings (raw sensor counts) and the pack voltage (V) within
  // what the hardware can report (a Go2 pack is ~29 V; 0 on a twin that does
  // not model it).
  ok = ok && std::isfinite(m.battery_voltage) && m.battery_voltage >= 0 && m.battery_voltage <= 60;
  for (int i = 0; ok && i < 4; ++i) ok = m.foot_force[i] >= -100 && m.foot_force[i] <= 5000;
  if (!ok) {
    ++counters_.robot_states_rejected;
    return false;
  }
  estimator_->on_robot_state(m, comm::Bus::monotonic_us());
  return true;
}

bool Console::on_tracker(const s2c_lcm::tracker_pose_t& m, int64_t recv_utime) {
  const auto& cc = s_.console;
  bool robot = m.tracker_id == cc.robot_tracker;
  bool human = m.tracker_id == cc.human_tracker;
  // Stamped at exposure, so never later than its arrival (plus the allowed
  // clock skew between the tracker's host and ours): a future-dated sample
  // would restart the tracker filter in the future and stall it.
  const int64_t latest = recv_utime + int64_t(cc.max_clock_skew_ms * 1e3);
  bool ok = (robot || human) && m.utime > 0 && (recv_utime <= 0 || m.utime <= latest);
  if (ok && m.valid) {
    ok = finite_all(m.position, 3) && finite_all(m.orientation, 4) &&
         std::fabs(quat_norm(m.orientation) - 1.0) < 0.05;
    for (int k = 0; ok && k < 3; ++k) ok = std::fabs(m.position[k]) <= cc.max_position;
  }
  if (!ok) {
    ++counters_.tracker_poses_rejected;
    return false;
  }
  estimator_->on_tracker(m, robot, comm::Bus::monotonic_us());
  if (human && phase_ == Phase::running)
    human_track_.push_back({double(m.utime) * 1e-6, m.position[0], m.position[1], m.valid != 0});
  // A lost tag (valid = false) is news, not fresh data: it does not count as
  // accepted in link health, just as it does not feed the watchdog.
  return m.valid != 0;
}

void Console::warn(const std::string& line) {
  // At most 10 lines a second on stderr, whatever floods the bus; peer text
  // in `line` is already escaped (printable()).
  const int64_t now = comm::Bus::monotonic_us();
  if (!stderr_throttle_.allow(now)) return;
  int64_t skipped = stderr_throttle_.take_suppressed();
  if (skipped > 0)
    std::fprintf(stderr, "console: (%lld similar lines suppressed)\n", (long long)skipped);
  std::fprintf(stderr, "console: %s\n", line.c_str());
}

void Console::io_error(const std::string& what, int64_t now) {
  ++counters_.io_errors;
  counters_.last_io_error = what;
  status_due_ = true;
  warn(what + " (control goes on)");
  (void)now;
}

bool Console::reject(const operator_cmd_t& c, const std::string& why) {
  ++counters_.commands_rejected;
  counters_.last_rejection = why;
  warn("OPERATOR_CMD " + std::to_string(int(c.command)) + " from '" + printable(c.sender, 64) +
       "' rejected: " + printable(why, 200));
  return false;
}

bool Console::on_command(const operator_cmd_t& c, bool text_ok) {
  const int64_t now = comm::Bus::monotonic_us();
  if (c.command == operator_cmd_t::ESTOP)  // always accepted, first, whatever it carries
    return apply(c, now, {.text_ok = text_ok});
  if (!text_ok) return reject(c, "a string field holds a NUL byte or invalid UTF-8");
  if (c.session_id != session_)
    return reject(c, "session " + std::to_string(c.session_id) + " is not the announced session " +
                         std::to_string(session_));
  comm::AuthResult a = auth_.check(c, wall_us());
  if (a != comm::AuthResult::ok) return reject(c, comm::to_string(a));
  // While an ARM waits for the store, later commands wait behind it, in
  // order (a START sent right after an ARM starts the round it armed).
  if (arm_pending_ && c.command != operator_cmd_t::HUMAN_INPUT) {
    if (deferred_.size() >= kMaxDeferred) return reject(c, "busy: an ARM is still being stored");
    deferred_.push_back(c);
    return true;
  }
  return apply(c, now);
}

bool Console::apply(const operator_cmd_t& c, int64_t now, CommandOrigin o) {
  std::optional<Command> cmd = command_of(c.command);
  if (!cmd) return reject(c, "unknown command " + std::to_string(int(c.command)));
  return apply(c, *cmd, now, o);
}

bool Console::apply(const operator_cmd_t& c, Command cmd, int64_t now, CommandOrigin o) {
  const CommandRule rule = command_rule(phase_, cmd);  // pure: nothing here can fail
  if (!rule.legal) return reject(c, refusal(phase_, cmd));
  if (rule.acts(kStopRobot)) {  // ESTOP: acted on before anything that can fail
    cmd_estop(c, rule, now, o.text_ok);
    ++counters_.commands_accepted;
    return true;
  }
  bool ok = false;
  try {
    switch (cmd) {
      case Command::arm: ok = cmd_arm(c, rule, now, o); break;
      case Command::start: ok = cmd_start(c, now); break;
      case Command::abort: ok = cmd_abort(c, rule, now); break;
      case Command::annotate: ok = cmd_annotate(c, rule, now); break;
      case Command::export_: ok = cmd_export(c, rule, now); break;
      case Command::reset_estop: ok = cmd_reset_estop(c, rule, now); break;
      case Command::job: ok = cmd_job(c, now); break;
      case Command::human_input: ok = cmd_human_input(c); break;
      case Command::estop: break;  // above
    }
  } catch (const InputError& e) {
    return reject(c, e.what());
  } catch (const std::exception& e) {  // a store or file failure: the command failed, control goes on
    io_error(std::string("OPERATOR_CMD ") + std::to_string(int(c.command)) + ": " + e.what(), now);
    return reject(c, e.what());
  }
  if (!ok) return false;  // the command function called reject()
  // An answer that comes from the I/O worker is counted then.
  if (!rule.acts(kAnswerLater) && !o.automatic) ++counters_.commands_accepted;
  return true;
}

void Console::replay_deferred() {
  if (stopping_) {  // nothing starts while the console stops
    for (const auto& c : deferred_) reject(c, "the console is stopping");
    deferred_.clear();
    return;
  }
  while (!deferred_.empty() && !arm_pending_) {
    operator_cmd_t c = std::move(deferred_.front());
    deferred_.pop_front();
    apply(c, comm::Bus::monotonic_us());
  }
}

// ---------------------------------------------------------------- commands

bool Console::cmd_arm(const operator_cmd_t& c, const CommandRule& rule, int64_t now, CommandOrigin o) {
  if (arm_pending_) return reject(c, "ARM refused: the previous ARM is still being stored");
  int seat = role_seat(c.role, variant_);
  if (seat < 0) return reject(c, "role '" + c.role + "' is not a role of the " + s_.rules.variant + " game");
  const Method* m = methods_.find(c.method);
  if (!m) return reject(c, "unknown method '" + c.method + "'");
  if (!m->plays(seat)) return reject(c, "method '" + c.method + "' has no policy for role " + c.role);
  std::string stale = robot_stale_reason(now);
  if (!stale.empty()) return reject(c, "ARM refused: " + stale);
  if (rule.acts(kAbortLive)) abort_round("re-armed", now);
  // Handlers must not unsubscribe (LCM then leaks the subscription): the old
  // round's log closes at the next tick, outside the dispatch.
  if (log_) {
    check_log(now);
    retired_logs_.push_back({std::move(log_), log_sub_});
  }

  // A round exists only once it is in the store: a store that cannot take it
  // refuses the ARM (the robot stays as it is). The store writes on the I/O
  // worker; the ARM completes (or is refused) at the tick after it did.
  trial::NewRound nr;
  nr.session = session_;
  nr.method = m->name;
  nr.role = c.role;
  nr.game = s_.rules.variant;
  nr.armed_us = wall_us();
  auto id = std::make_shared<int64_t>(0);
  arm_pending_ = true;
  io_->post([id, nr](trial::TrialStore& st) { *id = st.create_round(nr); },
            [this, c, rule, m, seat, id, o](const IoResult& r) {
              arm_pending_ = false;
              complete_arm(c, rule, m, seat, r.ok() ? *id : 0, r, o);
              replay_deferred();
            });
  return true;
}

void Console::complete_arm(const operator_cmd_t& c, const CommandRule& rule, const Method* m, int seat,
                           int64_t round, const IoResult& r, CommandOrigin o) {
  const int64_t now = comm::Bus::monotonic_us();
  if (!r.ok()) {
    io_error("trial store: " + r.error, now);
    reject(c, "ARM refused: trial store: " + r.error);
    return;
  }
  // What happened while the store wrote (an e-stop, a stale robot, the
  // console stopping) decides.
  std::string why;
  if (stopping_) why = "ARM refused: the console is stopping";
  else if (std::string illegal = refusal(phase_, Command::arm); !illegal.empty()) why = illegal;
  else if (std::string stale = robot_stale_reason(now); !stale.empty()) why = "ARM refused: " + stale;
  if (!why.empty()) {
    // The round row exists: it is stored aborted, and announced so, so that
    // the store and the ROUND_EVENTs agree on every round id.
    const int64_t t = wall_us();
    store_abort(round, t, why, round_event(round_event_t::ABORTED, t, round, m->name, c.role, true, why));
    reject(c, why);
    return;
  }
  round_ = round;
  method_ = m;
  method_name_ = m->name;
  role_ = c.role;
  seat_ = seat;
  safe_stop_ = false;
  transition(Event::arm, now);
  if (rule.acts(kOpenLog)) {
    fs::path lp = fs::path(log_dir_) / ("session_" + std::to_string(session_)) /
                  ("round_" + std::to_string(round_) + ".lcmlog");
    store_io("set_log_path", [round, path = lp.string()](trial::TrialStore& st) { st.set_log_path(round, path); });
    open_log(lp.string());
  }
  if (rule.acts(kPublishEvent)) publish_event(round_event_t::ARMED, "", now);
  if (!o.automatic) ++counters_.commands_accepted;
  else apply(c, Command::start, now, o);  // console.auto_round plays the round it armed
}

bool Console::cmd_start(const operator_cmd_t& c, int64_t now) {
  std::string stale = stale_reason(now);
  if (!stale.empty()) return reject(c, "START refused: " + stale);
  countdown_end_ = now + int64_t(s_.console.countdown_s * 1e6);
  transition(Event::start, now);
  store_io("set_countdown", [r = round_, t = wall_us()](trial::TrialStore& st) { st.set_countdown(r, t); });
  if (s_.console.countdown_s <= 0 && stood(now)) begin_running(now);
  return true;
}

bool Console::cmd_abort(const operator_cmd_t& c, const CommandRule& rule, int64_t now) {
  if (rule.acts(kAbortLive)) abort_round(c.text.empty() ? "operator abort" : "operator abort: " + c.text, now);
  return true;
}

void Console::cmd_estop(const operator_cmd_t& c, const CommandRule& rule, int64_t now, bool text_ok) {
  // Takes effect before anything that can fail: the phase (so every later
  // tick sends a stop) and this stop command. Then the bookkeeping, whose
  // failures are reported and change nothing.
  const bool live = rule.acts(kAbortLive) && method_ != nullptr;
  transition(Event::estop, now);
  standing_ = !robot_model_->joint_level();
  send_command(now);
  ++counters_.estops;

  if (live) abort_round("e-stop", now);
  bool authenticated = false;
  try {  // verifying re-encodes the command, which a non-text string breaks
    authenticated = text_ok && c.session_id == session_ && auth_.check_hmac(c) == comm::AuthResult::ok;
  } catch (const std::exception&) {
  }
  const std::string sender = text_ok ? c.sender : printable(c.sender, 64);
  std::optional<int64_t> r;
  if (live) r = round_;
  store_io("estop event", [ses = session_, r, t = wall_us(),
                            p = nlohmann::json({{"sender", sender}, {"authenticated", authenticated}}).dump()](
                               trial::TrialStore& st) { st.add_event(ses, r, t, "estop", p); });
  if (rule.acts(kPublishEvent))
    publish_event(round_event_t::ESTOP, "e-stop from '" + printable(c.sender, 64) + "'", now);
}

bool Console::cmd_reset_estop(const operator_cmd_t& c, const CommandRule& rule, int64_t now) {
  if (rule.acts(kDampRobot)) safe_stop_ = true;  // the robot stays damped until the next ARM stands it up
  transition(Event::reset_estop, now);
  store_io("estop_reset event",
           [ses = session_, t = wall_us(), p = nlohmann::json({{"sender", c.sender}}).dump()](trial::TrialStore& st) {
             st.add_event(ses, std::nullopt, t, "estop_reset", p);
           });
  return true;
}

bool Console::cmd_annotate(const operator_cmd_t& c, const CommandRule& rule, int64_t now) {
  // What needs no store is checked now; the store reads and writes on the
  // I/O worker, and the ANNOTATED event (or the rejection) follows after.
  if (!trial::valid_override(c.outcome_override))
    return reject(c, "ANNOTATE: outcome '" + c.outcome_override + "': expected robot|human|draw|void");
  if (c.text.empty() && c.outcome_override.empty())
    return reject(c, "ANNOTATE: an annotation needs a text or an outcome override");
  struct Out {
    int64_t round = 0;
    std::string method, role;
  };
  auto out = std::make_shared<Out>();
  const int64_t t = wall_us();
  io_->post(
      [out, c, t](trial::TrialStore& st) {
        out->round = c.round_id > 0 ? c.round_id : st.last_round_id();
        if (out->round <= 0) throw InputError("ANNOTATE: no round to annotate");
        st.annotate(out->round, t, c.text, c.outcome_override);
        if (auto rec = st.round(out->round)) {
          out->method = rec->method;
          out->role = rec->role;
        }
      },
      [this, c, rule, out, t](const IoResult& r) {
        if (!r.ok()) {
          if (!r.input_error) io_error("OPERATOR_CMD ANNOTATE: " + r.error, comm::Bus::monotonic_us());
          reject(c, r.error);
          return;
        }
        round_event_t ev =
            round_event(round_event_t::ANNOTATED, t, out->round, out->method, out->role, false, c.text);
        ev.winner = c.outcome_override;
        if (rule.acts(kPublishEvent)) bus_.publish(comm::channel::kRoundEvent, ev);
        ++counters_.commands_accepted;
      });
  (void)now;
  return true;
}

bool Console::cmd_export(const operator_cmd_t& c, const CommandRule& rule, int64_t now) {
  trial::ExportFormat f = trial::parse_export_format(c.text, "EXPORT text");
  std::string ext = f == trial::ExportFormat::csv ? "csv" : f == trial::ExportFormat::json ? "json" : "md";
  std::string stamp = trial::utc_iso(wall_us());
  std::replace(stamp.begin(), stamp.end(), ':', '-');
  const std::string out = (fs::path(export_dir_) / ("trials_" + stamp + "." + ext)).string();
  // Reading every round and writing the file (fsync) happen on the I/O worker.
  io_->post(
      [f, out, dir = export_dir_, ses = session_, t = wall_us(), format = c.text](trial::TrialStore& st) {
        std::string text = trial::export_text(trial::load_rounds(st), f);
        make_dirs(dir);
        write_file_atomic(out, text);
        st.add_event(ses, std::nullopt, t, "exported", nlohmann::json({{"path", out}, {"format", format}}).dump());
      },
      [this, c, rule, out](const IoResult& r) {
        if (!r.ok()) {
          if (!r.input_error) io_error("OPERATOR_CMD EXPORT: " + r.error, comm::Bus::monotonic_us());
          reject(c, r.error);
          return;
        }
        // The session's, not a round's: no method or role.
        if (rule.acts(kPublishEvent))
          bus_.publish(comm::channel::kRoundEvent,
                       round_event(round_event_t::EXPORTED, wall_us(), round_, "", "", false, out));
        ++counters_.commands_accepted;
      });
  (void)now;
  return true;
}

bool Console::cmd_job(const operator_cmd_t& c, int64_t now) {
  int id = jobs_->start(c.method, c.text);
  store_io("job event", [ses = session_, t = wall_us(),
                         p = nlohmann::json({{"job", id}, {"kind", c.method}, {"config", c.text},
                                             {"dir", jobs_->dir(id)}})
                                 .dump()](trial::TrialStore& st) { st.add_event(ses, std::nullopt, t, "job_started", p); });
  status_due_ = true;
  (void)now;
  return true;
}

bool Console::cmd_human_input(const operator_cmd_t& c) {
  // For the twin's keyboard-driven human; the console only checks it.
  double v = std::hypot(double(c.human_cmd[0]), double(c.human_cmd[1]));
  if (!std::isfinite(v) || v > s_.console.max_human_cmd) return reject(c, "human_cmd out of range");
  return true;
}

// ---------------------------------------------------------------- rounds

bool Console::transition(Event e, int64_t now) {
  std::optional<Phase> to = next_phase(phase_, e);
  if (!to) return false;
  phase_ = *to;
  status_due_ = true;
  (void)now;
  return true;
}

void Console::store_io(const char* what, IoWorker::Work work, std::function<void()> then) {
  io_->post(std::move(work), [this, what, then = std::move(then)](const IoResult& r) {
    if (!r.ok()) io_error(std::string("trial store (") + what + "): " + r.error, comm::Bus::monotonic_us());
    if (then) then();
  });
}

std::string Console::robot_stale_reason(int64_t now) const {
  double limit = s_.console.watchdog_ms;
  double a = estimator_->robot_state_age_ms(now);
  char buf[160];
  if (a < 0) return "no ROBOT_STATE yet";
  if (a > limit) {
    std::snprintf(buf, sizeof buf, "ROBOT_STATE %.0f ms old (limit %.0f ms)", a, limit);
    return buf;
  }
  return "";
}

std::string Console::stale_reason(int64_t now) const {
  std::string r = robot_stale_reason(now);
  if (!r.empty()) return r;
  double limit = s_.console.watchdog_ms;
  char buf[160];
  struct {
    double age;
    const std::string& id;
  } trackers[2] = {{estimator_->robot_tracker_age_ms(now), s_.console.robot_tracker},
                   {estimator_->human_tracker_age_ms(now), s_.console.human_tracker}};
  for (const auto& t : trackers) {
    if (t.age < 0) return "no TRACKER_POSE '" + t.id + "' yet";
    if (t.age > limit) {
      std::snprintf(buf, sizeof buf, "TRACKER_POSE '%s' %.0f ms old (limit %.0f ms)", t.id.c_str(),
                    t.age, limit);
      return buf;
    }
  }
  return "";
}

void Console::begin_running(int64_t now) {
  started_wall_ = wall_us();
  started_mono_ = now;
  round_started_ = true;
  round_tick_ = 0;
  referee_.reset();
  robot_violated_ = false;
  interventions_ = 0;
  human_track_.clear();
  estimator_->reset_peaks();
  uint64_t seed = derive_seed(uint64_t(session_), uint64_t(round_), 0x636f6e736f6c65ull);
  controller_->begin(*method_, seat_, methods_.filter_for(*method_), seed);
  transition(Event::go, now);
  // The event follows the store write: a STARTED round is in the store.
  round_event_t ev = round_event(round_event_t::STARTED, wall_us());
  store_io("start_round", [r = round_, t = started_wall_](trial::TrialStore& st) { st.start_round(r, t); },
           [this, ev] { bus_.publish(comm::channel::kRoundEvent, ev); });
}

void Console::finish_round(const game::Verdict& v, int64_t now) {
  trial::RoundOutcome o;
  o.finished_us = wall_us();
  o.winner = v.winner == seat_ ? "robot" : v.winner == 1 - seat_ ? "human" : "draw";
  o.cause = game::cause_name(v.cause);
  o.fault = v.fault == seat_ ? "robot" : v.fault == 1 - seat_ ? "human" : "";
  o.robot_safe = !robot_violated_;
  o.duration_s = double(round_tick_) * s_.rules.control_dt;
  trial::HumanPeaks hp = trial::human_peaks(human_track_, s_.console.human_metrics);
  if (hp.valid()) {
    o.hps = hp.hps;
    o.hpa = hp.hpa;
  }
  o.interventions = interventions_;

  ++rounds_played_;
  if (o.winner == "robot") ++robot_wins_;
  else if (o.winner == "human") ++human_wins_;
  else ++draws_;
  if (o.robot_safe) ++safe_rounds_;
  if (v.cause == game::Cause::Touchdown) ++touchdowns_;
  if (v.cause == game::Cause::TimeOut) ++timeouts_;

  finished_mono_ = now;
  round_started_ = false;
  transition(Event::finish, now);
  method_ = nullptr;
  log_close_at_ = now + int64_t(std::min(1.0, s_.console.finished_hold_s) * 1e6);
  round_event_t ev = round_event(round_event_t::FINISHED, o.finished_us);
  ev.winner = o.winner;
  ev.cause = o.cause;
  ev.fault = o.fault;
  ev.robot_safe = o.robot_safe;
  ev.duration_s = float(o.duration_s);
  ev.human_peak_speed = o.hps ? float(*o.hps) : -1.f;
  ev.human_peak_accel = o.hpa ? float(*o.hpa) : -1.f;
  ev.interventions = o.interventions;
  // The event follows the store write: a FINISHED round is in the store.
  store_io("finish_round", [r = round_, o](trial::TrialStore& st) { st.finish_round(r, o); },
           [this, ev] { bus_.publish(comm::channel::kRoundEvent, ev); });
}

void Console::abort_round(const std::string& reason, int64_t now) {
  if (!round_ || !method_) return;
  // In memory first: the round is over whatever the store or the bus say.
  const bool running = round_started_;
  round_started_ = false;
  method_ = nullptr;
  transition(Event::abort, now);  // not from estop: nothing but reset_estop leaves it
  log_close_at_ = now + 200'000;
  const int64_t t = wall_us();
  round_event_t ev = round_event(round_event_t::ABORTED, t, reason);
  ev.duration_s = running ? float(double(round_tick_) * s_.rules.control_dt) : 0.f;
  ev.human_peak_speed = float(estimator_->human_peak_speed());
  ev.human_peak_accel = float(estimator_->human_peak_accel());
  ev.interventions = interventions_;
  store_abort(round_, t, reason, ev);
}

void Console::store_abort(int64_t round, int64_t utime, const std::string& reason, const round_event_t& ev) {
  store_io("abort_round", [round, utime, reason](trial::TrialStore& st) { st.abort_round(round, utime, reason); },
           [this, ev] { bus_.publish(comm::channel::kRoundEvent, ev); });
}

round_event_t Console::round_event(int8_t kind, int64_t utime, int64_t round, const std::string& method,
                                   const std::string& role, bool robot_safe, const std::string& reason) const {
  round_event_t ev{};
  ev.utime = utime;
  ev.session_id = session_;
  ev.round_id = int32_t(round);
  ev.kind = kind;
  ev.method = method;
  ev.robot_role = role;
  ev.robot_safe = robot_safe;
  ev.reason = reason;
  return ev;
}

round_event_t Console::round_event(int8_t kind, int64_t utime, const std::string& reason) const {
  return round_event(kind, utime, round_, method_name_, role_, !robot_violated_, reason);
}

void Console::publish_event(int8_t kind, const std::string& reason, int64_t now) {
  bus_.publish(comm::channel::kRoundEvent, round_event(kind, wall_us(), reason));
  (void)now;
}

void Console::open_log(const std::string& path) {
  const int64_t now = comm::Bus::monotonic_us();
  try {
    log_ = std::make_unique<comm::LogWriter>(path, int64_t(s_.console.log_max_mb * 1e6));
    log_sub_ = log_->record_from(bus_, s_.console.log_channels);
  } catch (const std::exception& e) {
    io_error("round " + std::to_string(round_) + ": no LCM log (" + e.what() + ")", now);
    log_.reset();
  }
  log_failure_seen_ = false;
  log_close_at_ = -1;
}

void Console::check_log(int64_t now) {
  if (!log_ || log_failure_seen_) return;
  std::string why = log_->failure();
  if (why.empty()) return;
  // Recording stopped (disk full, size cap): say so once; the round goes on.
  log_failure_seen_ = true;
  io_error("round " + std::to_string(round_) + ": LCM log stopped: " + why, now);
  store_io("log event", [ses = session_, r = round_, t = wall_us(),
                         p = nlohmann::json({{"reason", why}}).dump()](trial::TrialStore& st) {
    st.add_event(ses, r, t, "log_stopped", p);
  });
}

void Console::close_on_worker(std::unique_ptr<comm::LogWriter> log) {
  // Unsubscribed already: nothing writes to it any more. Closing flushes,
  // fsyncs and renames, which is the I/O worker's business.
  std::shared_ptr<comm::LogWriter> l(std::move(log));
  io_->post([l](trial::TrialStore&) { l->close(); },
            [this](const IoResult& r) {
              if (!r.ok()) io_error("LCM log: " + r.error, comm::Bus::monotonic_us());
            });
}

void Console::close_retired_logs() {
  for (auto& r : retired_logs_) {
    bus_.unsubscribe(r.sub);
    close_on_worker(std::move(r.log));
  }
  retired_logs_.clear();
}

void Console::close_log() {
  if (!log_) return;
  bus_.unsubscribe(log_sub_);
  check_log(comm::Bus::monotonic_us());
  close_on_worker(std::move(log_));
  log_close_at_ = -1;
}

// ---------------------------------------------------------------- the tick

void Console::tick(int64_t now) {
  ++counters_.ticks;
  io_->poll();  // what the I/O worker finished: ARMs to complete, events to publish, failures
  if (!retired_logs_.empty()) close_retired_logs();
  // Watchdog: a live round needs fresh robot and tracker data.
  if (is_live(phase_)) {
    // Armed: the robot only; once START has been accepted, the trackers too.
    std::string stale = phase_ == Phase::armed ? robot_stale_reason(now) : stale_reason(now);
    if (!stale.empty()) {
      ++counters_.watchdog_trips;
      safe_stop_ = true;
      standing_ = !robot_model_->joint_level();
      send_command(now);  // safe stop first
      const int64_t r = round_;
      abort_round("watchdog: " + stale, now);
      store_io("watchdog event", [ses = session_, r, t = wall_us(),
                                  p = nlohmann::json({{"reason", stale}}).dump()](trial::TrialStore& st) {
        st.add_event(ses, r, t, "watchdog", p);
      });
    }
  } else if (robot_command(phase_) == RobotCommand::hold && !safe_stop_ &&
             !robot_stale_reason(now).empty() && estimator_->robot_state_count() > 0) {
    // The robot link dropped between rounds: damp it until the next ARM.
    ++counters_.watchdog_trips;
    safe_stop_ = true;
    standing_ = !robot_model_->joint_level();
  }

  estimator_->robot(robot_m_);
  estimator_->human(human_);
  const std::array<const game::PlayerState*, 2> seats =
      seat_ == 0 ? std::array<const game::PlayerState*, 2>{&robot_m_.planar, &human_}
                 : std::array<const game::PlayerState*, 2>{&human_, &robot_m_.planar};

  if (!auto_role_.empty() && phase_ == Phase::idle && now >= auto_next_ && stale_reason(now).empty()) {
    auto_next_ = now + 1'000'000;
    operator_cmd_t c{};
    c.sender = "auto_round";
    c.command = operator_cmd_t::ARM;
    c.role = auto_role_;
    c.method = auto_method_;
    apply(c, now, {.automatic = true});
  }
  if (phase_ == Phase::countdown && now >= countdown_end_ && stood(now)) begin_running(now);
  if (phase_ == Phase::finished && now - finished_mono_ >= int64_t(s_.console.finished_hold_s * 1e6))
    transition(Event::hold_over, now);

  if (phase_ == Phase::running) {
    double t = double(round_tick_) * s_.rules.control_dt;
    double left = std::max(0.0, 1.0 - t / s_.rules.episode_s);
    try {
      // The EMAs the referee's step on this state leaves (it steps below).
      controller_->step(robot_m_, human_, t, left, referee_.ema_after(*seats[0], *seats[1]), cmd_);
    } catch (const std::exception& e) {
      // The policy or the filter failed: damp the robot and end the round.
      ++counters_.handler_errors;
      safe_stop_ = true;
      warn(std::string("controller: ") + e.what());
      abort_round(std::string("controller: ") + e.what(), now);
    }
    const auto& nf = controller_->nonfinite();
    counters_.action_faults = nf.proposals + nf.executed;
    if (phase_ == Phase::running && controller_->halted()) {
      // A NaN/Inf action with nothing finite to fall back on: the controller
      // damps the robot; the round ends here.
      safe_stop_ = true;
      warn("non-finite action: robot damped, round aborted");
      abort_round("non-finite action", now);
    }
  }
  if (phase_ == Phase::running) {
    if (controller_->decision().mode != filter::Mode::Pass) ++interventions_;
    report_ = referee_.step(*seats[0], *seats[1]);
    ++round_tick_;
    if (report_.margins.violated[size_t(seat_)]) robot_violated_ = true;
  } else {
    report_.margins = referee_.margins(*seats[0], *seats[1]);
  }
  send_command(now);
  publish_trial_state(now);
  if (phase_ == Phase::running && report_.verdict.terminal) finish_round(report_.verdict, now);

  check_log(now);
  if (log_ && log_close_at_ >= 0 && now >= log_close_at_) close_log();
  const int64_t status_period = int64_t(1e6 / s_.console.status_hz);
  if (status_due_ || last_status_ < 0 || now - last_status_ >= status_period) publish_status(now);
}

void Console::send_command(int64_t now) {
  auto& c = cmd_;
  switch (robot_command(phase_)) {
    case RobotCommand::stop: RobotController::stop(c); break;
    case RobotCommand::policy: break;  // filled by the controller this tick
    case RobotCommand::stand:
      // go2: stand up (the driver refuses joint targets before), then hold the default pose.
      if (!standing_) {
        standing_ = true;
        stand_since_ = now;
      }
      if (!stood(now)) controller_->stand_up(c);
      else controller_->stand(c);
      break;
    case RobotCommand::hold:
      if (safe_stop_ || !standing_) RobotController::damping(c);
      else controller_->hold(c);
      break;
  }
  if (robot_command(phase_) == RobotCommand::policy && safe_stop_) RobotController::damping(c);
  c.utime = wall_us();
  c.seq = ++cmd_seq_;
  bus_.publish(comm::channel::kRobotCmd, c);
}

namespace {
void fill_player(s2c_lcm::player_state_t& o, const game::PlayerState& p, double z, const double* quat,
                 const game::StepMargins& m, const std::array<double, 2>& ema, int seat) {
  o.position[0] = float(p.pos.x);
  o.position[1] = float(p.pos.y);
  o.position[2] = float(z);
  for (int k = 0; k < 4; ++k) o.orientation[k] = float(quat[k]);
  o.yaw = float(p.yaw);
  o.velocity[0] = float(p.vel.x);
  o.velocity[1] = float(p.vel.y);
  o.velocity[2] = 0.f;
  o.yaw_rate = float(p.yaw_rate);
  o.margin_solo = float(m.solo[size_t(seat)].solo());
  o.margin_coupled = float(m.coupled[size_t(seat)]);
  o.hull_distance = float(m.hull_distance);
  o.closing_ema = float(ema[size_t(seat)]);
}
}  // namespace

void Console::publish_trial_state(int64_t now) {
  auto& m = ts_;
  m.utime = wall_us();
  m.session_id = session_;
  m.round_id = int32_t(round_);
  m.phase = phase_code(phase_);
  m.tick = round_tick_;
  const bool live = phase_ == Phase::running;
  double clock = (phase_ == Phase::running || phase_ == Phase::finished) ? double(round_tick_) * s_.rules.control_dt : 0.0;
  m.clock_s = float(clock);
  m.time_left_s = float(std::max(0.0, s_.rules.episode_s - clock));
  const int64_t go = std::max(countdown_end_, standing_ ? stand_since_ + int64_t(s_.console.stand_up_s * 1e6) : now);
  m.countdown_s = phase_ == Phase::countdown ? float(double(std::max<int64_t>(0, go - now)) * 1e-6) : 0.f;
  m.game = s_.rules.variant;
  m.method = method_name_;
  m.robot_role = role_;
  m.robot_model = s_.console.robot;
  fill_player(m.robot, robot_m_.planar, estimator_->robot_z(), estimator_->robot_quat(), report_.margins,
              referee_.ema(), seat_);
  fill_player(m.human, human_, estimator_->human_z(), estimator_->human_quat(), report_.margins,
              referee_.ema(), 1 - seat_);
  for (size_t i = 0; i < m.joint_position.size(); ++i) m.joint_position[i] = float(robot_m_.q[i]);
  const auto& d = controller_->decision();
  for (size_t i = 0; i < m.proposed.size(); ++i) {
    m.proposed[i] = live ? controller_->proposed()[i] : 0.f;
    m.executed[i] = live ? controller_->executed()[i] : 0.f;
  }
  m.filter.mode = live ? int8_t(d.mode) : s2c_lcm::filter_record_t::MODE_PASS;
  m.filter.q_hat = live ? d.q_hat : 0.f;
  m.filter.value = live ? d.value : 0.f;
  m.filter.threshold = live ? d.threshold : 0.f;
  m.filter.correction = live ? d.correction : 0.f;
  m.filter.iterations = live ? int16_t(d.iterations) : 0;
  m.rounds_played = rounds_played_;
  m.robot_wins = robot_wins_;
  m.human_wins = human_wins_;
  m.draws = draws_;
  m.robot_safe_rounds = safe_rounds_;
  m.touchdowns = touchdowns_;
  m.timeouts = timeouts_;
  m.human_speed = float(estimator_->human_speed());
  m.human_peak_speed = float(estimator_->human_peak_speed());
  m.human_peak_accel = float(estimator_->human_peak_accel());
  m.interventions = interventions_;
  bus_.publish(comm::channel::kTrialState, m);
}

void Console::publish_status(int64_t now) {
  jobs_->poll();
  s2c_lcm::console_status_t st{};
  st.utime = wall_us();
  st.session_id = session_;
  st.state = phase_name(phase_);
  st.game = s_.rules.variant;
  st.robot_model = s_.console.robot;
  st.methods = methods_.names();
  const bool armed = is_live(phase_);
  st.armed_method = armed ? method_name_ : "";
  st.armed_role = armed ? role_ : "";
  st.twin = s_.twin;
  st.hmac_required = auth_.hmac_required();
  st.links = bus_.link_health();
  TimingSummary t = timing_.summary(now);
  st.tick_median_us = float(t.tick_median_us);
  st.tick_p99_us = float(t.tick_p99_us);
  st.tick_max_us = float(t.tick_max_us);
  st.period_jitter_us = float(t.period_jitter_us);
  st.overruns = int32_t(t.overruns);
  st.commands_accepted = int32_t(counters_.commands_accepted);
  st.commands_rejected = int32_t(counters_.commands_rejected);
  st.jobs = jobs_->status();
  st.io_errors = int32_t(counters_.io_errors);
  st.io_error = printable(counters_.last_io_error, 400);
  st.action_faults = int32_t(counters_.action_faults);
  st.estops = int32_t(counters_.estops);
  bus_.publish(comm::channel::kConsoleStatus, st);
  last_status_ = now;
  status_due_ = false;
}

void Console::shutdown(const std::string& reason) {
  const int64_t now = comm::Bus::monotonic_us();
  stopping_ = true;  // an ARM still in flight is refused (its round stored aborted), opens no log
  safe_stop_ = true;
  send_command(now);
  if (method_ && is_live(phase_)) abort_round(reason, now);
  send_command(now);
  if (log_) close_log();
  close_retired_logs();
  io_->flush();  // everything accepted reaches the store (and its events the bus) before the exit
  publish_status(now);
}

void Console::run(const std::atomic<bool>& stop) {
  const int64_t period = int64_t(std::llround(1e6 / s_.console.control_hz));
  int64_t next = comm::Bus::monotonic_us();
  while (!stop.load()) {
    // Dispatch messages as they arrive until the tick is due.
    for (;;) {
      int64_t rem = next - comm::Bus::monotonic_us();
      if (rem <= 0 || stop.load()) break;
      try {
        if (rem >= 1000) {
          bus_.handle(int(std::min<int64_t>(rem / 1000, 100)));
        } else {
          bus_.drain(1000);
          std::this_thread::sleep_for(std::chrono::microseconds(rem));
        }
      } catch (const std::exception& e) {
        ++counters_.handler_errors;
        warn(std::string("handler error: ") + e.what());
      }
    }
    if (stop.load()) break;
    int64_t start = comm::Bus::monotonic_us();
    if (start - next > period) {  // fell behind by more than a tick: skip, do not burst
      int64_t missed = (start - next) / period;
      timing_.skipped(missed);
      next += missed * period;
    }
    try {
      tick(start);
    } catch (const std::exception& e) {
      // Whatever failed, a command still goes out this tick: a stop in
      // estop, damping otherwise.
      ++counters_.handler_errors;
      warn(std::string("tick error: ") + e.what());
      safe_stop_ = true;
      send_command(start);
    }
    int64_t end = comm::Bus::monotonic_us();
    timing_.record(start, end, next + period);
    next += period;
  }
  try {
    shutdown("console stopped");
  } catch (const std::exception& e) {
    warn(std::string("shutdown: ") + e.what());
  }
}

}  // namespace s2c::console
