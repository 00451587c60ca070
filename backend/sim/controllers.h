// Non-learned players for a whole VecEnv: uniform random actions, or one
// scripted Strategy per game. Used by `s2c sim`, training opponents, the
// filter evaluation's scripted attackers and the tournament's references.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "backend/sim/scripted.h"
#include "backend/sim/vec_env.h"

namespace s2c::sim {

class Controller {
 public:
  virtual ~Controller() = default;
  // Writes [N x action_dim(player)] actions for the current observations.
  virtual void act(VecEnv& ve, int player, float* actions) = 0;
  // Call after VecEnv::step so per-game state restarts with new episodes.
  virtual void after_step(const VecEnv&) {}
  // Exact state (random streams, strategy memory), for resume.
  virtual void save(BlobWriter& w) const = 0;
  virtual void load(BlobReader& r) = 0;
};

class RandomController final : public Controller {
 public:
  RandomController(int num_envs, uint64_t seed);
  void act(VecEnv& ve, int player, float* actions) override;
  void save(BlobWriter& w) const override;
  void load(BlobReader& r) override;

 private:
  std::vector<Rng> rng_;
};

class ScriptedController final : public Controller {
 public:
  // `max_speed` <= 0: the robot's own top speed.
  ScriptedController(const std::string& strategy, int num_envs, uint64_t seed,
                     double max_speed = -1);
  void act(VecEnv& ve, int player, float* actions) override;
  void after_step(const VecEnv& ve) override;
  void save(BlobWriter& w) const override;
  void load(BlobReader& r) override;

 private:
  std::vector<std::unique_ptr<Strategy>> strategies_;
  std::vector<Rng> rng_;
  double max_speed_;
};

// "random" or a strategy name (see scripted.h).
std::unique_ptr<Controller> make_controller(const std::string& name, int num_envs, uint64_t seed);

// The strategy a scripted player uses by default in its seat: "goal" for
// players with a line, "intercept" for the asymmetric defender.
std::string default_strategy(const game::Rules& rules, int player);

// Top speed of a robot model for strategies (m/s).
double top_speed(const World& w, int player);

}  // namespace s2c::sim
