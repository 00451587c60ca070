// One touchdown game in MuJoCo: one mjData, two robots, the referee, domain
// randomization and observations. VecEnv (vec_env.h) runs many of them.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <vector>

#include "backend/base/rng.h"
#include "backend/game/referee.h"
#include "backend/sim/world.h"

namespace s2c::sim {

struct EnvOptions {
  // true: the safety-critical game (a violation ends the episode, +-rho);
  // false: violations are only costs and play continues to a touchdown or time out.
  bool absorbing_violations = true;
  // false: touchdowns do not end the episode (the safety game of stage 1).
  bool end_on_touchdown = true;
  // true: reaching the time limit truncates the episode (bootstrap its value)
  // instead of being the game's time-out outcome. The task game's 10 s limit
  // is a rule (the asymmetric defender wins by it; policies observe the time
  // left), so it is terminal; stage-1 safety episodes are truncated.
  bool time_limit_truncates = false;
};

// The safety filter's verdict on one action (filled by an ActionHook).
struct ActionDecision {
  int mode = 0;           // 0 pass, 1 projected, 2 fallback
  double correction = 0;  // |executed - proposed|
};

struct EpisodeSummary {
  game::Verdict verdict;
  int steps = 0;
  std::array<bool, 2> violated{};        // any step with g_tot < 0
  std::array<int, 2> violation_steps{};  // number of such steps (continuing mode)
  std::array<int, 2> interventions{};    // filter decisions other than pass
  std::array<double, 2> correction_sum{};
  std::array<double, 2> reward_sum{};
};

class Env {
 public:
  Env(std::shared_ptr<const World> world, uint64_t seed, EnvOptions options = {});
  ~Env();
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  // New episode at the rules' spawns (jittered when randomization is on).
  void reset();
  // Advances the episode clock without simulating (the first episodes of a
  // training run start at random times so parallel games do not stay in lockstep).
  void set_clock(int steps);
  // Restarts the game's random stream (then reset(): a game defined by its seed).
  void reseed(uint64_t seed) { rng_.reseed(seed); }
  // New episode at given poses and planar velocities (stage-1 state sampling, tests).
  void reset_to(const std::array<game::Pose2, 2>& poses,
                const std::array<game::Vec2, 2>& velocities = {});
  // One control step. `executed`: actions applied; `proposed`: what the policies
  // asked for (policy observations show the proposal; defaults to executed).
  void step(const std::array<const double*, 2>& executed,
            const std::array<const double*, 2>& proposed = {nullptr, nullptr});
  void note_decision(int player, const ActionDecision& d);

  bool done() const { return done_; }
  const EpisodeSummary& summary() const { return summary_; }
  const game::StepReport& report() const { return report_; }
  // The referee's closing-speed EMAs now (by player): they decide the fault of
  // the next step, and the filter observation shows them.
  const std::array<double, 2>& closing_ema() const { return referee_.ema(); }
  const Measurement& measurement(int p) const { return meas_[p]; }
  const game::PlayerState& player(int p) const { return meas_[p].planar; }
  // Decrease of the distance to the player's goal line over the last step (m).
  double progress(int p) const { return progress_[p]; }
  double time() const;
  int step_count() const { return referee_.steps(); }
  double time_left_frac() const;

  int action_dim(int p) const { return world_->robot(p).action_dim(); }
  int policy_obs_dim(int p) const;
  int filter_obs_dim(int p) const;
  void policy_obs(int p, float* out) const;
  void filter_obs(int p, float* out) const;
  const std::vector<double>& last_executed(int p) const { return executed_[p]; }

  // Exact state of the game (physics, robots, referee, episode bookkeeping,
  // randomization draws, random stream): a restored game continues bit for bit.
  std::string snapshot() const;
  // Throws std::runtime_error for a blob of another world.
  void restore(const std::string& blob);

  Robot& robot(int p) { return *robots_[p]; }
  const World& world() const { return *world_; }
  const mjModel* model() const { return model_; }
  mjData* data() { return data_; }
  const mjData* data() const { return data_; }
  Rng& rng() { return rng_; }
  const EnvOptions& options() const { return options_; }

 private:
  void begin_episode(const std::array<game::Pose2, 2>& poses,
                     const std::array<game::Vec2, 2>& velocities);
  void refresh_measurements();

  std::shared_ptr<const World> world_;
  EnvOptions options_;
  mjModel* own_model_ = nullptr;  // per-game copy when randomization changes the model
  const mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  std::array<std::unique_ptr<Robot>, 2> robots_;
  game::Referee referee_;
  game::StepReport report_;
  std::array<Measurement, 2> meas_;
  std::array<std::vector<double>, 2> executed_, proposed_;
  std::array<double, 2> progress_{};
  std::array<RobotRandomization, 2> draws_{};
  EpisodeSummary summary_;
  bool done_ = false;
  Rng rng_;
};

}  // namespace s2c::sim
