#include "backend/filter/filter.h"

#include <algorithm>
#include <cmath>

#include "backend/base/thread_pool.h"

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

void SafetyFilter::apply_batch(int n, const float* obs, const float* proposed, float* executed,
                               Decision* out, Scratch* scratch, StreamState* const* states) const {
  const size_t O = size_t(obs_dim()), A = size_t(action_dim());
  for (int i = 0; i < n; ++i)
    out[i] = apply(obs + size_t(i) * O, proposed + size_t(i) * A, executed + size_t(i) * A, scratch,
                   states ? states[i] : nullptr);
}

void apply_blocks(const SafetyFilter& f, int n, const float* obs, const float* proposed,
                  float* executed, Decision* out, const std::vector<std::unique_ptr<Scratch>>& scratch,
                  StreamState* const* states, ThreadPool* pool, int block) {
  if (n <= 0) return;
  const size_t O = size_t(f.obs_dim()), A = size_t(f.action_dim());
  const int blocks = (n + block - 1) / block;
  auto body = [&](int b, int e, int worker) {
    for (int k = b; k < e; ++k) {
      const int r0 = k * block, m = std::min(block, n - r0);
      f.apply_batch(m, obs + size_t(r0) * O, proposed + size_t(r0) * A, executed + size_t(r0) * A,
                    out + r0, scratch[size_t(worker)].get(), states ? states + r0 : nullptr);
    }
  };
  if (pool && blocks > 1) pool->parallel_for(blocks, body);
  else body(0, blocks, 0);
}

}  // namespace s2c::filter
