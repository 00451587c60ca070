// The touchdown game's rules: field, lines, spawns, episode length, failure
// thresholds and payoffs, for the symmetric and the asymmetric variant.
// Every number is a config key (section `game` of every config file).
//
// Players are indexed 0 and 1 (the paper's players 1 and 2, with signs
// sigma^0 = +1, sigma^1 = -1). In the asymmetric game player 0 attacks (must
// reach the target line before time out) and player 1 defends.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/game/geometry.h"

namespace s2c::game {

enum class Variant { Symmetric, Asymmetric };

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

struct SymmetricLayout {
  double center_x = 0.0;  // field centre along x (m)
  double line_x = 1.9;    // touchdown lines at center_x +- line_x (m)
  double spawn_x = 1.4;   // spawns at center_x -+ spawn_x, facing each other (m)
  double spawn_y = 0.0;   // spawn y (m)
  void visit(config::Visitor& v) {
    v.value("center_x", center_x, -50, 50, "field centre x (m)");
    v.value("line_x", line_x, 0.1, 50, "touchdown lines at center_x +- line_x (m)");
    v.value("spawn_x", spawn_x, 0.0, 50, "players spawn at center_x -+ spawn_x (m)");
    v.value("spawn_y", spawn_y, -50, 50, "spawn y of both players (m)");
  }
};

struct AsymmetricLayout {
  double center_x = 0.2;         // field centre along x (m)
  double target_x = 1.9;         // the attacker scores when its base x exceeds this (m)
  std::vector<double> attacker_spawn{-1.4, 0.0, 0.0};      // x, y, yaw
  std::vector<double> defender_spawn{0.75, 0.0, 3.14159265358979};
  void visit(config::Visitor& v) {
    v.value("center_x", center_x, -50, 50, "field centre x (m)");
    v.value("target_x", target_x, -50, 50, "attacker scores when its base x > target_x (m)");
    v.value("attacker_spawn", attacker_spawn, -50, 50, "attacker (player 0) spawn [x, y, yaw]");
    v.value("defender_spawn", defender_spawn, -50, 50, "defender (player 1) spawn [x, y, yaw]");
  }
};

struct Rules {
  std::string variant = "symmetric";
  double field_length = 5.2;      // along x (m)
  double field_width = 3.0;       // along y (m)
  double episode_s = 10.0;        // time limit (s)
  double control_dt = 0.02;       // one referee step per control step (s)
  double max_tilt_deg = 70.0;     // fell: tilt above this
  double min_height = 0.10;       // fell: trunk centre below this height (m)
  double ema_halflife_s = 0.12;   // closing-speed EMA half-life: beta = 0.5^(dt / halflife)
  double touchdown_reward = 1.0;  // sparse reward for reaching the line first
  double rho = 1.0;               // absorbing win/loss reward for the opponent's violation
  SymmetricLayout symmetric;
  AsymmetricLayout asymmetric;

  void visit(config::Visitor& v) {
    v.value("variant", variant, {"symmetric", "asymmetric"}, "which touchdown game");
    v.value("field_length", field_length, 0.5, 100, "field length along x (m)");
    v.value("field_width", field_width, 0.5, 100, "field width along y (m)");
    v.value("episode_s", episode_s, 0.02, 3600, "episode time limit (s)");
    v.value("control_dt", control_dt, 0.001, 1.0, "control period (s), one referee step each");
    v.value("max_tilt_deg", max_tilt_deg, 1, 180, "a player fell when its tilt exceeds this (deg)");
    v.value("min_height", min_height, 0, 10, "a player fell when its trunk is below this (m)");
    v.value("ema_halflife_s", ema_halflife_s, 0.001, 100, "closing-speed EMA half-life (s)");
    v.value("touchdown_reward", touchdown_reward, 0, 1000, "sparse reward for a touchdown");
    v.value("rho", rho, 0, 1000, "absorbing reward when the opponent violates safety");
    config::section(v, "symmetric", symmetric, "symmetric game layout");
    config::section(v, "asymmetric", asymmetric, "asymmetric game layout (player 0 attacks)");
  }

  // Derived quantities.
  Variant kind() const { return variant == "asymmetric" ? Variant::Asymmetric : Variant::Symmetric; }
  double center_x() const;
  double xmin() const { return center_x() - 0.5 * field_length; }
  double xmax() const { return center_x() + 0.5 * field_length; }
  double ymin() const { return -0.5 * field_width; }
  double ymax() const { return 0.5 * field_width; }
  int episode_steps() const;
  double ema_beta() const;
  Pose2 spawn(int player) const;
  // The x of the line player `player` must cross (+-inf for a defender: none).
  double goal_x(int player) const;
  // +1 if the player scores by exceeding goal_x, -1 if by going below it, 0 none.
  int goal_direction(int player) const;
  bool crossed_goal(int player, Vec2 pos) const;
  // Signed distance still to go to the goal line (> 0 before it); 0 for no goal.
  double distance_to_goal(int player, Vec2 pos) const;
  // Checks consistency beyond single-key ranges (spawns inside the field...).
  void validate(const std::string& where) const;
};

// The seat (0 or 1) a robot role plays in a variant: attacker 0 and defender 1
// in the asymmetric game, player0 and player1 in the symmetric one; -1 for a
// role that does not belong to the variant. The console, the twin, the UI and
// the Foxglove scene all read roles through this rule.
int role_seat(const std::string& role, Variant v);
// The same for a reader that does not know the variant (a role names its
// variant); -1 for an unknown role.
int role_seat(const std::string& role);

}  // namespace s2c::game
