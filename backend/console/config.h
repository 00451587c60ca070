// Settings of the live console (`s2c console`): config section `console`.
// Rates, the round clock, the watchdog, where methods, keys, logs and jobs
// live, the tracker ids and the state-estimation filters. Every key has a
// default; see docs/CONSOLE.md for what each part does.
#pragma once

#include <string>

#include "backend/base/config.h"
#include "backend/trial/human_metrics.h"

namespace s2c::console {

struct ConsoleConfig {
  std::string robot = "go2";         // robot model on the field: go2 (hardware or twin) | planar (twin)
  std::string opponent = "human";    // model the human is refereed as (hull; the filter's opponent)
  double control_hz = 50;            // control loop rate (must match game.control_dt)
  double countdown_s = 3;            // START -> running after this long
  double finished_hold_s = 2;        // finished -> idle after this long
  double stand_up_s = 2;             // go2: MODE_STAND_UP this long before position targets
  double watchdog_ms = 100;          // robot or tracker data older than this -> safe stop, abort
  double status_hz = 1;              // CONSOLE_STATUS rate
  std::string deploy_dir;            // methods the operator can arm (manifest.json); "" built-ins
  std::string key_file;              // HMAC key for OPERATOR_CMD; "" no HMAC (session id only)
  std::string log_dir;               // per-round LCM logs; "" -> logs/ beside the store
  std::string export_dir;            // EXPORT command output; "" -> exports/ beside the store
  std::string jobs_dir;              // background job outputs; "" -> jobs/ beside the store
  std::string s2c_exe;               // binary the jobs run; "" -> this executable
  int max_jobs = 2;                  // background jobs running at once
  std::string robot_tracker = "robot";  // TRACKER_POSE tracker_id on the robot's trunk
  std::string human_tracker = "human";  // TRACKER_POSE tracker_id worn by the human
  double foot_contact = 20;          // ROBOT_STATE foot_force above this counts as contact
  double max_human_cmd = 6;          // HUMAN_INPUT speeds above this are out of range (m/s)
  double max_position = 50;          // tracker positions beyond this are out of range (m)
  std::string auto_round;            // "ROLE:METHOD": arm and start whenever idle (demos, tests)
  bool allow_unsigned = false;       // hardware without key_file: only when the operator says so
  double command_window_s = 30;      // OPERATOR_CMD utime must be this close to the console's clock
  double max_clock_skew_ms = 500;    // TRACKER_POSE utime later than arrival + this is refused
  std::string log_channels =         // what a round's LCM log records (an LCM channel pattern)
      "TRIAL_STATE|ROUND_EVENT|CONSOLE_STATUS|OPERATOR_CMD|ROBOT_STATE|ROBOT_CMD|TRACKER_POSE";
  double log_max_mb = 64;            // a round log stops growing at this size (MB)
  trial::KinematicsParams human_metrics;  // human tracker: HPS/HPA and live speed
  trial::KinematicsParams robot_tracking;  // robot tracker: planar velocity estimate

  ConsoleConfig() { robot_tracking.jerk_psd = 50; }

  void visit(config::Visitor& v) {
    v.value("robot", robot, {"go2", "planar", "go2walk"},
            "robot model on the field (planar, and go2walk: the go2 walked by the walker, only with "
            "a simulated twin)");
    v.value("opponent", opponent, {"human", "planar", "go2"},
            "model the human is refereed as: its hull, and the opponent the filter was trained against");
    v.value("control_hz", control_hz, 1, 1000, "control loop rate (Hz); must equal 1 / game.control_dt");
    v.value("countdown_s", countdown_s, 0, 60, "START -> running after this countdown (s)");
    v.value("stand_up_s", stand_up_s, 0, 60,
            "go2: send MODE_STAND_UP this long after arming before joint targets; at least the "
            "driver's go2_bridge.stand_up_s (s)");
    v.value("finished_hold_s", finished_hold_s, 0, 600, "finished -> idle after this long (s)");
    v.value("watchdog_ms", watchdog_ms, 5, 10000,
            "robot or tracker data older than this -> safe stop and abort (ms)");
    v.value("status_hz", status_hz, 0.1, 50, "CONSOLE_STATUS rate (Hz)");
    v.value("deploy_dir", deploy_dir, {},
            "folder with manifest.json (methods) and filter/; empty: built-in methods");
    v.value("key_file", key_file, {}, "HMAC-SHA256 key for operator commands; empty: none");
    v.value("log_dir", log_dir, {}, "per-round LCM logs; empty: logs/ beside the store");
    v.value("export_dir", export_dir, {}, "EXPORT output folder; empty: exports/ beside the store");
    v.value("jobs_dir", jobs_dir, {}, "background job folders; empty: jobs/ beside the store");
    v.value("s2c_exe", s2c_exe, {}, "executable background jobs run; empty: this s2c");
    v.value("max_jobs", max_jobs, 0, 16, "background jobs running at once");
    v.value("robot_tracker", robot_tracker, {}, "tracker_id of the tracker on the robot's trunk");
    v.value("human_tracker", human_tracker, {}, "tracker_id of the tracker the human wears");
    v.value("foot_contact", foot_contact, 0, 10000, "foot_force reading above which a foot is in contact");
    v.value("max_human_cmd", max_human_cmd, 0.1, 50, "HUMAN_INPUT speed limit; faster is out of range (m/s)");
    v.value("max_position", max_position, 1, 10000, "tracker positions farther than this are out of range (m)");
    v.value("auto_round", auto_round, {},
            "ROLE:METHOD, e.g. attacker:goal: arm and start that round whenever idle with fresh inputs "
            "(unattended twin demos and tests); empty: the operator arms");
    v.value("allow_unsigned", allow_unsigned,
            "hardware trials without key_file: anyone on the network could then arm, start and reset "
            "the e-stop; off by default (twins are always allowed without a key)");
    v.value("command_window_s", command_window_s, 1, 3600,
            "operator commands whose utime differs from the console's clock by more than this are "
            "refused (a captured signed command expires) (s)");
    v.value("max_clock_skew_ms", max_clock_skew_ms, 1, 60000,
            "TRACKER_POSE samples stamped later than their arrival plus this are refused (a tracker "
            "clock stepped forward) (ms)");
    v.value("log_channels", log_channels, {},
            "LCM channel pattern each round's log records (a regular expression; the project's "
            "channels by default)");
    v.value("log_max_mb", log_max_mb, 0.01, 100000, "a round log stops recording at this size (MB)");
    config::section(v, "human_metrics", human_metrics, "human tracker filter (HPS, HPA, live speed)");
    config::section(v, "robot_tracking", robot_tracking, "robot tracker filter (planar velocity)");
  }
};

}  // namespace s2c::console
