// One go2 walking under the walker (gait + residual) for training the
// residual: the go2walk robot's mechanics (robots/go2/go2_body.h) and walker
// (robots/go2walk/walker.h) driven step by step, the residual r coming from
// outside (the learner's sampled action) instead of a loaded policy.
//
// A control step mirrors robots/go2walk's: the walker observation is taken
// (Walker::begin_step on the measurement, with the command of this step),
// the residual is set, and the physics substeps track the walker's targets
// (with their velocity feed-forward) through the go2's PD law. The world is
// the touchdown world with the go2walk robot as player 0 and a human standing
// far away (never stepped), on a field far larger than any episode's walk.
//
// Each episode draws the go2's randomization (friction, payload, PD gains;
// sim.randomization), a random spawn heading, a command schedule inside the
// walker's limits (walker.commands) and pushes (walker.pushes). It ends in a
// fall (walker.reward.fall_*) or at the time limit (a truncation).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "backend/sim/robots/go2/go2_body.h"
#include "backend/sim/robots/go2walk/walker.h"
#include "backend/sim/world.h"
#include "training/walker/config.h"

namespace s2c::walker {

// The world the walker trains in (player 0 the go2walk robot).
std::shared_ptr<const sim::World> walker_world(const WalkerTrainConfig& c);

struct StepInfo {
  double reward = 0;
  bool fell = false, truncated = false;
  double lin_error = 0, yaw_error = 0;  // |v_xy - c_xy| (m/s), |wz - c_wz| (rad/s), this step
  bool settled = false;                 // 1 s or more since the command last changed
};

class WalkerEnv {
 public:
  WalkerEnv(std::shared_ptr<const sim::World> world, const TaskConfig& task, uint64_t seed);
  ~WalkerEnv();
  WalkerEnv(const WalkerEnv&) = delete;
  WalkerEnv& operator=(const WalkerEnv&) = delete;

  // A new episode; the observation of its first step is then obs().
  void reset();
  // The walker observation of the coming step (kWalkerObsDim floats).
  const float* obs() const { return obs_.data(); }
  // One control step with residual r (kWalkerActDim values, clipped to
  // [-1, 1]). After a fall or a truncation, final_obs() holds the last
  // observation and the environment has started its next episode.
  StepInfo step(const float* r);
  const float* final_obs() const { return final_obs_.data(); }
  // Moves the episode clock (staggered starts).
  void set_episode_step(int k) { step_ = k; }
  // This environment's model (the episode's randomized copy) and data, for
  // benchmarks that replay its physics (`s2c bench walker`).
  const mjModel* model() const { return model_; }
  const mjData* data() const { return data_; }
  // While set, each physics substep appends the ctrl it stepped with
  // (model()->nu values) to *out; nullptr stops it.
  void record_ctrl(std::vector<double>* out) { ctrl_log_ = out; }
  // Exact state (resume bit for bit).
  std::string snapshot() const;
  void restore(const std::string& blob);

 private:
  void new_segment();
  void observe(float* out);

  std::shared_ptr<const sim::World> world_;
  TaskConfig task_;
  sim::Go2WalkParams walk_;
  mjModel* model_ = nullptr;  // per-episode randomized copy
  mjData* data_ = nullptr;
  std::unique_ptr<sim::Go2Body> body_;
  std::unique_ptr<sim::Walker> walker_;
  std::unique_ptr<sim::Robot> human_;
  Rng rng_;
  std::vector<double>* ctrl_log_ = nullptr;
  sim::RobotRandomization draw_;
  sim::Measurement meas_;
  std::array<float, sim::kWalkerObsDim> obs_{}, final_obs_{};
  std::array<float, sim::kWalkerActDim> prev_r_{};
  std::array<double, 3> want_{};  // the command of the current segment
  sim::Go2Joints last_{};
  bool have_last_ = false;
  int step_ = 0, episode_steps_ = 0, segment_left_ = 0, since_change_ = 0, push_in_ = 0;
};

}  // namespace s2c::walker
