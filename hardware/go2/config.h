// Settings of the Go2 low-level driver (`s2c go2-bridge`) and of its
// simulated robot port (`s2c go2-sim-port`): config section `go2_bridge`
// (the port's keys under go2_bridge.sim_port), every number a key. Per-joint triples are [hip, thigh, calf], applied to
// all four legs.
#pragma once

#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "hardware/go2/sport_config.h"

namespace s2c::go2 {

// The simulated robot behind `s2c go2-sim-port` (and a twin's --dds mode).
struct Go2SimPortConfig {
  double physics_dt = 0.002;   // MuJoCo step; the motor law runs at this rate
  double state_hz = 500;       // rt/lowstate rate
  double settle_s = 1.0;       // passive (zero torque) pre-roll: starts lying down, as after power-on
  double cmd_timeout_s = 0.0;  // > 0: zero torque after this long without a good frame; 0: hold
  double power_v = 28.8;       // battery voltage reported (V)
  double spawn_x = 0.0, spawn_y = 0.0, spawn_yaw = 0.0;
  void visit(config::Visitor& v) {
    v.value("physics_dt", physics_dt, 1e-4, 0.01, "MuJoCo step of the port; the motor law runs at it (s)");
    v.value("state_hz", state_hz, 1, 2000, "rt/lowstate publish rate (Hz)");
    v.value("settle_s", settle_s, 0, 10, "zero-torque pre-roll before serving (s)");
    v.value("cmd_timeout_s", cmd_timeout_s, 0, 10,
            "zero torque after this long without a good rt/lowcmd frame; 0 holds the last (s)");
    v.value("power_v", power_v, 0, 60, "battery voltage reported in lowstate (V)");
    v.value("spawn_x", spawn_x, -50, 50, "spawn position x (m)");
    v.value("spawn_y", spawn_y, -50, 50, "spawn position y (m)");
    v.value("spawn_yaw", spawn_yaw, -3.2, 3.2, "spawn heading (rad)");
  }
};

struct Go2BridgeConfig {
  double command_hz = 500;          // rt/lowcmd stream rate
  double cmd_timeout_s = 0.2;       // ROBOT_CMD silence longer than this -> damping
  double state_timeout_s = 0.1;     // rt/lowstate silence longer than this -> damping
  double startup_wait_s = 5.0;      // refuse to start when no rt/lowstate arrives in this time
  bool interpolate = true;          // ramp to each new target (false: hold it at once)
  double interp_s = 0.02;           // ramp duration (one 50 Hz command period)
  double damping_kd = 5.0;          // kd of the damping mode (kp 0)
  double kp_max = 80.0;             // gain limits applied to every command
  double kd_max = 10.0;
  std::vector<double> tau_max{23.7, 23.7, 45.4};  // torque limit (also capped by the model's)
  double dq_max = 20.0;             // velocity target limit (rad/s)
  std::vector<double> stand_pose{0.0, 0.67, -1.3};
  std::vector<double> sit_pose{0.0, 1.36, -2.65};
  double stand_up_s = 1.5;          // duration of the stand-up ramp
  double sit_down_s = 1.5;          // duration of the sit-down ramp
  double stand_kp_start = 20.0;     // stand-up: kp ramps from this ...
  double stand_kp = 60.0;           // ... to this, then holds the stand pose with it
  double stand_kd = 5.0;
  double sit_kp = 30.0;             // sit-down ends holding the sit pose with these
  double sit_kd = 5.0;
  bool position_requires_stand = true;  // MODE_POSITION only after a completed stand-up
  double state_hz = 200;            // ROBOT_STATE publish rate (at most the lowstate rate)
  double exit_damping_s = 0.2;      // on exit: stream damping this long before stopping
  double dry_run_print_hz = 10;     // --dry-run: frames printed per second
  double cmd_max_age_s = 0.1;       // motion ROBOT_CMD whose utime is older than this at arrival: refused
  double cmd_max_future_s = 0.1;    // ... or ahead of the driver's wall clock by more than this
  bool check_lowstate = true;       // drop rt/lowstate frames with a bad head or CRC
  Go2SimPortConfig sim_port;        // the simulated robot (s2c go2-sim-port)
  Go2SportConfig sport;             // --mode sport: the robot's own locomotion service

  void visit(config::Visitor& v) {
    v.value("command_hz", command_hz, 50, 2000, "rt/lowcmd stream rate (Hz)");
    v.value("cmd_timeout_s", cmd_timeout_s, 0.02, 5,
            "no accepted ROBOT_CMD for longer than this -> damping (s)");
    v.value("state_timeout_s", state_timeout_s, 0.005, 5,
            "no rt/lowstate for longer than this -> damping (s)");
    v.value("startup_wait_s", startup_wait_s, 0.1, 600,
            "refuse to start when no rt/lowstate arrived within this (s)");
    v.value("interpolate", interpolate, "ramp linearly to each new target (false: hold it at once)");
    v.value("interp_s", interp_s, 0, 1, "duration of the ramp to a new position target (s)");
    v.value("damping_kd", damping_kd, 0.5, 20, "kd of the damping mode, kp 0 (N m s/rad)");
    v.value("kp_max", kp_max, 0, 500, "largest kp passed to the motors (N m/rad)");
    v.value("kd_max", kd_max, 0, 50, "largest kd passed to the motors (N m s/rad)");
    v.value("tau_max", tau_max, 0, 100,
            "torque limit [hip, thigh, calf]: feed-forward plus position term at the measured "
            "position (N m; the model's motor limits cap it too)");
    v.value("dq_max", dq_max, 0, 100, "largest velocity target (rad/s)");
    v.value("stand_pose", stand_pose, -3, 3, "stand pose per leg [hip, thigh, calf] (rad)");
    v.value("sit_pose", sit_pose, -3, 3, "sit (lying) pose per leg [hip, thigh, calf] (rad)");
    v.value("stand_up_s", stand_up_s, 0.1, 20, "stand-up ramp duration (s)");
    v.value("sit_down_s", sit_down_s, 0.1, 20, "sit-down ramp duration (s)");
    v.value("stand_kp_start", stand_kp_start, 0, 500, "kp at the start of the stand-up ramp");
    v.value("stand_kp", stand_kp, 0, 500, "kp at the end of stand-up and while holding the stand pose");
    v.value("stand_kd", stand_kd, 0, 50, "kd during stand-up and the stand hold");
    v.value("sit_kp", sit_kp, 0, 500, "kp at the end of sit-down and while holding the sit pose");
    v.value("sit_kd", sit_kd, 0, 50, "kd during sit-down and the sit hold");
    v.value("position_requires_stand", position_requires_stand,
            "obey MODE_POSITION only after a completed stand-up since the last damping or stop");
    v.value("state_hz", state_hz, 1, 2000, "ROBOT_STATE publish rate, at most one per lowstate (Hz)");
    v.value("exit_damping_s", exit_damping_s, 0, 5, "on exit, stream damping for this long (s)");
    v.value("dry_run_print_hz", dry_run_print_hz, 0.1, 2000, "--dry-run: frames printed per second");
    v.value("cmd_max_age_s", cmd_max_age_s, 0.005, 10,
            "refuse a motion ROBOT_CMD whose utime is older than this when it arrives (s; the "
            "console's and the driver's wall clocks must agree to well within it)");
    v.value("cmd_max_future_s", cmd_max_future_s, 0.001, 10,
            "refuse a motion ROBOT_CMD whose utime is ahead of the driver's wall clock by more (s)");
    v.value("check_lowstate", check_lowstate,
            "drop (and count) rt/lowstate frames whose head is not FE EF or whose CRC is wrong");
    config::section(v, "sim_port", sim_port, "s2c go2-sim-port: the simulated robot on the DDS side");
    config::section(v, "sport", sport, "--mode sport: velocity through the robot's sport service");
  }
  // What the visitor cannot check (lengths, gains that must fit the limits);
  // throws InputError naming `where` and the key.
  void validate(const std::string& where) const {
    auto three = [&](const std::vector<double>& x, const char* key) {
      if (x.size() == 3) return;
      std::string v = "[";
      for (size_t i = 0; i < x.size(); ++i) v += (i ? ", " : "") + std::to_string(x[i]);
      throw_input(where, std::string("go2_bridge.") + key, v + "]",
                  "expected 3 values [hip, thigh, calf]");
    };
    three(tau_max, "tau_max");
    three(stand_pose, "stand_pose");
    three(sit_pose, "sit_pose");
    auto at_most = [&](double x, const char* key, double max, const char* max_key) {
      if (x > max)
        throw_input(where, std::string("go2_bridge.") + key, std::to_string(x),
                    std::string("expected at most go2_bridge.") + max_key + " = " +
                        std::to_string(max));
    };
    at_most(stand_kp_start, "stand_kp_start", kp_max, "kp_max");
    at_most(stand_kp, "stand_kp", kp_max, "kp_max");
    at_most(sit_kp, "sit_kp", kp_max, "kp_max");
    at_most(damping_kd, "damping_kd", kd_max, "kd_max");
    at_most(stand_kd, "stand_kd", kd_max, "kd_max");
    at_most(sit_kd, "sit_kd", kd_max, "kd_max");
  }
};


}  // namespace s2c::go2
