#include "training/ppo/filter_hook.h"

#include <stdexcept>

#include "backend/base/thread_pool.h"

namespace s2c::ppo {

FilterHook::FilterHook(std::shared_ptr<const filter::SafetyFilter> f, int num_envs, int workers)
    : f_(std::move(f)) {
  for (int w = 0; w < workers; ++w) scratch_.push_back(f_->make_scratch());
  for (int i = 0; i < num_envs; ++i) state_.push_back(f_->make_state());
  for (auto& st : state_) state_ptr_.push_back(st.get());
  last_.resize(size_t(num_envs));
}

sim::ActionDecision FilterHook::apply(int env, int, int worker, const float* obs,
                                      const float* proposed, float* executed) {
  filter::Decision d =
      f_->apply(obs, proposed, executed, scratch_[size_t(worker)].get(), state_[size_t(env)].get());
  last_[size_t(env)] = d;
  return {int(d.mode), double(d.correction)};
}

void FilterHook::apply_all(int n, int, int, int, const float* obs, const float* proposed,
                           float* executed, sim::ActionDecision* out, ThreadPool* pool) {
  if (n > int(last_.size()) || (pool ? pool->size() : 1) > int(scratch_.size()))
    throw std::logic_error("FilterHook::apply_all: more games or workers than the hook was made for");
  filter::apply_blocks(*f_, n, obs, proposed, executed, last_.data(), scratch_, state_ptr_.data(),
                       pool);
  for (int i = 0; i < n; ++i) out[i] = {int(last_[size_t(i)].mode), double(last_[size_t(i)].correction)};
}

void FilterHook::on_episode_start(int env, int) {
  if (state_[size_t(env)]) state_[size_t(env)]->reset();
}

}  // namespace s2c::ppo
