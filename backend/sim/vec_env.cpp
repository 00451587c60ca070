#include "backend/sim/vec_env.h"

#include <algorithm>

#include "backend/base/rng.h"

namespace s2c::sim {

void ActionHook::apply_all(int n, int player, int obs_dim, int act_dim, const float* filter_obs,
                           const float* proposed, float* executed, ActionDecision* out,
                           ThreadPool* pool) {
  auto body = [&](int b, int e, int worker) {
    for (int i = b; i < e; ++i)
      out[i] = apply(i, player, worker, filter_obs + size_t(i) * obs_dim,
                     proposed + size_t(i) * act_dim, executed + size_t(i) * act_dim);
  };
  if (pool) pool->parallel_for(n, body);
  else body(0, n, 0);
}

VecEnv::VecEnv(std::shared_ptr<const World> world, int num_envs, uint64_t seed, ThreadPool* pool,
               EnvOptions options)
    : world_(std::move(world)), pool_(pool) {
  envs_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i)
    envs_.push_back(std::make_unique<Env>(world_, derive_seed(seed, 0xE17, i), options));
  for (int p = 0; p < 2; ++p) {
    act_dim_[p] = envs_[0]->action_dim(p);
    pol_dim_[p] = envs_[0]->policy_obs_dim(p);
    fil_dim_[p] = envs_[0]->filter_obs_dim(p);
    pol_[p].assign(size_t(num_envs) * pol_dim_[p], 0.f);
    final_pol_[p].assign(size_t(num_envs) * pol_dim_[p], 0.f);
    final_fil_[p].assign(size_t(num_envs) * fil_dim_[p], 0.f);
    fil_[p].assign(size_t(num_envs) * fil_dim_[p], 0.f);
    exec_[p].assign(size_t(num_envs) * act_dim_[p], 0.f);
    for (auto* v : {&reward_[p], &cost_[p], &margin_[p], &progress_[p]}) v->assign(num_envs, 0.f);
    mode_[p].assign(num_envs, 0);
    decision_[p].assign(size_t(num_envs), ActionDecision{});
  }
  last_report_.resize(size_t(num_envs));
  done_.assign(num_envs, 0);
  trunc_.assign(num_envs, 0);
  finished_by_worker_.resize(pool ? pool->size() : 1);
  for (int i = 0; i < num_envs; ++i) write_obs(i);
}

void VecEnv::write_obs(int i) {
  for (int p = 0; p < 2; ++p) {
    envs_[i]->policy_obs(p, pol_[p].data() + size_t(i) * pol_dim_[p]);
    envs_[i]->filter_obs(p, fil_[p].data() + size_t(i) * fil_dim_[p]);
  }
}

void VecEnv::refresh_observations() {
  for (int i = 0; i < num_envs(); ++i) write_obs(i);
}

void VecEnv::reset() {
  auto body = [&](int b, int e, int) {
    for (int i = b; i < e; ++i) {
      envs_[i]->reset();
      write_obs(i);
    }
  };
  if (pool_) pool_->parallel_for(num_envs(), body);
  else body(0, num_envs(), 0);
}

void VecEnv::step(const std::array<const float*, 2>& actions,
                  const std::array<ActionHook*, 2>& hooks) {
  for (auto& f : finished_by_worker_) f.clear();
  // The players' filters first, each over all games at once (a hook may
  // batch them), then the physics.
  const int N = num_envs();
  for (int p = 0; p < 2; ++p) {
    if (hooks[p]) {
      hooks[p]->apply_all(N, p, fil_dim_[p], act_dim_[p], fil_[p].data(), actions[p],
                          exec_[p].data(), decision_[p].data(), pool_);
      for (int i = 0; i < N; ++i) mode_[p][size_t(i)] = decision_[p][size_t(i)].mode;
    } else {
      std::copy(actions[p], actions[p] + size_t(N) * act_dim_[p], exec_[p].begin());
      std::fill(mode_[p].begin(), mode_[p].end(), 0);
    }
  }
  auto body = [&](int b, int e, int worker) {
    std::array<std::vector<double>, 2> ex, pr;
    for (int p = 0; p < 2; ++p) {
      ex[p].resize(act_dim_[p]);
      pr[p].resize(act_dim_[p]);
    }
    for (int i = b; i < e; ++i) {
      Env& env = *envs_[i];
      for (int p = 0; p < 2; ++p) {
        const int A = act_dim_[p];
        const float* a = actions[p] + size_t(i) * A;
        const float* x = exec_[p].data() + size_t(i) * A;
        if (hooks[p]) env.note_decision(p, decision_[p][size_t(i)]);
        for (int k = 0; k < A; ++k) {
          ex[p][k] = x[k];
          pr[p][k] = a[k];
        }
      }
      env.step({ex[0].data(), ex[1].data()}, {pr[0].data(), pr[1].data()});
      const auto& rep = env.report();
      last_report_[size_t(i)] = rep;
      auto r = rep.reward();
      for (int p = 0; p < 2; ++p) {
        reward_[p][i] = float(r[p]);
        cost_[p][i] = rep.margins.violated[p] ? 1.f : 0.f;
        margin_[p][i] = float(rep.margins.total[p]);
        progress_[p][i] = float(env.progress(p));
      }
      done_[i] = env.done();
      trunc_[i] = env.done() && rep.verdict.truncated;
      if (env.done()) {
        for (int p = 0; p < 2; ++p) {
          env.policy_obs(p, final_pol_[p].data() + size_t(i) * pol_dim_[p]);
          env.filter_obs(p, final_fil_[p].data() + size_t(i) * fil_dim_[p]);
        }
        finished_by_worker_[worker].emplace_back(i, env.summary());
        env.reset();
        for (int p = 0; p < 2; ++p)
          if (hooks[p]) hooks[p]->on_episode_start(i, p);
      }
      write_obs(i);
    }
  };
  if (pool_) pool_->parallel_for(num_envs(), body);
  else body(0, num_envs(), 0);
  finished_.clear();
  for (auto& f : finished_by_worker_) finished_.insert(finished_.end(), f.begin(), f.end());
  std::sort(finished_.begin(), finished_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
}

}  // namespace s2c::sim
