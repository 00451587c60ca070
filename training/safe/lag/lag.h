// PPO-Lagrangian (Lag): play continues through violations; a cost critic
// gives cost advantages A_C and, once per iteration before the policy update,
//   lambda <- clip(lambda + lr (J_C - budget), 0, max)      (gradient ascent)
// and PPO optimizes the advantage (A_R - lambda A_C) / (1 + lambda).
// (OmniSafe uses Adam on lambda; Adam on a scalar moves about lr per step
// whatever the violation, so plain ascent is used, ALGORITHMS.md section 6.)
#pragma once

#include "training/safe/method.h"

namespace s2c::safe {

// The multiplier update as a pure function.
double lagrange_update(double lambda, double episode_cost, const LagConfig& c);

std::unique_ptr<SafeMethod> make_lag_method(const LagConfig& c);

}  // namespace s2c::safe
