// The live console: rounds of robot vs human at the control rate, over LCM.
//
//   comm::Bus bus(url);
//   trial::TrialStore store("trials.db");
//   console::Console c(setup, bus, store);   // opens a session, announces it
//   c.run(stop);                             // 50 Hz until stop is set
//
// Round state machine (round_machine.h, docs/CONSOLE.md): idle -> armed
// (role, method) -> countdown -> running -> finished (outcome) -> idle; ABORT
// from armed, countdown or running; ESTOP from any state (-> estop until
// RESET_ESTOP, and nothing else leaves it). Whether an operator command is
// legal in a phase, and what goes with it, is round_machine's command_rule,
// consulted in one place (apply). The phase changes first; then the
// transition is written to the trial store and published as ROUND_EVENT. A
// failed write is an io error (counted, in CONSOLE_STATUS, on stderr), never a
// reason to stay in a phase. Each round's LCM traffic on the project's
// channels, from arming to a moment after its end, goes into its own capped
// LCM log.
//
// Each tick: watchdog (robot state, robot tracker, human tracker ages) ->
// estimate -> observe -> task policy -> safety filter -> ROBOT_CMD ->
// referee -> TRIAL_STATE; CONSOLE_STATUS at status_hz and on every
// transition. Handlers run on the loop's thread (run() dispatches the bus
// between ticks), so an e-stop is acted on as soon as it is dispatched — the
// phase becomes estop and a MODE_STOP command goes out before anything that
// can fail — and every tick after sends MODE_STOP again. An ESTOP is obeyed
// whatever it carries (any session, HMAC or none, strings that are not text).
// Every other OPERATOR_CMD must be text, carry the announced (random) session
// id and pass the authenticator (HMAC when a key file is configured; utime
// within console.command_window_s; replay guard always); anything else is
// rejected and counted.
#pragma once

#include <atomic>
#include <functional>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "backend/comm/log.h"
#include "backend/console/config.h"
#include "backend/console/controller.h"
#include "backend/console/estimator.h"
#include "backend/console/io_worker.h"
#include "backend/console/jobs.h"
#include "backend/console/methods.h"
#include "backend/console/round_machine.h"
#include "backend/console/timing.h"
#include "backend/filter/filter.h"
#include "backend/game/referee.h"
#include "backend/sim/config.h"
#include "backend/sim/world.h"
#include "backend/trial/store.h"
#include "backend/base/text.h"

namespace s2c::console {


struct ConsoleSetup {
  ConsoleConfig console;
  game::Rules rules;
  sim::SimConfig sim;
  filter::FilterParams filter;
  std::string store_path;   // where default log/export/job folders go (beside it)
  std::string config_text;  // stored with the session
  bool twin = false;        // a simulated twin stands in for the hardware
};

using game::role_seat;  // the role -> seat rule of the game (backend/game/rules.h)

struct ConsoleCounters {
  int64_t ticks = 0;
  int64_t commands_accepted = 0, commands_rejected = 0;
  int64_t robot_states_rejected = 0, tracker_poses_rejected = 0;
  int64_t watchdog_trips = 0;
  int64_t estops = 0;
  int64_t handler_errors = 0;
  int64_t io_errors = 0;       // store or log writes that failed (control went on)
  int64_t action_faults = 0;   // non-finite policy/filter outputs replaced by a safe action
  std::string last_rejection;  // why the last command was refused
  std::string last_io_error;   // the latest io error
};

// Where an operator command comes from: the bus (text_ok: its strings are
// text) or console.auto_round (automatic: not counted; an ARM STARTs once armed).
struct CommandOrigin {
  bool text_ok = true;
  bool automatic = false;
};

class Console {
 public:
  // Builds the methods, filters and models, opens a session in the store and
  // subscribes to ROBOT_STATE, TRACKER_POSE and OPERATOR_CMD. InputError for
  // settings that do not fit (control rate vs game.control_dt, a deploy folder
  // for another robot, an unreadable key file, ...).
  Console(const ConsoleSetup& s, comm::Bus& bus, trial::TrialStore& store);
  ~Console();
  Console(const Console&) = delete;
  Console& operator=(const Console&) = delete;

  // The loop: dispatches the bus until each tick's start, ticks at
  // control_hz, records deadlines; returns when `stop` is set (a live round is
  // then aborted with reason "console stopped" and the robot safe-stopped).
  void run(const std::atomic<bool>& stop);
  // One control tick at monotonic time `now_us` (Bus::monotonic_us clock).
  void tick(int64_t now_us);
  // What run() does on exit.
  void shutdown(const std::string& reason);

  int64_t session_id() const { return session_; }
  Phase phase() const { return phase_; }
  int64_t round_id() const { return round_; }
  const ConsoleCounters& counters() const { return counters_; }
  const MethodSet& methods() const { return methods_; }
  TimingSummary timing(int64_t now_us) const { return timing_.summary(now_us); }
  const std::vector<int64_t>& recovered_rounds() const { return store_.recovered_rounds(); }
  // The robot's control step (for `s2c bench console`).
  RobotController& controller() { return *controller_; }
  Estimator& estimator() { return *estimator_; }
  // Publishes CONSOLE_STATUS now.
  void publish_status(int64_t now_us);

 private:
  // handlers
  bool on_robot_state(const s2c_lcm::robot_state_t& m);
  bool on_tracker(const s2c_lcm::tracker_pose_t& m, int64_t recv_utime);
  bool on_command(const s2c_lcm::operator_cmd_t& c, bool text_ok = true);
  bool reject(const s2c_lcm::operator_cmd_t& c, const std::string& why);
  // The one entry for an authenticated command (and any ESTOP): refuses it
  // when command_rule says it is not legal in this phase, else runs its
  // handler with the rule (the actions it takes) and counts it. true:
  // accepted or under way; false: refused (counted in commands_rejected).
  bool apply(const s2c_lcm::operator_cmd_t& c, int64_t now, CommandOrigin o = {});
  // ... as `cmd` (auto_round's START after its ARM, which carries the ARM).
  bool apply(const s2c_lcm::operator_cmd_t& c, Command cmd, int64_t now, CommandOrigin o);
  // Commands that arrived while an ARM waited for the store, in order.
  void replay_deferred();

  // commands: what apply() runs once the command is legal in this phase; each
  // checks its own fields and does the I/O (false: rejected).
  // ARM: checks now, stores the round on the I/O worker and completes at the
  // tick after (complete_arm).
  bool cmd_arm(const s2c_lcm::operator_cmd_t& c, const CommandRule& rule, int64_t now, CommandOrigin o);
  void complete_arm(const s2c_lcm::operator_cmd_t& c, const CommandRule& rule, const Method* m, int seat,
                    int64_t round, const IoResult& r, CommandOrigin o);
  bool cmd_start(const s2c_lcm::operator_cmd_t& c, int64_t now);
  bool cmd_abort(const s2c_lcm::operator_cmd_t& c, const CommandRule& rule, int64_t now);
  void cmd_estop(const s2c_lcm::operator_cmd_t& c, const CommandRule& rule, int64_t now, bool text_ok);
  bool cmd_reset_estop(const s2c_lcm::operator_cmd_t& c, const CommandRule& rule, int64_t now);
  bool cmd_annotate(const s2c_lcm::operator_cmd_t& c, const CommandRule& rule, int64_t now);
  bool cmd_export(const s2c_lcm::operator_cmd_t& c, const CommandRule& rule, int64_t now);
  bool cmd_job(const s2c_lcm::operator_cmd_t& c, int64_t now);
  bool cmd_human_input(const s2c_lcm::operator_cmd_t& c);

  // round transitions
  void begin_running(int64_t now);
  void finish_round(const game::Verdict& v, int64_t now);
  void abort_round(const std::string& reason, int64_t now);
  // The only way the phase changes (round_machine.h); false when illegal.
  bool transition(Event e, int64_t now);
  // Queues a trial-store write on the I/O worker (`work` must capture by
  // value); a failure is an io_error, never a control-flow break. `then`
  // runs on the loop thread once the write is done, whether it failed or not.
  void store_io(const char* what, IoWorker::Work work, std::function<void()> then = {});
  void io_error(const std::string& what, int64_t now);
  // One throttled stderr line (at most 10 a second); `line` must be escaped.
  void warn(const std::string& line);
  std::string stale_reason(int64_t now) const;  // "" when every input is fresh
  std::string robot_stale_reason(int64_t now) const;

  // outputs
  void send_command(int64_t now);
  void publish_trial_state(int64_t now);
  // Every ROUND_EVENT is built here: this session's, of round `round`.
  s2c_lcm::round_event_t round_event(int8_t kind, int64_t utime, int64_t round, const std::string& method,
                                     const std::string& role, bool robot_safe, const std::string& reason) const;
  // ... of the current round (robot_safe: no violation so far).
  s2c_lcm::round_event_t round_event(int8_t kind, int64_t utime, const std::string& reason = "") const;
  void publish_event(int8_t kind, const std::string& reason, int64_t now);
  // Stores round `round` aborted, then publishes `ev` (its ABORTED event).
  void store_abort(int64_t round, int64_t utime, const std::string& reason, const s2c_lcm::round_event_t& ev);
  void open_log(const std::string& path);
  void check_log(int64_t now);  // reports a round log that stopped recording
  void close_log();
  void close_retired_logs();  // logs of earlier rounds, closed outside the bus dispatch
  void close_on_worker(std::unique_ptr<comm::LogWriter> log);  // flush, fsync, rename on the I/O worker

  static int64_t wall_us();

  ConsoleSetup s_;
  comm::Bus& bus_;
  trial::TrialStore& store_;
  std::shared_ptr<const sim::World> world_;
  std::shared_ptr<const sim::RobotModel> robot_model_;
  MethodSet methods_;
  std::unique_ptr<Estimator> estimator_;
  std::unique_ptr<RobotController> controller_;
  comm::CommandAuthenticator auth_;
  std::unique_ptr<JobRunner> jobs_;
  LoopTiming timing_;
  game::Referee referee_;
  game::Variant variant_;
  std::string log_dir_, export_dir_;

  int64_t session_ = 0;
  Phase phase_ = Phase::idle;
  int64_t round_ = 0;
  std::string role_, method_name_;
  const Method* method_ = nullptr;
  int seat_ = 0;
  int64_t countdown_end_ = 0, started_mono_ = 0, finished_mono_ = 0;
  int64_t round_tick_ = 0;
  bool round_started_ = false;  // the current round reached running
  int64_t started_wall_ = 0;
  bool robot_violated_ = false;
  int interventions_ = 0;
  std::vector<trial::TrackSample> human_track_;
  bool standing_ = false;    // go2 stood up since the last damping or stop
  int64_t stand_since_ = 0;  // when the stand-up was asked for
  bool stood(int64_t now) const {
    return standing_ && now - stand_since_ >= int64_t(s_.console.stand_up_s * 1e6);
  }
  bool safe_stop_ = false;   // watchdog tripped: damping until the next ARM
  bool status_due_ = true;
  int64_t last_status_ = -1;
  int64_t cmd_seq_ = 0;
  game::StepReport report_{};
  sim::Measurement robot_m_;
  game::PlayerState human_;
  s2c_lcm::robot_cmd_t cmd_{};
  s2c_lcm::trial_state_t ts_{};

  // score of the session
  int32_t rounds_played_ = 0, robot_wins_ = 0, human_wins_ = 0, draws_ = 0, safe_rounds_ = 0,
          touchdowns_ = 0, timeouts_ = 0;

  std::unique_ptr<comm::LogWriter> log_;
  comm::Bus::SubscriptionId log_sub_ = 0;
  int64_t log_close_at_ = -1;
  struct RetiredLog {
    std::unique_ptr<comm::LogWriter> log;
    comm::Bus::SubscriptionId sub;
  };
  std::vector<RetiredLog> retired_logs_;
  std::vector<comm::Bus::SubscriptionId> subs_;
  std::string auto_role_, auto_method_;  // console.auto_round
  int64_t auto_next_ = 0;
  ConsoleCounters counters_;
  bool log_failure_seen_ = false;
  LineThrottle stderr_throttle_{10, 1'000'000};
  bool arm_pending_ = false;  // an ARM waits for the store
  bool stopping_ = false;     // shutdown() or the destructor has begun
  static constexpr size_t kMaxDeferred = 16;
  std::deque<s2c_lcm::operator_cmd_t> deferred_;
  // Last member: destroyed first, so the work it still holds runs while
  // everything it refers to exists.
  std::unique_ptr<IoWorker> io_;
};

}  // namespace s2c::console
