// Settings of the simulated twin (`s2c twin`, `s2c console --twin`): config
// section `twin` — message rates, tracker noise, latency and dropout, and
// what drives the simulated human. The robot model and the tracker ids are
// the console's (console.robot, console.robot_tracker, console.human_tracker).
#pragma once

#include <cstdint>
#include <string>

#include "backend/base/config.h"
#include "hardware/twin/human.h"

namespace s2c::twin {

struct TwinConfig {
  double robot_hz = 100;            // ROBOT_STATE (and --dds rt/lowstate) rate
  double tracker_hz = 90;           // TRACKER_POSE rate per tracker
  double robot_latency_ms = 2;      // ROBOT_STATE transport delay
  double tracker_latency_ms = 8;    // TRACKER_POSE transport delay
  double tracker_noise_m = 0.002;   // position noise (std, per axis)
  double tracker_noise_rad = 0.005; // heading noise (std)
  double tracker_dropout = 0.0;     // probability a tracker sample is lost
  double robot_dropout = 0.0;       // probability a ROBOT_STATE is lost
  std::string human = "scripted";   // scripted | keyboard | replay
  std::string human_strategy = "play";  // hardware/twin/human.h
  double human_speed = 2.5;         // speed a scripted human asks for (m/s)
  std::string replay_file;          // human = replay: CSV t, x, y
  double replay_gain = 4.0;         // replay: position feedback (1/s)
  double keyboard_timeout_s = 0.3;  // keyboard: older input means stand still
  double cmd_timeout_s = 0.2;       // planar: no ROBOT_CMD for this long stops the robot
  int64_t seed = 1;                 // noise, dropout and strategy randomness
  bool place_on_arm = true;         // ARMED puts the players at their spawns
  std::string sport_body = "go2walk";  // --sport: what Move drives (go2walk | planar)

  void visit(config::Visitor& v) {
    v.value("robot_hz", robot_hz, 1, 1000, "ROBOT_STATE (and --dds rt/lowstate) rate (Hz)");
    v.value("tracker_hz", tracker_hz, 1, 1000, "TRACKER_POSE rate per tracker (Hz)");
    v.value("robot_latency_ms", robot_latency_ms, 0, 1000, "ROBOT_STATE transport delay (ms)");
    v.value("tracker_latency_ms", tracker_latency_ms, 0, 1000, "TRACKER_POSE transport delay (ms)");
    v.value("tracker_noise_m", tracker_noise_m, 0, 1, "tracker position noise, std per axis (m)");
    v.value("tracker_noise_rad", tracker_noise_rad, 0, 1, "tracker heading noise, std (rad)");
    v.value("tracker_dropout", tracker_dropout, 0, 1, "probability that a tracker sample is lost");
    v.value("robot_dropout", robot_dropout, 0, 1, "probability that a ROBOT_STATE is lost");
    v.value("human", human, {"scripted", "keyboard", "replay"},
            "what drives the human: a strategy, HUMAN_INPUT from the UI, or a recorded track");
    v.value("human_strategy", human_strategy, human_strategy_names(),
            "scripted human: play (goal as attacker, mark as defender), mark, goal, rush, feint, "
            "zigzag, hug (boundary), ram, ...");
    v.value("human_speed", human_speed, 0.1, 15, "speed a scripted human asks for (m/s)");
    v.value("replay_file", replay_file, {}, "human = replay: CSV of t, x, y (s, m, m)");
    v.value("replay_gain", replay_gain, 0, 100, "replay: position feedback gain (1/s)");
    v.value("keyboard_timeout_s", keyboard_timeout_s, 0.01, 10,
            "keyboard: input older than this means stand still (s)");
    v.value("cmd_timeout_s", cmd_timeout_s, 0.01, 10,
            "planar: no ROBOT_CMD for this long stops the robot (s)");
    v.value("seed", seed, int64_t(0), int64_t(1) << 62, "noise, dropout and strategy seed");
    v.value("place_on_arm", place_on_arm, "ARMED puts both players at their spawns");
    v.value("sport_body", sport_body, {"go2walk", "planar"},
            "--sport: the body Move drives: the walking go2 (its walker's response) or the planar "
            "stand-in behind a first-order lag and dead time");
  }
};

}  // namespace s2c::twin
