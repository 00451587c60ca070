#include "backend/policy/task_policy.h"

#include "backend/base/error.h"

#include <cmath>

namespace s2c::policy {

TaskPolicy::TaskPolicy(PolicyMeta meta, nn::Mlp actor, Eigen::VectorXf log_std,
                       nn::RunningNormalizer norm)
    : meta_(std::move(meta)), actor_(std::move(actor)), log_std_(std::move(log_std)),
      norm_(std::move(norm)) {
  norm_.set_frozen(true);
}

void TaskPolicy::act(const Eigen::Ref<const Eigen::MatrixXf>& obs, bool deterministic, Rng* rng,
                     Eigen::MatrixXf& actions, nn::Mlp::Workspace& ws) const {
  Eigen::MatrixXf x(obs.rows(), obs.cols());
  norm_.normalize(obs, x);
  actions = actor_.forward(x, ws);
  if (!deterministic && rng) {
    for (Eigen::Index b = 0; b < actions.cols(); ++b)
      for (Eigen::Index i = 0; i < actions.rows(); ++i)
        actions(i, b) += std::exp(log_std_[i]) * float(rng->normal());
  }
  actions = actions.cwiseMax(-1.f).cwiseMin(1.f);
}

void TaskPolicy::act1(const float* obs, float* action, Scratch& s) const {
  if (s.x.size() != meta_.obs_dim) {
    s.x.resize(meta_.obs_dim);
    actor_.prepare(s.ws);
  }
  for (int i = 0; i < meta_.obs_dim; ++i) s.x[i] = obs[i];
  norm_.normalize(Eigen::Map<Eigen::MatrixXf>(s.x.data(), meta_.obs_dim, 1));
  const auto& y = actor_.forward1(s.x, s.ws);
  for (int i = 0; i < meta_.act_dim; ++i) action[i] = std::clamp(y[i], -1.f, 1.f);
}

void TaskPolicy::save(nn::Checkpoint& ck, const std::string& p) const {
  ck.put_text(p + "/method", meta_.method);
  ck.put_text(p + "/robot", meta_.robot);
  ck.put_text(p + "/variant", meta_.variant);
  ck.put_text(p + "/layout", meta_.layout);
  std::vector<int64_t> dims = {meta_.player, meta_.obs_dim, meta_.act_dim, meta_.iteration};
  ck.put_i64(p + "/dims", dims);
  nn::save_mlp(ck, p + "/actor", actor_);
  ck.put_f32(p + "/log_std", std::span<const float>(log_std_.data(), size_t(log_std_.size())));
  nn::save_normalizer(ck, p + "/obs_norm", norm_);
}

TaskPolicy TaskPolicy::load(const nn::Checkpoint& ck, const std::string& p) {
  PolicyMeta m;
  m.method = ck.text(p + "/method");
  m.robot = ck.text(p + "/robot");
  m.variant = ck.text(p + "/variant");
  m.layout = ck.text(p + "/layout");
  auto dims = ck.i64(p + "/dims");
  if (dims.size() != 4)
    throw InputError(ck.source() + ": " + p + "/dims must have 4 values");
  for (int k = 0; k < 3; ++k)
    if (dims[size_t(k)] < 0 || dims[size_t(k)] > nn::kMaxMlpWidth)
      throw InputError(ck.source() + ": entry '" + p + "/dims': value " + std::to_string(dims[size_t(k)]) +
                       " outside 0.." + std::to_string(nn::kMaxMlpWidth));
  m.player = int(dims[0]);
  m.obs_dim = int(dims[1]);
  m.act_dim = int(dims[2]);
  m.iteration = dims[3];
  nn::Mlp actor = nn::make_mlp(ck, p + "/actor");
  if (actor.inputs() != m.obs_dim || actor.outputs() != m.act_dim)
    throw InputError(ck.source() + ": " + p + "/actor does not match obs_dim/act_dim");
  std::vector<float> ls = ck.f32(p + "/log_std");
  if (int(ls.size()) != m.act_dim)
    throw InputError(ck.source() + ": " + p + "/log_std has the wrong size");
  for (size_t i = 0; i < ls.size(); ++i)
    if (!std::isfinite(ls[i]))
      throw InputError(ck.source() + ": entry '" + p + "/log_std': value " + std::to_string(i) + " is " +
                       std::to_string(ls[i]) + " (must be finite)");
  nn::RunningNormalizer norm = nn::make_normalizer(ck, p + "/obs_norm", m.obs_dim);
  return TaskPolicy(m, std::move(actor), Eigen::Map<Eigen::VectorXf>(ls.data(), m.act_dim), norm);
}

void TaskPolicy::check_compatible(const PolicyMeta& want, const std::string& where) const {
  auto bad = [&](const char* field, const std::string& have, const std::string& need) {
    throw InputError(bad_value(where, std::string("policy ") + field, have,
                               "expected '" + need + "' (trained for another setup)"));
  };
  if (!want.robot.empty() && meta_.robot != want.robot) bad("robot", meta_.robot, want.robot);
  if (!want.variant.empty() && meta_.variant != want.variant) bad("variant", meta_.variant, want.variant);
  if (meta_.layout != want.layout) bad("layout", meta_.layout, want.layout);
  if (meta_.player != want.player) bad("player", std::to_string(meta_.player), std::to_string(want.player));
  if (want.obs_dim && meta_.obs_dim != want.obs_dim)
    bad("obs_dim", std::to_string(meta_.obs_dim), std::to_string(want.obs_dim));
  if (want.act_dim && meta_.act_dim != want.act_dim)
    bad("act_dim", std::to_string(meta_.act_dim), std::to_string(want.act_dim));
}

}  // namespace s2c::policy
