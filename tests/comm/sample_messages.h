// Sample messages of every s2c_lcm type with distinct field values, shared by
// the comm tests (memq and udpm).
#pragma once

#include <string>

#include "backend/comm/messages.h"

namespace s2c::comm::testing {

inline s2c_lcm::player_state_t sample_player(float k) {
  s2c_lcm::player_state_t p{};
  for (int i = 0; i < 3; ++i) p.position[i] = k + 0.1f * i;
  for (int i = 0; i < 4; ++i) p.orientation[i] = 0.5f * (i + 1) - k;
  p.yaw = 0.25f * k;
  for (int i = 0; i < 3; ++i) p.velocity[i] = -k - i;
  p.yaw_rate = 0.3f;
  p.margin_solo = 0.7f * k;
  p.margin_coupled = -0.2f;
  p.hull_distance = 1.5f;
  p.closing_ema = 0.05f;
  return p;
}

inline s2c_lcm::trial_state_t sample_trial_state() {
  s2c_lcm::trial_state_t m{};
  m.utime = 1717171717000123;
  m.session_id = 42;
  m.round_id = 7;
  m.phase = s2c_lcm::trial_state_t::PHASE_RUNNING;
  m.tick = 123;
  m.clock_s = 2.46f;
  m.time_left_s = 7.54f;
  m.countdown_s = 0;
  m.game = "asymmetric";
  m.method = "s2c";
  m.robot_role = "attacker";
  m.robot_model = "go2";
  m.robot = sample_player(1.0f);
  m.human = sample_player(-2.0f);
  for (int i = 0; i < 12; ++i) m.joint_position.push_back(0.01f * i - 0.5f);
  m.njoint = 12;
  m.proposed = {0.1f, -0.2f, 0.3f};
  m.executed = {0.05f, -0.1f, 0.25f};
  m.naction = 3;
  m.filter.mode = s2c_lcm::filter_record_t::MODE_PROJECTED;
  m.filter.q_hat = -0.1f;
  m.filter.value = 0.4f;
  m.filter.threshold = 0.2f;
  m.filter.correction = 0.11f;
  m.filter.iterations = 6;
  m.rounds_played = 6;
  m.robot_wins = 4;
  m.human_wins = 1;
  m.draws = 1;
  m.robot_safe_rounds = 5;
  m.touchdowns = 3;
  m.timeouts = 1;
  m.human_speed = 1.2f;
  m.human_peak_speed = 2.1f;
  m.human_peak_accel = 5.4f;
  m.interventions = 17;
  return m;
}

inline s2c_lcm::round_event_t sample_round_event() {
  s2c_lcm::round_event_t m{};
  m.utime = 1717171717500000;
  m.session_id = 42;
  m.round_id = 7;
  m.kind = s2c_lcm::round_event_t::FINISHED;
  m.method = "s2c";
  m.robot_role = "defender";
  m.winner = "robot";
  m.cause = "time_out";
  m.fault = "";
  m.reason = "";
  m.robot_safe = true;
  m.duration_s = 10.0f;
  m.human_peak_speed = 2.4f;
  m.human_peak_accel = 4.3f;
  m.interventions = 9;
  return m;
}

inline s2c_lcm::console_status_t sample_console_status() {
  s2c_lcm::console_status_t m{};
  m.utime = 1717171718000000;
  m.session_id = 42;
  m.state = "armed";
  m.game = "asymmetric";
  m.robot_model = "go2";
  m.methods = {"s2c", "et", "nom", "cpo", "lag"};
  m.nmethod = 5;
  m.armed_method = "s2c";
  m.armed_role = "attacker";
  m.twin = true;
  m.hmac_required = true;
  s2c_lcm::link_health_t a{};
  a.channel = "ROBOT_STATE";
  a.rate_hz = 500;
  a.age_ms = 1.5f;
  a.received = 1000;
  a.rejected = 2;
  s2c_lcm::link_health_t b{};
  b.channel = "TRACKER_POSE";
  b.rate_hz = 180;
  b.age_ms = -1;
  b.received = 0;
  b.rejected = 0;
  m.links = {a, b};
  m.nlink = 2;
  m.tick_median_us = 310;
  m.tick_p99_us = 900;
  m.tick_max_us = 1500;
  m.period_jitter_us = 40;
  m.overruns = 1;
  m.commands_accepted = 12;
  m.commands_rejected = 3;
  s2c_lcm::job_status_t j{};
  j.job_id = 1;
  j.kind = "train";
  j.state = "running";
  j.progress = 0.25f;
  j.line = "step 1000/4000";
  m.jobs = {j};
  m.njob = 1;
  return m;
}

inline s2c_lcm::operator_cmd_t sample_operator_cmd() {
  s2c_lcm::operator_cmd_t m{};
  m.utime = 1717171719000000;
  m.session_id = 42;
  m.seq = 1717171719000000;
  m.sender = "ui@operator";
  m.command = s2c_lcm::operator_cmd_t::ANNOTATE;
  m.role = "";
  m.method = "";
  m.round_id = 7;
  m.text = "human slipped";
  m.outcome_override = "void";
  m.human_cmd[0] = 0.5f;
  m.human_cmd[1] = -0.25f;
  m.nhmac = 0;
  return m;
}

inline s2c_lcm::robot_state_t sample_robot_state() {
  s2c_lcm::robot_state_t m{};
  m.utime = 1717171720000000;
  m.tick = 99999;
  for (int i = 0; i < 12; ++i) {
    m.q[i] = 0.1f * i;
    m.dq[i] = -0.05f * i;
    m.tau_est[i] = 0.5f + i;
  }
  m.quaternion[0] = 1;
  m.quaternion[3] = 0.01f;
  m.gyroscope[2] = 0.3f;
  m.accelerometer[2] = 9.81f;
  for (int i = 0; i < 4; ++i) m.foot_force[i] = static_cast<int16_t>(20 + i);
  m.battery_voltage = 28.9f;
  m.mode = 0;
  return m;
}

inline s2c_lcm::robot_cmd_t sample_robot_cmd() {
  s2c_lcm::robot_cmd_t m{};
  m.utime = 1717171720020000;
  m.seq = 5;
  m.mode = s2c_lcm::robot_cmd_t::MODE_POSITION;
  for (int i = 0; i < 12; ++i) {
    m.q[i] = -0.1f * i;
    m.dq[i] = 0;
    m.kp[i] = 40;
    m.kd[i] = 0.5f;
    m.tau_ff[i] = 0.01f * i;
  }
  return m;
}

inline s2c_lcm::tracker_pose_t sample_tracker_pose() {
  s2c_lcm::tracker_pose_t m{};
  m.utime = 1717171720011000;
  m.tracker_id = "human";
  m.position[0] = 1.25f;
  m.position[1] = -0.75f;
  m.position[2] = 1.1f;
  m.orientation[0] = 1;
  m.valid = true;
  return m;
}

inline s2c_lcm::bus_clients_t sample_bus_clients() {
  s2c_lcm::bus_clients_t m{};
  m.utime = 1717171721000000;
  m.server = "relay";
  m.listen = "127.0.0.1:7700";
  m.accepted = 3;
  m.dropped_slow = 1;
  m.dropped_bad = 0;
  s2c_lcm::bus_client_t a{};
  a.id = 2;
  a.peer = "127.0.0.1:50312";
  a.connected_utime = 1717171700000000;
  a.channels = {"TRIAL_STATE", "CONSOLE_STATUS"};
  a.nchannel = 2;
  a.queue_bytes = 4096;
  a.queue_limit = 4 << 20;
  a.sent = 1234;
  a.refused = 1;
  a.lag_ms = 12.5f;
  s2c_lcm::bus_client_t b{};
  b.id = 3;
  b.peer = "127.0.0.1:50400";
  b.connected_utime = 1717171710000000;
  b.nchannel = 0;
  b.queue_limit = 4 << 20;
  m.clients = {a, b};
  m.nclient = 2;
  return m;
}

}  // namespace s2c::comm::testing
