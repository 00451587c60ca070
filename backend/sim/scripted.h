// Scripted strategies for any player that can follow a planar velocity
// (planar robots and the human): opponents for training and evaluation, the
// attackers of `s2c filter-eval`, and the twin's human.
//   still      stand still
//   goal       run to the own touchdown line, side-stepping an opponent ahead
//   intercept  defend: stay between the attacker and its line, never ram
//   rush       straight to the line at top speed, no dodging
//   feint      fake to one side, then cut to the other, toward the line
//   zigzag     toward the line with a lateral weave
//   hug        run along the nearest sideline toward the line
//   ram        charge straight at the opponent
//   herd       get beside the opponent on the field side and push it outward
//   wander     random walk (new heading about once a second)
// A player without a line (the asymmetric defender) treats "toward the line"
// as "toward the opponent".
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "backend/base/blob.h"
#include "backend/base/rng.h"
#include "backend/game/referee.h"
#include "backend/sim/robot.h"

namespace s2c::sim {

struct StrategyInput {
  const game::Rules* rules;
  int player;
  const game::PlayerState* ego;
  const game::PlayerState* opp;
  double t;          // time in the episode (s)
  double max_speed;  // speed the strategy may ask for (m/s)
};

struct StrategyOutput {
  game::Vec2 velocity;  // desired world-frame velocity (m/s)
  double heading = 0;   // desired yaw (rad)
};

class Strategy {
 public:
  virtual ~Strategy() = default;
  virtual StrategyOutput act(const StrategyInput& in, Rng& rng) = 0;
  virtual void reset(Rng&) {}
  // Internal state, for exact resume.
  virtual void save(BlobWriter&) const {}
  virtual void load(BlobReader&) {}
};

const std::vector<std::string>& strategy_names();
// Throws InputError for an unknown name.
std::unique_ptr<Strategy> make_strategy(const std::string& name);

// The normalized action that makes robot `model` follow `out`; zeros for
// robots that cannot follow a velocity (go2 holds its pose).
void strategy_action(const RobotModel& model, const Measurement& m, const StrategyOutput& out,
                     double* action);

// The speed a strategy should ask of a robot type (its top forward speed).
double strategy_speed(const std::string& robot_name, double human_max_speed, double planar_max);

}  // namespace s2c::sim
