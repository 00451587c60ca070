// Settings of sport mode (`s2c go2-bridge --mode sport`, and the twin's sport
// service, `s2c twin --dds --sport`): config section go2_bridge.sport. The
// command and state watchdogs, the startup wait, the command freshness window
// and the ROBOT_STATE rate are the low-level driver's keys (go2_bridge.*),
// shared by both modes.
#pragma once

#include "backend/base/config.h"

namespace s2c::go2 {

struct Go2SportConfig {
  double tick_hz = 100;          // driver loop: LCM drained, state taken, calls sent
  double max_vx = 2.0;           // forward velocity limit of Move (m/s; the planar model's max_forward)
  double max_vx_back = 1.0;      // backward velocity limit (m/s)
  double max_vy = 1.0;           // lateral velocity limit (m/s; the planar model's max_lateral)
  double max_vyaw = 3.0;         // yaw rate limit (rad/s; the planar model's max_yaw_rate)
  double stand_up_s = 1.5;       // StandUp, then BalanceStand this much later; Move only after
  double damp_delay_s = 0.2;     // StopMove, then Damp this much later (the robot stops walking first)
  bool zero_velocity_stands = true;  // a zero MODE_VELOCITY while damped/stopped stands the robot up
  // The twin's sport service (s2c twin --dds --sport): how the simulated body
  // follows Move. A first-order lag with a dead time; the planar stand-in's
  // acceleration limits apply on top. rt/sportmodestate at twin.robot_hz.
  double sim_latency_s = 0.1;    // dead time from a Move call to the body's response (s)
  double sim_tau_s = 0.15;       // time constant of the velocity response (s)

  void visit(config::Visitor& v) {
    v.value("tick_hz", tick_hz, 10, 1000, "sport driver loop rate: LCM drained, state read, calls sent (Hz)");
    v.value("max_vx", max_vx, 0, 5, "forward velocity limit of Move (m/s)");
    v.value("max_vx_back", max_vx_back, 0, 5, "backward velocity limit of Move (m/s)");
    v.value("max_vy", max_vy, 0, 5, "lateral velocity limit of Move (m/s)");
    v.value("max_vyaw", max_vyaw, 0, 10, "yaw rate limit of Move (rad/s)");
    v.value("stand_up_s", stand_up_s, 0, 20, "StandUp, then BalanceStand after this long; Move only after it (s)");
    v.value("damp_delay_s", damp_delay_s, 0, 5,
            "StopMove, then Damp after this long, on a watchdog trip, stale command, e-stop or exit (s)");
    v.value("zero_velocity_stands", zero_velocity_stands,
            "a zero MODE_VELOCITY while damped or stopped stands the robot up (the planar console "
            "sends zeros when idle or armed); false: only MODE_STAND_UP does");
    v.value("sim_latency_s", sim_latency_s, 0, 2, "twin --sport: dead time of the velocity response (s)");
    v.value("sim_tau_s", sim_tau_s, 0, 5, "twin --sport: time constant of the velocity response (s)");
  }
};

}  // namespace s2c::go2
