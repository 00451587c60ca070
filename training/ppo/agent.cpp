#include "training/ppo/agent.h"

#include <cmath>

namespace s2c::ppo {

Agent::Agent(int obs, int act, const PpoConfig& c, bool cost, Rng& rng)
    : obs_dim(obs), act_dim(act), has_cost_critic(cost), norm(obs, 10.0, c.obs_norm_eps) {
  auto a = nn::parse_activation(c.activation, "train.ppo.activation");
  actor = nn::Mlp(nn::MlpSpec::make(obs, c.hidden, act, a));
  actor.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  critic = nn::Mlp(nn::MlpSpec::make(obs, c.hidden, 1, a));
  critic.init_orthogonal(rng, std::sqrt(2.0), 1.0);
  if (cost) {
    cost_critic = nn::Mlp(nn::MlpSpec::make(obs, c.hidden, 1, a));
    cost_critic.init_orthogonal(rng, std::sqrt(2.0), 1.0);
  }
  log_std = Eigen::VectorXf::Constant(act, float(c.init_log_std));
  nn::AdamConfig ac;
  ac.lr = c.lr;
  ac.eps = c.adam_eps;
  actor_opt = nn::Adam(actor.num_params(), ac);
  log_std_opt = nn::Adam(act, ac);
  critic_opt = nn::Adam(critic.num_params(), ac);
  if (cost) cost_opt = nn::Adam(cost_critic.num_params(), ac);
}

policy::TaskPolicy Agent::policy(const policy::PolicyMeta& meta) const {
  policy::PolicyMeta m = meta;
  m.obs_dim = obs_dim;
  m.act_dim = act_dim;
  return policy::TaskPolicy(m, actor, log_std, norm);
}

void Agent::save(nn::Checkpoint& ck, const std::string& p) const {
  nn::save_mlp(ck, p + "/actor", actor);
  nn::save_mlp(ck, p + "/critic", critic);
  if (has_cost_critic) nn::save_mlp(ck, p + "/cost_critic", cost_critic);
  ck.put_f32(p + "/log_std", std::span<const float>(log_std.data(), size_t(log_std.size())));
  nn::save_normalizer(ck, p + "/obs_norm", norm);
  nn::save_adam(ck, p + "/actor_opt", actor_opt);
  nn::save_adam(ck, p + "/log_std_opt", log_std_opt);
  nn::save_adam(ck, p + "/critic_opt", critic_opt);
  if (has_cost_critic) nn::save_adam(ck, p + "/cost_opt", cost_opt);
}

void Agent::load(const nn::Checkpoint& ck, const std::string& p) {
  nn::load_mlp(ck, p + "/actor", actor);
  nn::load_mlp(ck, p + "/critic", critic);
  if (has_cost_critic) nn::load_mlp(ck, p + "/cost_critic", cost_critic);
  ck.read_f32(p + "/log_std", std::span<float>(log_std.data(), size_t(log_std.size())),
              {uint64_t(log_std.size())});
  nn::load_normalizer(ck, p + "/obs_norm", norm);
  nn::load_adam(ck, p + "/actor_opt", actor_opt, true);
  nn::load_adam(ck, p + "/log_std_opt", log_std_opt, true);
  nn::load_adam(ck, p + "/critic_opt", critic_opt, true);
  if (has_cost_critic) nn::load_adam(ck, p + "/cost_opt", cost_opt, true);
}

}  // namespace s2c::ppo
