#include "training/synthesis/sac.h"

#include <algorithm>
#include <cmath>

#include "backend/base/blob.h"
#include "backend/base/error.h"
#include "backend/nn/loss.h"

namespace s2c::synthesis {

using Eigen::MatrixXf;
using Eigen::RowVectorXf;
using Eigen::VectorXf;

// ------------------------------------------------------------ replay
ReplayBuffer::ReplayBuffer(int64_t capacity, int obs_dim, int act_dim, int adv_dim)
    : cap_(capacity), O(obs_dim), A(act_dim), D(adv_dim) {
  obs_.resize(size_t(cap_) * O);
  next_.resize(size_t(cap_) * O);
  u_.resize(size_t(cap_) * A);
  d_.resize(size_t(cap_) * D);
  g_.resize(size_t(cap_));
  term_.resize(size_t(cap_));
}

void ReplayBuffer::add(const float* obs, const float* u, const float* d, const float* next_obs,
                       float g_next, bool terminal) {
  const size_t k = size_t(head_);
  std::copy(obs, obs + O, obs_.begin() + k * O);
  std::copy(next_obs, next_obs + O, next_.begin() + k * O);
  std::copy(u, u + A, u_.begin() + k * A);
  std::copy(d, d + D, d_.begin() + k * D);
  g_[k] = g_next;
  term_[k] = terminal ? 1.f : 0.f;
  head_ = (head_ + 1) % cap_;
  size_ = std::min(size_ + 1, cap_);
}

void ReplayBuffer::sample(int batch, Rng& rng, Transitions& out) const {
  out.obs.resize(O, batch);
  out.next_obs.resize(O, batch);
  out.u.resize(A, batch);
  out.d.resize(D, batch);
  out.g_next.resize(batch);
  out.terminal.resize(batch);
  for (int j = 0; j < batch; ++j) {
    const size_t k = size_t(rng.below(uint64_t(size_)));
    out.obs.col(j) = Eigen::Map<const VectorXf>(obs_.data() + k * O, O);
    out.next_obs.col(j) = Eigen::Map<const VectorXf>(next_.data() + k * O, O);
    out.u.col(j) = Eigen::Map<const VectorXf>(u_.data() + k * A, A);
    out.d.col(j) = Eigen::Map<const VectorXf>(d_.data() + k * D, D);
    out.g_next[j] = g_[k];
    out.terminal[j] = term_[k];
  }
}

void ReplayBuffer::save(nn::Checkpoint& ck, const std::string& p) const {
  std::vector<int64_t> head = {cap_, size_, head_, O, A, D};
  ck.put_i64(p + "/head", head);
  const size_t n = size_t(size_);
  ck.put_f32(p + "/obs", std::span<const float>(obs_.data(), n * O));
  ck.put_f32(p + "/next", std::span<const float>(next_.data(), n * O));
  ck.put_f32(p + "/u", std::span<const float>(u_.data(), n * A));
  ck.put_f32(p + "/d", std::span<const float>(d_.data(), n * D));
  ck.put_f32(p + "/g", std::span<const float>(g_.data(), n));
  ck.put_f32(p + "/term", std::span<const float>(term_.data(), n));
}

void ReplayBuffer::load(const nn::Checkpoint& ck, const std::string& p) {
  auto head = ck.i64(p + "/head");
  if (head.size() != 6 || head[0] != cap_ || head[3] != O || head[4] != A || head[5] != D)
    throw InputError(ck.source() + ": " + p + "/head does not match this replay buffer");
  size_ = head[1];
  head_ = head[2];
  const uint64_t n = uint64_t(size_);
  ck.read_f32(p + "/obs", std::span<float>(obs_.data(), n * O), {n * O});
  ck.read_f32(p + "/next", std::span<float>(next_.data(), n * O), {n * O});
  ck.read_f32(p + "/u", std::span<float>(u_.data(), n * A), {n * A});
  ck.read_f32(p + "/d", std::span<float>(d_.data(), n * D), {n * D});
  ck.read_f32(p + "/g", std::span<float>(g_.data(), n), {n});
  ck.read_f32(p + "/term", std::span<float>(term_.data(), n), {n});
}

// ------------------------------------------------------------ agents
SafetyAgents::SafetyAgents(int obs_dim, int act_dim, int adv_dim, const SynthesisConfig& c, Rng& rng)
    : c_(c), O(obs_dim), A(act_dim), D(adv_dim), norm_(obs_dim, 10.0, 1e-2) {
  auto act = nn::parse_activation(c.activation, "synthesis.activation");
  q1_ = nn::Mlp(nn::MlpSpec::make(O + A + D, c.critic_hidden, 1, act));
  q2_ = nn::Mlp(nn::MlpSpec::make(O + A + D, c.critic_hidden, 1, act));
  fallback_ = nn::Mlp(nn::MlpSpec::make(O, c.actor_hidden, 2 * A, act));
  adversary_ = nn::Mlp(nn::MlpSpec::make(O + A, c.actor_hidden, 2 * D, act));
  q1_.init_fan_in_uniform(rng);
  q2_.init_fan_in_uniform(rng);
  fallback_.init_fan_in_uniform(rng);
  adversary_.init_fan_in_uniform(rng);
  q1t_ = q1_;
  q2t_ = q2_;
  nn::AdamConfig ac;
  ac.lr = c.lr;
  q1_opt_ = nn::Adam(q1_.num_params(), ac);
  q2_opt_ = nn::Adam(q2_.num_params(), ac);
  fb_opt_ = nn::Adam(fallback_.num_params(), ac);
  adv_opt_ = nn::Adam(adversary_.num_params(), ac);
  ac_opt_ = nn::Adam(1, ac);
  ad_opt_ = nn::Adam(1, ac);
  reset_temperatures();
}

void SafetyAgents::reset_temperatures() {
  log_alpha_c_ = VectorXf::Constant(1, float(std::log(c_.init_alpha)));
  log_alpha_d_ = VectorXf::Constant(1, float(std::log(c_.init_alpha)));
  ac_opt_.reset();
  ad_opt_.reset();
}

void SafetyAgents::normalize(const Eigen::Ref<const MatrixXf>& raw, MatrixXf& x) const {
  x.resize(raw.rows(), raw.cols());
  norm_.normalize(raw, x);
}

void SafetyAgents::fallback_act(const Eigen::Ref<const MatrixXf>& obs_raw, bool stochastic, Rng& rng,
                                MatrixXf& u) {
  MatrixXf x;
  normalize(obs_raw, x);
  const MatrixXf& y = fallback_.forward(x, wf_);
  if (!stochastic) {
    u = y.topRows(A).array().tanh().matrix();
    return;
  }
  nn::TanhGaussian::Sample s;
  dist_.sample(y.topRows(A), y.bottomRows(A), rng, s);
  u = s.action;
}

void SafetyAgents::adversary_act(const Eigen::Ref<const MatrixXf>& obs_raw, const MatrixXf& u,
                                 bool stochastic, Rng& rng, MatrixXf& d) {
  MatrixXf x;
  normalize(obs_raw, x);
  MatrixXf xu(O + A, x.cols());
  xu.topRows(O) = x;
  xu.bottomRows(A) = u;
  const MatrixXf& y = adversary_.forward(xu, wa_);
  if (!stochastic) {
    d = y.topRows(D).array().tanh().matrix();
    return;
  }
  nn::TanhGaussian::Sample s;
  dist_.sample(y.topRows(D), y.bottomRows(D), rng, s);
  d = s.action;
}

RowVectorXf SafetyAgents::min_q(bool target, const MatrixXf& xud, std::vector<uint8_t>* first) {
  const nn::Mlp& a = target ? q1t_ : q1_;
  const nn::Mlp& b = target ? q2t_ : q2_;
  RowVectorXf q1 = a.forward(xud, w1_).row(0);
  RowVectorXf q2 = b.forward(xud, w2_).row(0);
  if (first) {
    first->resize(size_t(q1.size()));
    for (Eigen::Index j = 0; j < q1.size(); ++j) (*first)[size_t(j)] = q1[j] <= q2[j];
  }
  return q1.cwiseMin(q2);
}

RowVectorXf SafetyAgents::value(const Eigen::Ref<const MatrixXf>& obs_raw) {
  Rng unused(0);
  MatrixXf u, d;
  fallback_act(obs_raw, false, unused, u);
  adversary_act(obs_raw, u, false, unused, d);
  MatrixXf x;
  normalize(obs_raw, x);
  MatrixXf xud(O + A + D, x.cols());
  xud << x, u, d;
  return min_q(false, xud, nullptr);
}

namespace {

// The squared error sum of one part of a minibatch and its part of the
// gradient of the union's mean squared error (n_total samples), computed as
// nn::mse_loss computes both (so one part of all n gives mse_loss's bits).
double squared_error(const Eigen::Ref<const MatrixXf>& pred, const Eigen::Ref<const MatrixXf>& target,
                     double n_total, MatrixXf& grad) {
  const double sum = (pred - target).template cast<double>().squaredNorm();
  grad = (pred - target) * float(2.0 / n_total);
  return sum;
}

void append(std::vector<float>& out, const VectorXf& v) { out.insert(out.end(), v.data(), v.data() + v.size()); }

}  // namespace

SacStats SafetyAgents::update(const Transitions& t, double gamma, Rng& rng) {
  static const dist::ShardExchange local = dist::local_exchange();
  return update({Part{&t, &rng}}, t.obs.cols(), gamma, local);
}

SacStats SafetyAgents::update(const std::vector<Part>& parts, int64_t total, double gamma,
                             const dist::ShardExchange& exchange) {
  SacStats st;
  const double n_total = double(total);
  const float Bt = float(total);
  const float alpha_c = std::max(float(c_.alpha_floor), std::exp(log_alpha_c_[0]));
  const float alpha_d = std::max(float(c_.alpha_floor), std::exp(log_alpha_d_[0]));
  std::vector<MatrixXf> Xs(parts.size());

  // --- critics: each part's target and gradient; the sums in shard order
  std::vector<std::vector<double>> dmine(parts.size());
  std::vector<std::vector<float>> fmine(parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    const Transitions& t = *parts[p].batch;
    Rng& rng = *parts[p].rng;
    const Eigen::Index B = t.obs.cols();
    MatrixXf& X = Xs[p];
    MatrixXf Xn;
    normalize(t.obs, X);
    normalize(t.next_obs, Xn);
    // critic target (next actions from the current actors)
    RowVectorXf y(B);
    {
      const MatrixXf& yf = fallback_.forward(Xn, wf_);
      nn::TanhGaussian::Sample su;
      dist_.sample(yf.topRows(A), yf.bottomRows(A), rng, su);
      MatrixXf xu(O + A, B);
      xu << Xn, su.action;
      const MatrixXf& ya = adversary_.forward(xu, wa_);
      nn::TanhGaussian::Sample sd;
      dist_.sample(ya.topRows(D), ya.bottomRows(D), rng, sd);
      MatrixXf xud(O + A + D, B);
      xud << Xn, su.action, sd.action;
      RowVectorXf vq = min_q(true, xud, nullptr);
      for (Eigen::Index j = 0; j < B; ++j) {
        double v = vq[j] - alpha_c * su.log_prob[j] + alpha_d * sd.log_prob[j];
        y[j] = float(avoid_target(t.g_next[j], v, gamma, t.terminal[j] > 0.5f));
      }
    }
    MatrixXf xud(O + A + D, B);
    xud << X, t.u, t.d;
    MatrixXf g;
    // [squared error of q1, of q2] and [sum of q1's outputs, q1's gradient, q2's gradient].
    std::vector<float>& f = fmine[p];
    for (int k = 0; k < 2; ++k) {
      nn::Mlp& q = k ? q2_ : q1_;
      nn::Mlp::Workspace& ws = k ? w2_ : w1_;
      const MatrixXf& out = q.forward(xud, ws);
      dmine[p].push_back(squared_error(out, y, n_total, g));
      if (k == 0) f.push_back(out.sum());
      q.zero_grad();
      q.backward(ws, g);
      append(f, q.grads());
    }
  }
  {
    const std::vector<double> d = exchange.sum_doubles(dmine);
    const std::vector<float> f = exchange.sum_floats(fmine);
    const double sq1 = d[0], sq2 = d[1];
    const float qsum = f[0];
    const VectorXf g1 = Eigen::Map<const VectorXf>(f.data() + 1, q1_.num_params());
    const VectorXf g2 = Eigen::Map<const VectorXf>(f.data() + 1 + q1_.num_params(), q2_.num_params());
    st.critic_loss += 0.5 * float(sq1 / n_total);
    st.critic_loss += 0.5 * float(sq2 / n_total);
    st.q_mean = qsum / Bt;
    q1_opt_.step(q1_.params(), g1);
    q2_opt_.step(q2_.params(), g2);
  }

  // --- fallback (through the adversary's response), adversary and
  // temperatures, with the stepped critics: each part's gradients, then the
  // sums in shard order and the steps.
  for (auto& f : fmine) f.clear();
  for (size_t p = 0; p < parts.size(); ++p) {
    Rng& rng = *parts[p].rng;
    const MatrixXf& X = Xs[p];
    const Eigen::Index B = X.cols();
    // [the fallback's gradient, the adversary's, then six sums].
    std::vector<float>& w = fmine[p];
    float v[6];
    const MatrixXf& yf = fallback_.forward(X, wf_);
    nn::TanhGaussian::Sample su;
    dist_.sample(yf.topRows(A), yf.bottomRows(A), rng, su);
    MatrixXf xu(O + A, B);
    xu << X, su.action;
    const MatrixXf ya = adversary_.forward(xu, wa_);
    MatrixXf d_det = ya.topRows(D).array().tanh().matrix();
    // minQ at the deterministic response, and its input gradient.
    MatrixXf xud(O + A + D, B);
    xud << X, su.action, d_det;
    std::vector<uint8_t> first;
    RowVectorXf q = min_q(false, xud, &first);
    MatrixXf ones = MatrixXf::Constant(1, B, 1.f / Bt), g1, g2;
    q1_.backward_into(w1_, ones, nullptr, &g1);
    q2_.backward_into(w2_, ones, nullptr, &g2);
    MatrixXf gq(O + A + D, B);  // d(mean minQ)/d[x; u; d]
    for (Eigen::Index j = 0; j < B; ++j) gq.col(j) = first[size_t(j)] ? g1.col(j) : g2.col(j);
    // Through d = tanh(m(x, u)).
    MatrixXf dm = MatrixXf::Zero(2 * D, B);
    dm.topRows(D) = gq.bottomRows(D).array() * (1.f - d_det.array().square());
    MatrixXf gadv;
    adversary_.backward_into(wa_, dm, nullptr, &gadv);
    MatrixXf dL_du = -(gq.middleRows(O, A) + gadv.bottomRows(A));
    RowVectorXf dL_dlogp = RowVectorXf::Constant(B, alpha_c / Bt);
    MatrixXf dmean = MatrixXf::Zero(A, B), dls = MatrixXf::Zero(A, B);
    dist_.backward(yf.bottomRows(A), su, dL_du, dL_dlogp, dmean, dls);
    MatrixXf dy(2 * A, B);
    dy << dmean, dls;
    fallback_.zero_grad();
    fallback_.backward(wf_, dy);
    append(w, fallback_.grads());
    v[0] = (alpha_c * su.log_prob.array()).sum();
    v[1] = q.sum();

    // Adversary: a reparameterized response to the (held) fallback sample.
    nn::TanhGaussian::Sample sd;
    dist_.sample(ya.topRows(D), ya.bottomRows(D), rng, sd);
    xud << X, su.action, sd.action;
    RowVectorXf qd = min_q(false, xud, &first);
    q1_.backward_into(w1_, ones, nullptr, &g1);
    q2_.backward_into(w2_, ones, nullptr, &g2);
    MatrixXf dL_dd(D, B);
    for (Eigen::Index j = 0; j < B; ++j)
      dL_dd.col(j) = (first[size_t(j)] ? g1 : g2).col(j).bottomRows(D);
    RowVectorXf dL_dlogpd = RowVectorXf::Constant(B, alpha_d / Bt);
    MatrixXf dmd = MatrixXf::Zero(D, B), dlsd = MatrixXf::Zero(D, B);
    dist_.backward(ya.bottomRows(D), sd, dL_dd, dL_dlogpd, dmd, dlsd);
    MatrixXf dya(2 * D, B);
    dya << dmd, dlsd;
    adversary_.forward(xu, wa_);  // the workspace still holds this input; refreshed for clarity
    adversary_.zero_grad();
    adversary_.backward(wa_, dya);
    append(w, adversary_.grads());
    v[2] = (alpha_d * sd.log_prob.array()).sum();
    v[3] = qd.sum();
    // Temperatures: loss = -log(alpha) (log pi + target).
    v[4] = (su.log_prob.array() - float(A)).sum();
    v[5] = (sd.log_prob.array() - float(D)).sum();
    w.insert(w.end(), v, v + 6);
  }
  {
    const std::vector<float> f = exchange.sum_floats(fmine);
    const Eigen::Index Pf = fallback_.num_params(), Pa = adversary_.num_params();
    const VectorXf gf = Eigen::Map<const VectorXf>(f.data(), Pf);
    const VectorXf ga = Eigen::Map<const VectorXf>(f.data() + Pf, Pa);
    const float* s = f.data() + Pf + Pa;  // alpha_c logp, q, alpha_d logpd, qd, logp - A, logpd - D
    fb_opt_.step(fallback_.params(), gf);
    st.fallback_loss = double(s[0] / Bt - s[1] / Bt);
    adv_opt_.step(adversary_.params(), ga);
    st.adversary_loss = double(s[2] / Bt + s[3] / Bt);
    VectorXf gac(1), gad(1);
    gac[0] = -(s[4] / Bt);
    gad[0] = -(s[5] / Bt);
    ac_opt_.step(log_alpha_c_, gac);
    ad_opt_.step(log_alpha_d_, gad);
    const float floor = float(std::log(std::max(1e-12, c_.alpha_floor)));
    log_alpha_c_[0] = std::max(log_alpha_c_[0], floor);
    log_alpha_d_[0] = std::max(log_alpha_d_[0], floor);
  }
  ++updates_;
  if (updates_ % c_.target_every == 0) {
    const float tau = float(c_.tau);
    q1t_.params() = (1 - tau) * q1t_.params() + tau * q1_.params();
    q2t_.params() = (1 - tau) * q2t_.params() + tau * q2_.params();
  }
  st.alpha_c = std::exp(log_alpha_c_[0]);
  st.alpha_d = std::exp(log_alpha_d_[0]);
  return st;
}

std::shared_ptr<filter::SafetyNetworks> SafetyAgents::export_networks(const filter::FilterMeta& meta) const {
  auto n = std::make_shared<filter::SafetyNetworks>();
  n->meta = meta;
  n->critic1 = q1_;
  n->critic2 = q2_;
  n->fallback = fallback_;
  n->adversary = adversary_;
  n->norm = norm_;
  n->norm.set_frozen(true);
  return n;
}

void SafetyAgents::save(nn::Checkpoint& ck, const std::string& p) const {
  nn::save_mlp(ck, p + "/q1", q1_);
  nn::save_mlp(ck, p + "/q2", q2_);
  nn::save_mlp(ck, p + "/q1t", q1t_);
  nn::save_mlp(ck, p + "/q2t", q2t_);
  nn::save_mlp(ck, p + "/fallback", fallback_);
  nn::save_mlp(ck, p + "/adversary", adversary_);
  nn::save_normalizer(ck, p + "/obs_norm", norm_);
  nn::save_adam(ck, p + "/q1_opt", q1_opt_);
  nn::save_adam(ck, p + "/q2_opt", q2_opt_);
  nn::save_adam(ck, p + "/fb_opt", fb_opt_);
  nn::save_adam(ck, p + "/adv_opt", adv_opt_);
  nn::save_adam(ck, p + "/ac_opt", ac_opt_);
  nn::save_adam(ck, p + "/ad_opt", ad_opt_);
  ck.put_f32(p + "/log_alpha", std::vector<float>{log_alpha_c_[0], log_alpha_d_[0]});
  ck.put_i64(p + "/updates", std::vector<int64_t>{updates_});
}

void SafetyAgents::load(const nn::Checkpoint& ck, const std::string& p) {
  nn::load_mlp(ck, p + "/q1", q1_);
  nn::load_mlp(ck, p + "/q2", q2_);
  nn::load_mlp(ck, p + "/q1t", q1t_);
  nn::load_mlp(ck, p + "/q2t", q2t_);
  nn::load_mlp(ck, p + "/fallback", fallback_);
  nn::load_mlp(ck, p + "/adversary", adversary_);
  nn::load_normalizer(ck, p + "/obs_norm", norm_);
  nn::load_adam(ck, p + "/q1_opt", q1_opt_, true);
  nn::load_adam(ck, p + "/q2_opt", q2_opt_, true);
  nn::load_adam(ck, p + "/fb_opt", fb_opt_, true);
  nn::load_adam(ck, p + "/adv_opt", adv_opt_, true);
  nn::load_adam(ck, p + "/ac_opt", ac_opt_, true);
  nn::load_adam(ck, p + "/ad_opt", ad_opt_, true);
  auto la = ck.f32(p + "/log_alpha");
  log_alpha_c_[0] = la.at(0);
  log_alpha_d_[0] = la.at(1);
  updates_ = ck.i64(p + "/updates").at(0);
}

}  // namespace s2c::synthesis
