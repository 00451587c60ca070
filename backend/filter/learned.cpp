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
      : rv(n), batch(n), u(n.meta.act_dim), g(n.meta.act_dim), feasible(n.meta.act_dim),
        safe(n.meta.act_dim), mid(n.meta.act_dim) {}
  RobustValue rv;
  RobustValueBatch batch;
  std::vector<float> u, g, feasible, safe, mid;
  // apply_batch: the rows with valid input, gathered, and their evaluations.
  std::vector<int> rows;
  std::vector<float> bobs, bprop, bsafe, bval, bq;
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
    d.value = s.rv.value(s.safe.data());
    d.q_hat = s.rv.q_hat(proposed);  // last, so that s.rv.last_grad() is its gradient
    return true;
  }
  // The rows of a batch with valid input are evaluated together (s.rows,
  // s.bsafe, s.bval, s.bq); the others get the fallback in out[] at once.
  void evaluate_batch(NetScratch& s, int n, const float* obs, const float* proposed,
                      float* executed, Decision* out) const {
    s.rows.clear();
    for (int i = 0; i < n; ++i) {
      const float* o = obs + size_t(i) * O;
      const float* u = proposed + size_t(i) * A;
      if (valid_input(o, O, u, A)) s.rows.push_back(i);
      else out[i] = fallback(s, u, executed + size_t(i) * A, o, Decision{});
    }
    const int m = int(s.rows.size());
    s.bsafe.resize(size_t(m) * A);
    s.bval.resize(size_t(m));
    s.bq.resize(size_t(m));
    if (m == 0) return;
    const float* bo = obs;
    const float* bp = proposed;
    if (m < n) {
      s.bobs.resize(size_t(m) * O);
      s.bprop.resize(size_t(m) * A);
      for (int j = 0; j < m; ++j) {
        const size_t i = size_t(s.rows[size_t(j)]);
        std::copy(obs + i * O, obs + (i + 1) * O, s.bobs.begin() + long(j) * O);
        std::copy(proposed + i * A, proposed + (i + 1) * A, s.bprop.begin() + long(j) * A);
      }
      bo = s.bobs.data();
      bp = s.bprop.data();
    }
    s.batch.evaluate(m, bo, bp, s.bsafe.data(), s.bval.data(), s.bq.data());
  }
  // apply_batch of a stateless learned filter: Q^(u_task) and V of the valid
  // rows as matrix products (evaluate_batch), then decide(obs, proposed,
  // executed, safe, d) row by row.
  template <class Decide>
  void decide_rows(NetScratch& s, int n, const float* obs, const float* proposed, float* executed,
                   Decision* out, Decide&& decide) const {
    evaluate_batch(s, n, obs, proposed, executed, out);
    for (size_t j = 0; j < s.rows.size(); ++j) {
      const size_t i = size_t(s.rows[j]);
      Decision d;
      d.q_hat = s.bq[j];
      d.value = s.bval[j];
      out[i] = decide(obs + i * O, proposed + i * A, executed + i * A, s.bsafe.data() + j * A, d);
    }
  }
  // The fallback with pi_safe(x) already evaluated (a non-finite one becomes 0).
  Decision fallback_known(const float* safe, const float* proposed, float* executed,
                          Decision d) const {
    double c2 = 0;
    for (int i = 0; i < A; ++i) {
      executed[i] = std::isfinite(safe[i]) ? safe[i] : 0.f;
      float pi = std::isfinite(proposed[i]) ? std::clamp(proposed[i], -1.f, 1.f) : 0.f;
      c2 += double(executed[i] - pi) * (executed[i] - pi);
    }
    d.mode = Mode::Fallback;
    d.correction = float(std::sqrt(c2));
    return d;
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
    return decide(proposed, executed, s.safe.data(), d);
  }
  void apply_batch(int n, const float* obs, const float* proposed, float* executed, Decision* out,
                   Scratch* scratch, StreamState* const*) const override {
    decide_rows(static_cast<NetScratch&>(*scratch), n, obs, proposed, executed, out,
                [this](const float*, const float* u, float* x, const float* safe, Decision d) {
                  return decide(u, x, safe, d);
                });
  }

 private:
  Decision decide(const float* proposed, float* executed, const float* safe, Decision d) const {
    d.threshold = float(p_.epsilon);
    if (d.q_hat > p_.epsilon) {
      std::copy(proposed, proposed + A, executed);
      return d;
    }
    return fallback_known(safe, proposed, executed, d);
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
    return decide(s, obs, proposed, executed, s.safe.data(), d, true);
  }
  void apply_batch(int n, const float* obs, const float* proposed, float* executed, Decision* out,
                   Scratch* scratch, StreamState* const*) const override {
    auto& s = static_cast<NetScratch&>(*scratch);
    decide_rows(s, n, obs, proposed, executed, out,
                [this, &s](const float* o, const float* u, float* x, const float* safe, Decision d) {
                  return decide(s, o, u, x, safe, d, false);
                });
  }

 private:
  // Cases 1-5 after Q^(u_task) and V are known (d.q_hat, d.value; safe =
  // pi_safe(x)). `evaluated`: s.rv's last evaluation is Q^(x, u_task) (the
  // single-sample path); otherwise s.rv is set up here for the search.
  Decision decide(NetScratch& s, const float* obs, const float* proposed, float* executed,
                  const float* safe, Decision d, bool evaluated) const {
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
    if (d.value < tau) return fallback_known(safe, proposed, executed, d);
    if (!evaluated) {
      // The batch's matrix products round differently: the search starts from
      // the single-sample value, which decides again if it certifies u_task.
      s.rv.set_obs(obs);
      d.q_hat = s.rv.q_hat(proposed);
      if (d.q_hat >= tau) {
        std::copy(proposed, proposed + A, executed);
        return d;
      }
    }
    s.rv.last_grad(s.g.data());
    const bool found = p_.search == "ascent" ? ascent(s, proposed, tau, d)
                                             : newton(s, proposed, tau, d);
    if (!found) return fallback_known(safe, proposed, executed, d);
    std::copy(s.feasible.begin(), s.feasible.end(), executed);
    d.mode = Mode::Projected;
    d.correction = distance(executed, proposed, A);
    return d;
  }

  // The reference cascade (steps 3-4): N normalized gradient steps from the
  // proposal, then M bisections on [u_task, u_f]. s.g holds dQ^/du at u_task.
  bool ascent(NetScratch& s, const float* proposed, float tau, Decision& d) const {
    std::copy(proposed, proposed + A, s.u.begin());
    bool found = false;
    for (int k = 0; k < p_.steps; ++k) {
      if (k > 0) {
        if (s.rv.q_hat(s.u.data()) >= tau) {
          found = true;
          break;
        }
        s.rv.last_grad(s.g.data());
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
    if (!found) return false;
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
    return true;
  }

  // Constraint (Gauss-Newton) steps: the smallest step onto the linearized
  // constraint Q^(u) + g.du = tau (aimed 2 % of the initial gap past it, at
  // most `trust` long), repeated until Q^(u) >= tau (at most N steps); then
  // `refine` regula-falsi (Illinois) steps on [u_task, u_f] toward the
  // proposal, keeping the feasible end. The first step is the closed-form
  // projection onto the tangent half-space (the CBF-QP solution), so a
  // nearly linear Q^ is projected in one or two network evaluations where the
  // ascent needs one per eta of distance. s.g holds dQ^/du at u_task.
  bool newton(NetScratch& s, const float* proposed, float tau, Decision& d) const {
    std::copy(proposed, proposed + A, s.u.begin());
    const float q0 = d.q_hat;
    float q = q0;
    bool found = false;
    for (int k = 0; k < p_.steps; ++k) {
      if (k > 0) {
        q = s.rv.q_hat(s.u.data());
        if (q >= tau) {
          found = true;
          break;
        }
        s.rv.last_grad(s.g.data());
      }
      ++d.iterations;
      double gn2 = 0;
      for (float x : s.g) gn2 += double(x) * x;
      if (!(gn2 >= 1e-16)) break;
      const double gap = double(tau - q) + 0.02 * double(tau - q0);
      double scale = gap / gn2;
      const double len = scale * std::sqrt(gn2);
      if (len > p_.trust) scale *= p_.trust / len;
      for (int i = 0; i < A; ++i) s.u[i] = std::clamp(float(s.u[i] + scale * s.g[i]), -1.f, 1.f);
    }
    if (!found) {
      q = s.rv.q_hat(s.u.data());
      found = q >= tau;
    }
    if (!found) return false;
    s.feasible = s.u;
    // f(t) = Q^(u_task + t (u_f - u_task)) - tau: f(0) < 0 <= f(1).
    double ta = 0, fa = double(q0 - tau), tb = 1, fb = double(q - tau);
    int side = 0;  // which end the last step replaced (Illinois: halve the stale one)
    for (int k = 0; k < p_.refine && fb > 0; ++k) {
      ++d.iterations;
      double t = ta - fa * (tb - ta) / (fb - fa);
      const double w = tb - ta;
      t = std::clamp(t, ta + 0.02 * w, tb - 0.02 * w);
      for (int i = 0; i < A; ++i) s.mid[i] = float(proposed[i] + t * (s.u[i] - proposed[i]));
      const double f = double(s.rv.q_hat(s.mid.data()) - tau);
      if (f >= 0) {
        tb = t;
        fb = f;
        s.feasible = s.mid;
        if (side == 1) fa *= 0.5;
        side = 1;
      } else {
        ta = t;
        fa = f;
        if (side == -1) fb *= 0.5;
        side = -1;
      }
    }
    return true;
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
