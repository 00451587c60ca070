#include "backend/filter/learned.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <vector>

#include "backend/base/error.h"

namespace s2c::filter {
namespace {

class NetScratch final : public Scratch {
 public:
  explicit NetScratch(const SafetyNetworks& n)
      : rv(n), u(n.meta.act_dim), g(n.meta.act_dim), feasible(n.meta.act_dim), safe(n.meta.act_dim),
        mid(n.meta.act_dim) {}
  RobustValue rv;
  std::vector<float> u, g, feasible, safe, mid;
};

float distance(const float* a, const float* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += double(a[i] - b[i]) * (a[i] - b[i]);
  return float(std::sqrt(s));
}

class LearnedFilter : public SafetyFilter {
 public:
  LearnedFilter(const FilterParams& p, std::shared_ptr<const SafetyNetworks> n)
      : p_(p), n_(std::move(n)), O(n_->meta.obs_dim), A(n_->meta.act_dim) {}
  int obs_dim() const override { return O; }
  int action_dim() const override { return A; }
  std::unique_ptr<Scratch> make_scratch() const override {
    return std::make_unique<NetScratch>(*n_);
  }

 protected:
  // Q^ at the proposal and V into d; false (nothing evaluated) for NaN or
  // out-of-range input, which goes to the fallback.
  bool evaluate(NetScratch& s, const float* obs, const float* proposed, Decision& d) const {
    if (!valid_input(obs, O, proposed, A)) return false;
    s.rv.set_obs(obs);
    d.q_hat = s.rv.q_hat(proposed);
    d.value = s.rv.value(s.safe.data());
    return true;
  }
  // Fallback, also for invalid input (the fallback action itself is checked).
  Decision fallback(NetScratch& s, const float* proposed, float* executed, const float* obs,
                    Decision d) const {
    bool ok_obs = true;
    for (int i = 0; i < O; ++i) ok_obs &= std::isfinite(obs[i]);
    if (ok_obs) {
      s.rv.set_obs(obs);
      s.rv.fallback_action(executed);
    }
    for (int i = 0; i < A; ++i)
      if (!ok_obs || !std::isfinite(executed[i])) executed[i] = 0.f;
    d.mode = Mode::Fallback;
    double c2 = 0;
    for (int i = 0; i < A; ++i) {
      float pi = std::isfinite(proposed[i]) ? std::clamp(proposed[i], -1.f, 1.f) : 0.f;
      c2 += double(executed[i] - pi) * (executed[i] - pi);
    }
    d.correction = float(std::sqrt(c2));
    return d;
  }
  FilterParams p_;
  std::shared_ptr<const SafetyNetworks> n_;
  int O, A;
};

class ValueShield final : public LearnedFilter {
 public:
  using LearnedFilter::LearnedFilter;
  std::string kind() const override { return "shield"; }
  Decision apply(const float* obs, const float* proposed, float* executed, Scratch* scratch,
                 StreamState*) const override {
    auto& s = static_cast<NetScratch&>(*scratch);
    Decision d;
    if (!evaluate(s, obs, proposed, d)) return fallback(s, proposed, executed, obs, d);
    d.threshold = float(p_.epsilon);
    if (d.q_hat > p_.epsilon) {
      std::copy(proposed, proposed + A, executed);
      return d;
    }
    return fallback(s, proposed, executed, obs, d);
  }
};

class LatchState final : public StreamState {
 public:
  void reset() override {
    history.clear();
    latched = false;
  }
  std::deque<float> history;
  bool latched = false;
};

class LatchedShield final : public LearnedFilter {
 public:
  using LearnedFilter::LearnedFilter;
  std::string kind() const override { return "latched"; }
  std::unique_ptr<StreamState> make_state() const override { return std::make_unique<LatchState>(); }
  Decision apply(const float* obs, const float* proposed, float* executed, Scratch* scratch,
                 StreamState* state) const override {
    auto& s = static_cast<NetScratch&>(*scratch);
    auto& st = static_cast<LatchState&>(*state);
    Decision d;
    if (!evaluate(s, obs, proposed, d)) {
      st.latched = true;
      return fallback(s, proposed, executed, obs, d);
    }
    d.threshold = float(p_.epsilon);
    st.history.push_back(d.value);
    while (int(st.history.size()) > p_.latch_window) st.history.pop_front();
    std::vector<float> h(st.history.begin(), st.history.end());
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    float median = h[h.size() / 2];
    float speed = std::hypot(obs[0], obs[1]);
    if (!st.latched) {
      if (median <= p_.epsilon || d.value <= p_.epsilon - p_.latch_margin) st.latched = true;
    } else if (median > p_.epsilon + p_.latch_margin && speed < p_.release_speed) {
      st.latched = false;
    }
    if (!st.latched) {
      std::copy(proposed, proposed + A, executed);
      return d;
    }
    return fallback(s, proposed, executed, obs, d);
  }
};

class QcbfFilter final : public LearnedFilter {
 public:
  using LearnedFilter::LearnedFilter;
  std::string kind() const override { return "qcbf"; }
  Decision apply(const float* obs, const float* proposed, float* executed, Scratch* scratch,
                 StreamState*) const override {
    auto& s = static_cast<NetScratch&>(*scratch);
    Decision d;
    if (!evaluate(s, obs, proposed, d)) return fallback(s, proposed, executed, obs, d);
    // tau = kappa V, raised to a robustness margin epsilon when given (a learned
    // critic is least reliable near its zero level).
    const float tau = std::max(float(p_.kappa) * d.value, float(p_.epsilon));
    d.threshold = tau;
    // 1. Certified as proposed.
    if (d.q_hat >= tau) {
      std::copy(proposed, proposed + A, executed);
      return d;
    }
    // 2. Nothing certified here (V < tau: V < 0, or V below the margin): fallback.
    if (d.value < tau) return fallback(s, proposed, executed, obs, d);
    // 3. Gradient ascent on Q^ from the proposal.
    std::copy(proposed, proposed + A, s.u.begin());
    bool found = false;
    for (int k = 0; k < p_.steps; ++k) {
      float q = s.rv.q_hat_grad(s.u.data(), s.g.data());
      if (q >= tau) {
        found = true;
        break;
      }
      ++d.iterations;
      double gn = 0;
      for (float x : s.g) gn += double(x) * x;
      gn = std::sqrt(gn);
      if (!(gn >= 1e-8)) break;
      for (int i = 0; i < A; ++i)
        s.u[i] = std::clamp(float(s.u[i] + p_.eta * s.g[i] / gn), -1.f, 1.f);
    }
    if (!found && s.rv.q_hat(s.u.data()) >= tau) found = true;
    if (!found) return fallback(s, proposed, executed, obs, d);
    // 4. Bisect between the proposal (infeasible) and u_f (feasible).
    s.feasible = s.u;
    float lo = 0.f, hi = 1.f;  // fraction of the way from u_task to u_f
    for (int k = 0; k < p_.bisections; ++k) {
      ++d.iterations;
      float t = 0.5f * (lo + hi);
      for (int i = 0; i < A; ++i) s.mid[i] = proposed[i] + t * (s.u[i] - proposed[i]);
      if (s.rv.q_hat(s.mid.data()) >= tau) {
        hi = t;
        s.feasible = s.mid;
      } else {
        lo = t;
      }
    }
    std::copy(s.feasible.begin(), s.feasible.end(), executed);
    d.mode = Mode::Projected;
    d.correction = distance(executed, proposed, A);
    return d;
  }
};

}  // namespace

std::unique_ptr<SafetyFilter> make_learned_filter(const FilterParams& p,
                                                  std::shared_ptr<const SafetyNetworks> nets) {
  if (!nets) throw InputError("filter." + p.kind + ": needs a trained filter (--filter DIR)");
  if (p.kind == "shield") return std::make_unique<ValueShield>(p, nets);
  if (p.kind == "latched") return std::make_unique<LatchedShield>(p, nets);
  if (p.kind == "qcbf") return std::make_unique<QcbfFilter>(p, nets);
  throw InputError("filter.kind = '" + p.kind + "': not a learned filter");
}

std::unique_ptr<SafetyFilter> make_filter(const FilterParams& p,
                                          std::shared_ptr<const SafetyNetworks> nets, int obs_dim,
                                          int act_dim) {
  if (p.kind == "identity") return std::make_unique<IdentityFilter>(obs_dim, act_dim);
  return make_learned_filter(p, std::move(nets));
}

std::unique_ptr<SafetyFilter> load_filter(const std::string& dir, const FilterParams& p,
                                          const FilterMeta& want) {
  auto nets = SafetyNetworks::load(dir);
  nets->check_compatible(want, dir);
  return make_learned_filter(p, nets);
}

}  // namespace s2c::filter
