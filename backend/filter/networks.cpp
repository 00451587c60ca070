#include "backend/filter/networks.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/nn/checkpoint.h"

namespace s2c::filter {

void SafetyNetworks::validate(const std::string& where) const {
  const auto& m = meta;
  auto check = [&](const nn::Mlp& n, const char* name, int in, int out) {
    if (n.inputs() != in || n.outputs() != out)
      throw InputError(where + ": network '" + name + "' is " + std::to_string(n.inputs()) +
                       " -> " + std::to_string(n.outputs()) + ", expected " + std::to_string(in) +
                       " -> " + std::to_string(out));
  };
  check(critic1, "critic1", m.obs_dim + m.act_dim + m.opp_dim, 1);
  check(critic2, "critic2", m.obs_dim + m.act_dim + m.opp_dim, 1);
  check(fallback, "fallback", m.obs_dim, 2 * m.act_dim);
  check(adversary, "adversary", m.obs_dim + m.act_dim, 2 * m.opp_dim);
  if (norm.dim() != m.obs_dim)
    throw InputError(where + ": normalizer has " + std::to_string(norm.dim()) +
                     " dimensions, expected " + std::to_string(m.obs_dim));
}

static std::string meta_yaml(const FilterMeta& m) {
  std::ostringstream s;
  s << "robot: " << m.robot << "\nopponent: " << m.opponent << "\nvariant: " << m.variant
    << "\nplayer: " << m.player << "\nlayout: " << m.layout << "\nobs_dim: " << m.obs_dim
    << "\nact_dim: " << m.act_dim << "\nopp_dim: " << m.opp_dim << "\n";
  return s.str();
}

void SafetyNetworks::save(const std::string& dir, const std::string& extra_yaml) const {
  validate(dir);
  nn::Checkpoint ck;
  ck.put_text("meta/robot", meta.robot);
  ck.put_text("meta/opponent", meta.opponent);
  ck.put_text("meta/variant", meta.variant);
  ck.put_text("meta/layout", meta.layout);
  std::vector<int64_t> dims = {meta.player, meta.obs_dim, meta.act_dim, meta.opp_dim};
  ck.put_i64("meta/dims", dims);
  nn::save_mlp(ck, "critic1", critic1);
  nn::save_mlp(ck, "critic2", critic2);
  nn::save_mlp(ck, "fallback", fallback);
  nn::save_mlp(ck, "adversary", adversary);
  nn::save_normalizer(ck, "obs_norm", norm);
  make_dirs(dir);
  ck.save(dir + "/networks.ckpt");
  write_file_atomic(dir + "/filter.yaml",
                    "# s2c safety filter (stage-1 synthesis output)\n" + meta_yaml(meta) + extra_yaml);
}

std::shared_ptr<SafetyNetworks> SafetyNetworks::load(const std::string& dir) {
  if (!std::filesystem::is_directory(dir))
    throw InputError(dir + ": not a filter folder (expected DIR/networks.ckpt)");
  auto ck = nn::Checkpoint::load(dir + "/networks.ckpt");
  auto n = std::make_shared<SafetyNetworks>();
  n->meta.robot = ck.text("meta/robot");
  n->meta.opponent = ck.text("meta/opponent");
  n->meta.variant = ck.text("meta/variant");
  n->meta.layout = ck.text("meta/layout");
  auto dims = ck.i64("meta/dims");
  if (dims.size() != 4) throw InputError(dir + "/networks.ckpt: meta/dims must have 4 values");
  for (int k = 0; k < 4; ++k)
    if (dims[size_t(k)] < 0 || dims[size_t(k)] > nn::kMaxMlpWidth)
      throw InputError(dir + "/networks.ckpt: entry 'meta/dims': value " + std::to_string(dims[size_t(k)]) +
                       " outside 0.." + std::to_string(nn::kMaxMlpWidth));
  n->meta.player = int(dims[0]);
  n->meta.obs_dim = int(dims[1]);
  n->meta.act_dim = int(dims[2]);
  n->meta.opp_dim = int(dims[3]);
  n->critic1 = nn::make_mlp(ck, "critic1");
  n->critic2 = nn::make_mlp(ck, "critic2");
  n->fallback = nn::make_mlp(ck, "fallback");
  n->adversary = nn::make_mlp(ck, "adversary");
  n->norm = nn::make_normalizer(ck, "obs_norm", n->meta.obs_dim);
  n->norm.set_frozen(true);
  n->validate(dir + "/networks.ckpt");
  return n;
}

void SafetyNetworks::check_compatible(const FilterMeta& want, const std::string& where) const {
  auto bad = [&](const char* field, const std::string& have, const std::string& need) {
    throw InputError(bad_value(where, std::string("filter ") + field, have,
                               "this run needs '" + need + "' (filter trained for another setup)"));
  };
  if (!want.robot.empty() && meta.robot != want.robot) bad("robot", meta.robot, want.robot);
  if (!want.opponent.empty() && meta.opponent != want.opponent)
    bad("opponent", meta.opponent, want.opponent);
  if (meta.layout != want.layout) bad("layout", meta.layout, want.layout);
  if (want.obs_dim && meta.obs_dim != want.obs_dim)
    bad("obs_dim", std::to_string(meta.obs_dim), std::to_string(want.obs_dim));
  if (want.act_dim && meta.act_dim != want.act_dim)
    bad("act_dim", std::to_string(meta.act_dim), std::to_string(want.act_dim));
  if (want.opp_dim && meta.opp_dim != want.opp_dim)
    bad("opp_dim", std::to_string(meta.opp_dim), std::to_string(want.opp_dim));
}

RobustValue::RobustValue(const SafetyNetworks& n)
    : nets_(n), O(n.meta.obs_dim), A(n.meta.act_dim), D(n.meta.opp_dim) {
  x_.setZero(O);
  xc_.setZero(O + A + D);
  xa_.setZero(O + A);
  w1_.setOnes(1);
  wa_.setZero(2 * D);
  n.critic1.prepare(c1_);
  n.critic2.prepare(c2_);
  n.fallback.prepare(fb_);
  n.adversary.prepare(adv_);
}

void RobustValue::set_obs(const float* raw) {
  Eigen::Map<const Eigen::VectorXf> in(raw, O);
  x_ = in;
  nets_.norm.normalize(Eigen::Map<Eigen::MatrixXf>(x_.data(), O, 1));
  xc_.head(O) = x_;
  xa_.head(O) = x_;
}

void RobustValue::fallback_action(float* u) {
  const auto& y = nets_.fallback.forward1(x_, fb_);
  for (int i = 0; i < A; ++i) u[i] = std::tanh(y[i]);
}

void RobustValue::adversary_action(const float* u, float* d) {
  for (int i = 0; i < A; ++i) xa_[O + i] = u[i];
  const auto& y = nets_.adversary.forward1(xa_, adv_);
  for (int i = 0; i < D; ++i) d[i] = std::tanh(y[i]);
}

float RobustValue::q_hat(const float* u) {
  for (int i = 0; i < A; ++i) xc_[O + i] = u[i];
  adversary_action(u, xc_.data() + O + A);
  last_q1_ = nets_.critic1.forward1(xc_, c1_)[0];
  last_q2_ = nets_.critic2.forward1(xc_, c2_)[0];
  return std::min(last_q1_, last_q2_);
}

void RobustValue::last_grad(float* grad_u) {
  // The smaller critic is the active one of min(Q1, Q2).
  const bool first = last_q1_ <= last_q2_;
  const nn::Mlp& active = first ? nets_.critic1 : nets_.critic2;
  const auto& g = active.backward1(w1_, first ? c1_ : c2_);  // dQ/d[x, u, d]
  // Through the adversary: d = tanh(m(x, u)), dd/du = diag(1 - d^2) dm/du.
  for (int i = 0; i < D; ++i) {
    float di = xc_[O + A + i];
    wa_[i] = g[O + A + i] * (1.f - di * di);
  }
  for (int i = D; i < 2 * D; ++i) wa_[i] = 0.f;
  const auto& ga = nets_.adversary.backward1(wa_, adv_);  // d/d[x, u]
  for (int i = 0; i < A; ++i) grad_u[i] = g[O + i] + ga[O + i];
}

float RobustValue::q_hat_grad(const float* u, float* grad_u) {
  const float q = q_hat(u);
  last_grad(grad_u);
  return q;
}

float RobustValue::value(float* u_safe) {
  fallback_action(u_safe);
  return q_hat(u_safe);
}

void RobustValueBatch::evaluate(int n, const float* obs, const float* proposed, float* u_safe,
                                float* value, float* q_hat) {
  const int O = nets_.meta.obs_dim, A = nets_.meta.act_dim, D = nets_.meta.opp_dim;
  x_.resize(O, n);
  x_ = Eigen::Map<const Eigen::MatrixXf>(obs, O, n);
  nets_.norm.normalize(x_);
  const auto& ym = nets_.fallback.forward(x_, fb_);  // [mean; log_std] x n
  // Columns 0..n-1: (x_i, u_task_i); n..2n-1: (x_i, u_safe_i).
  xa_.resize(O + A, 2 * n);
  xa_.topLeftCorner(O, n) = x_;
  xa_.topRightCorner(O, n) = x_;
  xa_.bottomLeftCorner(A, n) = Eigen::Map<const Eigen::MatrixXf>(proposed, A, n);
  xa_.bottomRightCorner(A, n) = ym.topRows(A).unaryExpr([](float v) { return std::tanh(v); });
  Eigen::Map<Eigen::MatrixXf>(u_safe, A, n) = xa_.bottomRightCorner(A, n);
  const auto& yd = nets_.adversary.forward(xa_, adv_);
  xc_.resize(O + A + D, 2 * n);
  xc_.topRows(O + A) = xa_;
  xc_.bottomRows(D) = yd.topRows(D).unaryExpr([](float v) { return std::tanh(v); });
  const auto& q1 = nets_.critic1.forward(xc_, c1_);
  const auto& q2 = nets_.critic2.forward(xc_, c2_);
  for (int i = 0; i < n; ++i) {
    q_hat[i] = std::min(q1(0, i), q2(0, i));
    value[i] = std::min(q1(0, n + i), q2(0, n + i));
  }
}

}  // namespace s2c::filter
