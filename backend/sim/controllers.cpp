#include "backend/sim/controllers.h"

#include <algorithm>

namespace s2c::sim {

RandomController::RandomController(int num_envs, uint64_t seed) {
  for (int i = 0; i < num_envs; ++i) rng_.emplace_back(derive_seed(seed, 0xA11, i));
}

void RandomController::act(VecEnv& ve, int player, float* actions) {
  const int A = ve.action_dim(player);
  for (int i = 0; i < ve.num_envs(); ++i)
    for (int k = 0; k < A; ++k) actions[size_t(i) * A + k] = float(rng_[i].uniform(-1, 1));
}

ScriptedController::ScriptedController(const std::string& strategy, int num_envs, uint64_t seed,
                                       double max_speed)
    : max_speed_(max_speed) {
  for (int i = 0; i < num_envs; ++i) {
    strategies_.push_back(make_strategy(strategy));
    rng_.emplace_back(derive_seed(seed, 0x5C1, i));
    strategies_.back()->reset(rng_.back());
  }
}

double top_speed(const World& w, int player) {
  const auto& name = w.robot(player).name();
  if (name == "human") return w.sim().robots.human.max_speed;
  if (name == "go2walk") return w.sim().robots.go2walk.max_forward;
  return w.sim().robots.planar.max_forward;
}

void ScriptedController::act(VecEnv& ve, int player, float* actions) {
  const int A = ve.action_dim(player);
  const double speed = max_speed_ > 0 ? max_speed_ : top_speed(ve.world(), player);
  std::vector<double> a(A);
  for (int i = 0; i < ve.num_envs(); ++i) {
    Env& e = ve.env(i);
    StrategyInput in{&ve.world().rules(), player, &e.player(player), &e.player(1 - player),
                     e.time(), speed};
    StrategyOutput out = strategies_[i]->act(in, rng_[i]);
    strategy_action(ve.world().robot(player), e.measurement(player), out, a.data());
    for (int k = 0; k < A; ++k) actions[size_t(i) * A + k] = float(a[k]);
  }
}

void ScriptedController::after_step(const VecEnv& ve) {
  for (int i = 0; i < ve.num_envs(); ++i)
    if (ve.done()[i]) strategies_[i]->reset(rng_[i]);
}

void RandomController::save(BlobWriter& w) const {
  for (const auto& r : rng_) w.put(r.state());
}
void RandomController::load(BlobReader& r) {
  for (auto& g : rng_) g.set_state(r.get<Rng::State>());
}
void ScriptedController::save(BlobWriter& w) const {
  for (size_t i = 0; i < rng_.size(); ++i) {
    w.put(rng_[i].state());
    strategies_[i]->save(w);
  }
}
void ScriptedController::load(BlobReader& r) {
  for (size_t i = 0; i < rng_.size(); ++i) {
    rng_[i].set_state(r.get<Rng::State>());
    strategies_[i]->load(r);
  }
}

std::unique_ptr<Controller> make_controller(const std::string& name, int num_envs, uint64_t seed) {
  if (name == "random") return std::make_unique<RandomController>(num_envs, seed);
  return std::make_unique<ScriptedController>(name, num_envs, seed);
}

std::string default_strategy(const game::Rules& rules, int player) {
  return rules.goal_direction(player) == 0 ? "intercept" : "goal";
}

}  // namespace s2c::sim
