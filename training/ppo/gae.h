// Generalized advantage estimation over a [T x N] rollout (time-major, one
// column per environment):
//   delta_t = r_t + gamma (1 - d_t) V_{t+1} - V_t,    V_T = last_value
//   A_t     = delta_t + gamma lambda (1 - d_t) A_{t+1},  R_t = A_t + V_t
// d_t = 1 when the episode ended after step t. Time-out truncation is handled
// by the caller adding gamma V(final observation) to r_t (CleanRL treats
// truncation as termination, a known complaint; we bootstrap).
#pragma once

#include <vector>

namespace s2c::ppo {

void compute_gae(int T, int N, const float* rewards, const float* values, const float* dones,
                 const float* last_values, double gamma, double lambda, float* advantages,
                 float* returns);

}  // namespace s2c::ppo
