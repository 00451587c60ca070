// `s2c walker train` settings: the simulation (section `sim`: the go2walk
// robot's parameters, the go2's domain randomization), the walker task
// (section `walker`: episodes, command schedule, pushes, reward) and the PPO
// hyper-parameters (section `ppo`, the project's PpoConfig).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/sim/config.h"
#include "training/ppo/config.h"

namespace s2c::walker {

// Commands a training episode follows: segments of random length, each a
// zero command, a top speed on one axis, or a uniform draw inside the
// walker's limits (robots.go2walk.max_*).
struct CommandConfig {
  std::vector<double> segment_s{2.0, 5.0};  // segment length range (s)
  double p_zero = 0.15;                     // share of zero commands
  double p_top = 0.3;                       // share of top speeds (one axis at its limit)
  void visit(config::Visitor& v) {
    v.value("segment_s", segment_s, 0.1, 1000, "command segment length range [lo, hi] (s)");
    v.value("p_zero", p_zero, 0, 1, "share of segments with a zero command");
    v.value("p_top", p_top, 0, 1, "share of segments at a top speed on one axis");
  }
};

// Random horizontal pushes on the trunk.
struct PushConfig {
  bool enabled = true;
  std::vector<double> every_s{2.0, 5.0};  // time between pushes, uniform range (s)
  std::vector<double> force{20.0, 70.0};  // force magnitude range (N), random direction
  double duration_s = 0.1;
  void visit(config::Visitor& v) {
    v.value("enabled", enabled, "push the trunk at random times");
    v.value("every_s", every_s, 0.1, 1000, "time between pushes, range [lo, hi] (s)");
    v.value("force", force, 0, 1000, "push force range [lo, hi] (N)");
    v.value("duration_s", duration_s, 0.005, 5, "push duration (s)");
  }
};

// Per control step:
//   r = lin * exp(-|v_xy - c_xy|^2 / sigma) + yaw * exp(-(wz - c_wz)^2 / sigma)
//       - residual |r|^2 / 12 - rate |r - r_prev|^2 / 12 - tilt |g_xy|^2
// and -fall once when the trunk falls (the episode ends there).
struct RewardConfig {
  double sigma = 0.25;       // tracking kernel width (m^2/s^2, rad^2/s^2)
  double lin = 1.0;          // weight of the (vx, vy) tracking term
  double yaw = 0.5;          // weight of the turn-rate tracking term
  double residual = 0.05;    // weight of the mean squared residual
  double rate = 0.05;        // weight of the mean squared residual change
  double tilt = 1.0;         // weight of the squared horizontal gravity component
  double fall = 10.0;        // one-off penalty of a fall
  double fall_tilt_deg = 50; // a fall: trunk tilt above this ...
  double fall_height = 0.15; // ... or trunk centre below this (m)
  void visit(config::Visitor& v) {
    v.value("sigma", sigma, 1e-4, 100, "tracking kernel width");
    v.value("lin", lin, 0, 100, "weight of the planar velocity tracking term");
    v.value("yaw", yaw, 0, 100, "weight of the turn-rate tracking term");
    v.value("residual", residual, 0, 100, "penalty on the mean squared residual");
    v.value("rate", rate, 0, 100, "penalty on the mean squared change of the residual");
    v.value("tilt", tilt, 0, 100, "penalty on the squared trunk tilt (horizontal gravity)");
    v.value("fall", fall, 0, 1e4, "penalty of a fall (ends the episode)");
    v.value("fall_tilt_deg", fall_tilt_deg, 1, 180, "a fall: tilt above this (deg)");
    v.value("fall_height", fall_height, 0, 1, "a fall: trunk centre below this (m)");
  }
};

struct TaskConfig {
  int64_t seed = 1;
  double episode_s = 20;        // episode length (time limit: truncation, bootstrapped)
  int checkpoint_every = 20;    // iterations between checkpoints (and resume states)
  CommandConfig commands;
  PushConfig pushes;
  RewardConfig reward;
  void visit(config::Visitor& v) {
    v.value("seed", seed, int64_t(0), int64_t(1) << 62, "random seed of the run");
    v.value("episode_s", episode_s, 0.1, 1e4, "episode length (s)");
    v.value("checkpoint_every", checkpoint_every, 1, 1 << 20,
            "iterations between checkpoints and resume states");
    config::section(v, "commands", commands, "the velocity command schedule of training episodes");
    config::section(v, "pushes", pushes, "random pushes on the trunk");
    config::section(v, "reward", reward, "reward terms");
  }
};

struct WalkerTrainConfig {
  sim::SimConfig sim;
  TaskConfig walker;
  ppo::PpoConfig ppo;
  WalkerTrainConfig() {
    sim.player0 = "go2walk";
    sim.player1 = "human";
    sim.randomization.enabled = true;
    sim.robots.go2walk.policy = "";  // trains on the gait alone
    ppo.num_envs = 16;
    ppo.rollout_steps = 128;
    ppo.iterations = 300;
    ppo.epochs = 5;
    ppo.minibatches = 4;
    ppo.init_log_std = -1.5;
    ppo.stagger_starts = true;
  }
  void visit(config::Visitor& v) {
    config::section(v, "sim", sim, "the simulation: go2walk parameters, domain randomization");
    config::section(v, "walker", walker, "the walker task: episodes, commands, pushes, reward");
    config::section(v, "ppo", ppo, "PPO hyper-parameters (the project's PPO)");
  }
};

}  // namespace s2c::walker
