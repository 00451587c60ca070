#include "training/ppo/gae.h"

#include <cstddef>

namespace s2c::ppo {

void compute_gae(int T, int N, const float* r, const float* v, const float* d, const float* last,
                 double gamma, double lambda, float* adv, float* ret) {
  for (int i = 0; i < N; ++i) {
    double next_adv = 0, next_v = last[i];
    for (int t = T - 1; t >= 0; --t) {
      const size_t k = size_t(t) * N + i;
      const double notdone = 1.0 - d[k];
      const double delta = r[k] + gamma * notdone * next_v - v[k];
      next_adv = delta + gamma * lambda * notdone * next_adv;
      adv[k] = float(next_adv);
      ret[k] = float(next_adv + v[k]);
      next_v = v[k];
    }
  }
}

}  // namespace s2c::ppo
