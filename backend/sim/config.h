// Simulation settings (config section `sim`): physics rate, which robot model
// each player is, observation constants, domain randomization, robot parameters.
#pragma once

#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/sim/robots/registry.h"

namespace s2c::sim {

struct ObsConfig {
  double wall_clamp = 1.5;          // wall margins clamped above at this (m)
  double opponent_dmax = 3.0;       // hull distance clamped above at this (m)
  double filter_sense_range = 1.5;  // the filter's opponent block is blanked beyond this (m)
  void visit(config::Visitor& v) {
    v.value("wall_clamp", wall_clamp, 0.1, 100, "wall margins clamped above at this (m)");
    v.value("opponent_dmax", opponent_dmax, 0.1, 100, "opponent distance clamped above (m)");
    v.value("filter_sense_range", filter_sense_range, 0.0, 100,
            "filter observation blanks the opponent beyond this distance (m)");
  }
};

struct Randomization {
  bool enabled = false;
  std::vector<double> friction{0.6, 1.25};  // scale range of contact friction
  std::vector<double> mass{0.9, 1.2};       // scale range of the trunk mass
  std::vector<double> kp{0.85, 1.15};       // scale range of PD stiffness
  std::vector<double> kd{0.8, 1.2};         // scale range of PD damping
  int max_latency_substeps = 2;             // action latency drawn in [0, this] substeps
  double spawn_xy = 0.15;                   // spawn position jitter (m, uniform +-)
  double spawn_yaw = 0.3;                   // spawn heading jitter (rad, uniform +-)
  void visit(config::Visitor& v) {
    v.value("enabled", enabled, "draw new physics parameters every episode");
    v.value("friction", friction, 0.01, 10, "friction scale range [lo, hi]");
    v.value("mass", mass, 0.1, 10, "trunk mass scale range [lo, hi]");
    v.value("kp", kp, 0.01, 10, "PD stiffness scale range [lo, hi]");
    v.value("kd", kd, 0.01, 10, "PD damping scale range [lo, hi]");
    v.value("max_latency_substeps", max_latency_substeps, 0, 100,
            "action latency drawn uniformly in [0, this] physics substeps");
    v.value("spawn_xy", spawn_xy, 0, 5, "spawn position jitter, uniform +- (m)");
    v.value("spawn_yaw", spawn_yaw, 0, 3.2, "spawn heading jitter, uniform +- (rad)");
  }
};

struct SimConfig {
  double physics_dt = 0.005;       // s
  int substeps = 4;                // physics steps per control step
  std::string player0 = "planar";  // robot model of player 0 (the attacker when asymmetric)
  std::string player1 = "planar";  // robot model of player 1
  ObsConfig obs;
  Randomization randomization;
  RobotsConfig robots;
  void visit(config::Visitor& v) {
    v.value("physics_dt", physics_dt, 1e-4, 0.1, "MuJoCo timestep (s)");
    v.value("substeps", substeps, 1, 100, "physics steps per control step");
    v.value("player0", player0, robot_names(), "robot model of player 0 (attacker if asymmetric)");
    v.value("player1", player1, robot_names(), "robot model of player 1 (defender if asymmetric)");
    config::section(v, "obs", obs, "observation constants");
    config::section(v, "randomization", randomization, "domain randomization");
    config::section(v, "robots", robots, "robot model parameters");
  }
  double control_dt() const { return physics_dt * substeps; }
  const std::string& player(int p) const { return p == 0 ? player0 : player1; }
};

}  // namespace s2c::sim
