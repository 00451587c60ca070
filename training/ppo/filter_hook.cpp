#include "training/ppo/filter_hook.h"

namespace s2c::ppo {

FilterHook::FilterHook(std::shared_ptr<const filter::SafetyFilter> f, int num_envs, int workers)
    : f_(std::move(f)) {
  for (int w = 0; w < workers; ++w) scratch_.push_back(f_->make_scratch());
  for (int i = 0; i < num_envs; ++i) state_.push_back(f_->make_state());
  last_.resize(size_t(num_envs));
}

sim::ActionDecision FilterHook::apply(int env, int, int worker, const float* obs,
                                      const float* proposed, float* executed) {
  filter::Decision d =
      f_->apply(obs, proposed, executed, scratch_[size_t(worker)].get(), state_[size_t(env)].get());
  last_[size_t(env)] = d;
  return {int(d.mode), double(d.correction)};
}

void FilterHook::on_episode_start(int env, int) {
  if (state_[size_t(env)]) state_[size_t(env)]->reset();
}

}  // namespace s2c::ppo
