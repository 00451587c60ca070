#include "backend/game/rules.h"

#include <cmath>
#include <limits>

#include "backend/base/error.h"

namespace s2c::game {

double Rules::center_x() const {
  return kind() == Variant::Asymmetric ? asymmetric.center_x : symmetric.center_x;
}

int Rules::episode_steps() const {
  return std::max(1, static_cast<int>(std::lround(episode_s / control_dt)));
}

double Rules::ema_beta() const { return std::pow(0.5, control_dt / ema_halflife_s); }

Pose2 Rules::spawn(int player) const {
  if (kind() == Variant::Asymmetric) {
    const auto& s = player == 0 ? asymmetric.attacker_spawn : asymmetric.defender_spawn;
    return {s[0], s[1], s[2]};
  }
  double c = symmetric.center_x;
  return player == 0 ? Pose2{c - symmetric.spawn_x, symmetric.spawn_y, 0.0}
                     : Pose2{c + symmetric.spawn_x, symmetric.spawn_y, M_PI};
}

double Rules::goal_x(int player) const {
  if (kind() == Variant::Asymmetric)
    return player == 0 ? asymmetric.target_x : std::numeric_limits<double>::quiet_NaN();
  return player == 0 ? symmetric.center_x + symmetric.line_x : symmetric.center_x - symmetric.line_x;
}

int Rules::goal_direction(int player) const {
  if (kind() == Variant::Asymmetric) return player == 0 ? +1 : 0;
  return player == 0 ? +1 : -1;
}

bool Rules::crossed_goal(int player, Vec2 pos) const {
  int d = goal_direction(player);
  if (d == 0) return false;
  return d > 0 ? pos.x > goal_x(player) : pos.x < goal_x(player);
}

double Rules::distance_to_goal(int player, Vec2 pos) const {
  int d = goal_direction(player);
  if (d == 0) return 0.0;
  return d > 0 ? goal_x(player) - pos.x : pos.x - goal_x(player);
}

void Rules::validate(const std::string& where) const {
  for (const char* name : {"attacker_spawn", "defender_spawn"}) {
    const auto& s = std::string(name) == "attacker_spawn" ? asymmetric.attacker_spawn
                                                          : asymmetric.defender_spawn;
    if (s.size() != 3)
      throw_input(where, std::string("game.asymmetric.") + name, std::to_string(s.size()) + " values",
                  "expected [x, y, yaw]");
  }
  for (int p = 0; p < 2; ++p) {
    Pose2 s = spawn(p);
    if (s.x <= xmin() || s.x >= xmax() || s.y <= ymin() || s.y >= ymax())
      throw_input(where, "game spawn of player " + std::to_string(p),
                  std::to_string(s.x) + ", " + std::to_string(s.y),
                  "spawn must lie inside the field");
    // A line may lie beyond the boundary: then only a violation reaches it
    // (the safe-RL tests use that to make reward and safety conflict).
    if (goal_direction(p) != 0) {
      if (crossed_goal(p, {s.x, s.y}))
        throw_input(where, "game spawn of player " + std::to_string(p), std::to_string(s.x),
                    "spawn is already past the touchdown line");
    }
  }
  if (episode_s < control_dt)
    throw_input(where, "game.episode_s", std::to_string(episode_s), "shorter than control_dt");
}

int role_seat(const std::string& role, Variant v) {
  if (v == Variant::Asymmetric) {
    if (role == "attacker") return 0;
    if (role == "defender") return 1;
  } else {
    if (role == "player0") return 0;
    if (role == "player1") return 1;
  }
  return -1;
}

int role_seat(const std::string& role) {
  const int s = role_seat(role, Variant::Asymmetric);
  return s >= 0 ? s : role_seat(role, Variant::Symmetric);
}

}  // namespace s2c::game
