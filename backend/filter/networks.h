// The three networks one stage-1 run returns for a player, and the robust
// action value the filters evaluate (ALGORITHMS.md section 4):
//   critic      Q(x, u, d)           twin, the minimum is used
//   fallback    pi_safe(x)           = tanh(mean head)
//   adversary   pi_d(x, u)           = tanh(mean head), the opponent's worst response
//   robust value  Q^(x, u) = Q(x, u, pi_d(x, u)),   V(x) = Q^(x, pi_safe(x))
// with the total derivative dQ^/du = dQ/du + (dpi_d/du)^T dQ/dd.
// x is the filter observation normalized by the saved (frozen) normalizer.
//
// On disk a filter is a folder: networks.ckpt (nn::Checkpoint: the networks,
// the normalizer and the metadata) and filter.yaml (the same metadata, human
// readable). Loading a filter made for another robot, opponent or observation
// layout is an InputError naming the field.
#pragma once

#include <memory>
#include <string>

#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"

namespace s2c::filter {

// Observation layout version: bump when sim/observation.h changes the filter layout.
inline constexpr const char* kFilterObsLayout = "filter-obs-v2";

struct FilterMeta {
  std::string robot;      // ego robot model, e.g. "planar"
  std::string opponent;   // opponent model the adversary acts for
  std::string variant;    // game variant it was trained in
  int player = 0;         // seat it was trained for
  std::string layout = kFilterObsLayout;
  int obs_dim = 0, act_dim = 0, opp_dim = 0;
};

struct SafetyNetworks {
  FilterMeta meta;
  nn::Mlp critic1, critic2;  // [x, u, d] -> 1
  nn::Mlp fallback;          // x -> [mean, log_std] (act_dim each)
  nn::Mlp adversary;         // [x, u] -> [mean, log_std] (opp_dim each)
  nn::RunningNormalizer norm;

  // Writes dir/networks.ckpt and dir/filter.yaml (atomically, creating dir).
  void save(const std::string& dir, const std::string& extra_yaml = "") const;
  static std::shared_ptr<SafetyNetworks> load(const std::string& dir);
  // InputError when this filter was not made for `want` (robot, opponent,
  // layout, dimensions); `where` names the filter folder.
  void check_compatible(const FilterMeta& want, const std::string& where) const;
  // Checks the networks' shapes against the metadata.
  void validate(const std::string& where) const;
};

// Single-sample evaluation of the robust value with preallocated buffers;
// one per thread. Each network runs one forward pass per evaluation; the
// gradient reuses the activations of that pass (no second forward).
class RobustValue {
 public:
  explicit RobustValue(const SafetyNetworks& nets);
  // Normalizes and stores the observation for the calls that follow.
  void set_obs(const float* raw_obs);
  // pi_safe(x) into u (act_dim values).
  void fallback_action(float* u);
  // pi_d(x, u) into d (opp_dim values).
  void adversary_action(const float* u, float* d);
  // Q^(x, u).
  float q_hat(const float* u);
  // Q^(x, u) and its total derivative with respect to u (act_dim values).
  float q_hat_grad(const float* u, float* grad_u);
  // The total derivative at the u of the last q_hat / q_hat_grad / value call
  // (backward passes only).
  void last_grad(float* grad_u);
  // V(x) and the fallback action it is evaluated at.
  float value(float* u_safe);
  const SafetyNetworks& nets() const { return nets_; }

 private:
  const SafetyNetworks& nets_;
  int O, A, D;
  Eigen::VectorXf x_, xc_, xa_, w1_, wa_;
  nn::Mlp::SingleWorkspace c1_, c2_, fb_, adv_;
  float last_q1_ = 0, last_q2_ = 0;
};

// The robust value of many (observation, proposal) pairs at once, one matrix
// product per layer (the batched filters of training and evaluation): for
// each pair the fallback action u_safe, V(x) = Q^(x, u_safe) and Q^(x, u).
// Equal to RobustValue up to the rounding of matrix-matrix against
// matrix-vector products. Not thread-safe; one per thread.
class RobustValueBatch {
 public:
  explicit RobustValueBatch(const SafetyNetworks& nets) : nets_(nets) {}
  // obs: n rows of obs_dim raw values; proposed: n rows of act_dim (row-major,
  // as VecEnv's buffers). Writes u_safe (n rows of act_dim), value[n], q_hat[n].
  void evaluate(int n, const float* obs, const float* proposed, float* u_safe, float* value,
                float* q_hat);

 private:
  const SafetyNetworks& nets_;
  Eigen::MatrixXf x_, xa_, xc_;
  nn::Mlp::Workspace c1_, c2_, fb_, adv_;
};

}  // namespace s2c::filter
