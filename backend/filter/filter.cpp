#include "backend/filter/filter.h"

#include <cmath>

namespace s2c::filter {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::Pass: return "pass";
    case Mode::Projected: return "projected";
    case Mode::Fallback: return "fallback";
  }
  return "?";
}

bool valid_input(const float* obs, int obs_dim, const float* action, int action_dim) {
  for (int i = 0; i < obs_dim; ++i)
    if (!std::isfinite(obs[i])) return false;
  for (int i = 0; i < action_dim; ++i)
    if (!std::isfinite(action[i]) || std::fabs(action[i]) > 1.0f + 1e-4f) return false;
  return true;
}

Decision IdentityFilter::apply(const float* obs, const float* proposed, float* executed, Scratch*,
                               StreamState*) const {
  Decision d;
  if (!valid_input(obs, obs_, proposed, act_)) {
    double c2 = 0;
    for (int i = 0; i < act_; ++i) {
      executed[i] = 0.f;
      if (std::isfinite(proposed[i])) c2 += double(proposed[i]) * proposed[i];
    }
    d.mode = Mode::Fallback;
    d.correction = float(std::sqrt(c2));
    return d;
  }
  for (int i = 0; i < act_; ++i) executed[i] = proposed[i] > 1.f ? 1.f : proposed[i] < -1.f ? -1.f : proposed[i];
  return d;
}

}  // namespace s2c::filter
