// `s2c bench filter`: microseconds per SafetyFilter::apply of the Q-CBF
// filter (backend/filter) at the paper's sizes, one core, default parameters
// (kappa 0.9, eta 0.2, N = 25 gradient steps, M = 12 bisections):
//   go2, planar opponent:  obs 64, act 12, opp 3
//   go2, go2 opponent:     obs 64, act 12, opp 12
//     critic 3 x 256 ELU, fallback and adversary 3 x 512 ELU
//   planar:                obs 22, act 3, opp 3, critic 2 x 128, actors 3 x 64
// Random orthogonal weights. For each size three inputs, checked before
// timing (the benchmark fails if a case does not take the intended branch):
//   pass        the proposal is certified (Q^(u) >= kappa V): two Q^ and one
//               fallback forward
//   project_k1  projected after the fewest gradient steps the construction
//               allows (normally 1), then M bisections
//   project_max projected after as many gradient steps as the construction
//               allows (normally all N: certified only at the final check),
//               then M bisections: the most a projection costs
// Construction (the networks' costs are unchanged by it): a random
// observation and proposal; the gradient-ascent path the filter will follow
// from the proposal is computed in advance; the fallback's mean head is set
// to a constant action with a high robust value (found by a longer ascent);
// and both critics' output biases are shifted by the same amount so that the
// threshold kappa V is crossed exactly at the intended step of the path.
// Reference in the same run: one critic forward + input gradient, and one
// Q^ gradient step (RobustValue::q_hat_grad). Goal: a projection under 50 us
// at go2 sizes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "app/bench.h"
#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"
#include "backend/filter/filter.h"
#include "backend/filter/learned.h"
#include "backend/filter/networks.h"

namespace s2c::app {

namespace {

struct FilterSize {
  std::string name;
  int obs, act, opp;
  std::vector<int> critic, actor;
};

std::vector<FilterSize> sizes() {
  return {
      {"go2_opp3", 64, 12, 3, {256, 256, 256}, {512, 512, 512}},
      {"go2_opp12", 64, 12, 12, {256, 256, 256}, {512, 512, 512}},
      {"planar", 22, 3, 3, {128, 128}, {64, 64, 64}},
  };
}

bool is_go2(const FilterSize& s) { return s.name.rfind("go2", 0) == 0; }

struct FilterCase {
  std::string name;  // "pass", "project_k1", "project_max"
  filter::Mode expect = filter::Mode::Pass;
  std::shared_ptr<const filter::SafetyNetworks> nets;
  std::vector<float> obs, proposed;
  int iterations = 0;    // Decision::iterations of the checked run
  int grad_steps = 0;    // gradient steps of the construction (projections)
  std::string problem;   // non-empty: the construction failed (why)
};

// Both searches on the same random states (critic calibrated so that all
// three modes occur), timed decision by decision on this thread.
struct Agreement {
  int states = 0, same_mode = 0, projected_both = 0, uncertified = 0;
  int modes[2][3] = {};                  // [ascent, newton][pass, projected, fallback]
  double mean_diff = 0, max_diff = 0;    // max |u_newton - u_ascent| per projected state
  double mean_corr[2] = {0, 0};          // mean correction over projected_both
  double p50[2] = {0, 0}, p99[2] = {0, 0}, max[2] = {0, 0};  // us per decision (all states)
  double p99_projected[2] = {0, 0};      // us per decision over the projected ones
  double single_us = 0, batch_us = 0;    // newton: apply() loop vs apply_batch(32), us per decision
};

struct SizeFixture {
  FilterSize size;
  std::shared_ptr<filter::SafetyNetworks> base;  // random weights, unmodified
  std::vector<FilterCase> cases;
  Agreement agree;
};

filter::FilterParams default_params() { return filter::FilterParams{}; }  // qcbf, newton, N 25
filter::FilterParams search_params(const std::string& search) {
  filter::FilterParams p;
  p.search = search;
  return p;
}
const char* const kSearches[] = {"ascent", "newton"};  // today's reference cascade, the new search

std::shared_ptr<filter::SafetyNetworks> random_networks(const FilterSize& s, uint64_t seed) {
  using nn::Activation;
  auto n = std::make_shared<filter::SafetyNetworks>();
  n->meta.robot = is_go2(s) ? "go2" : "planar";
  n->meta.opponent = s.opp == 12 ? "go2" : "planar";
  n->meta.variant = "symmetric";
  n->meta.obs_dim = s.obs;
  n->meta.act_dim = s.act;
  n->meta.opp_dim = s.opp;
  n->critic1 = nn::Mlp(nn::MlpSpec::make(s.obs + s.act + s.opp, s.critic, 1, Activation::elu));
  n->critic2 = nn::Mlp(nn::MlpSpec::make(s.obs + s.act + s.opp, s.critic, 1, Activation::elu));
  n->fallback = nn::Mlp(nn::MlpSpec::make(s.obs, s.actor, 2 * s.act, Activation::elu));
  n->adversary = nn::Mlp(nn::MlpSpec::make(s.obs + s.act, s.actor, 2 * s.opp, Activation::elu));
  Rng rng(seed);
  for (nn::Mlp* m : {&n->critic1, &n->critic2, &n->fallback, &n->adversary}) m->init_orthogonal(rng, 1.0, 1.0);
  n->norm = nn::RunningNormalizer(s.obs);  // mean 0, variance 1
  n->norm.set_frozen(true);
  n->validate("bench filter");
  return n;
}

// One gradient step of the Q-CBF ascent, with the filter's own arithmetic.
bool ascent_step(std::vector<float>& u, const std::vector<float>& g, double eta) {
  double gn = 0;
  for (float x : g) gn += double(x) * x;
  gn = std::sqrt(gn);
  if (!(gn >= 1e-8)) return false;
  for (size_t i = 0; i < u.size(); ++i) u[i] = std::clamp(float(u[i] + eta * g[i] / gn), -1.f, 1.f);
  return true;
}

SizeFixture make_size_fixture(const FilterSize& s, uint64_t seed) {
  SizeFixture f;
  f.size = s;
  f.base = random_networks(s, seed);
  const filter::FilterParams p = search_params("ascent");  // the path is the cascade's
  const int A = s.act, N = p.steps;
  Rng rng(derive_seed(seed, 0x0B5));
  std::vector<float> obs(static_cast<size_t>(s.obs)), proposal(static_cast<size_t>(A)), g(static_cast<size_t>(A));
  for (float& x : obs) x = float(rng.normal());
  for (float& x : proposal) x = float(rng.uniform(-1.0, 1.0));

  // The ascent path from the proposal (robust values c[k] with the critics'
  // bias unshifted; the path itself does not depend on that bias).
  filter::RobustValue rv(*f.base);
  rv.set_obs(obs.data());
  std::vector<float> u = proposal;
  std::vector<float> c;
  bool stalled = false;
  for (int k = 0; k < N && !stalled; ++k) {
    c.push_back(rv.q_hat_grad(u.data(), g.data()));
    stalled = !ascent_step(u, g, p.eta);
  }
  if (!stalled) c.push_back(rv.q_hat(u.data()));  // the filter's final check after N steps
  // A high-value action for the fallback: keep climbing from the path's end.
  std::vector<float> best = u;
  float best_c = rv.q_hat(u.data());
  for (int k = 0; k < 400; ++k) {
    float q = rv.q_hat_grad(u.data(), g.data());
    if (q > best_c) {
      best_c = q;
      best = u;
    }
    if (!ascent_step(u, g, p.eta)) break;
  }
  // Fallback mean head := atanh(best) (its output layer still costs the same).
  auto nets = std::make_shared<filter::SafetyNetworks>(*f.base);
  const int L = nets->fallback.layers() - 1;
  for (int i = 0; i < A; ++i) {
    nets->fallback.weight(L).row(i).setZero();
    nets->fallback.bias(L)[i] = std::atanh(std::clamp(best[size_t(i)], -0.999f, 0.999f));
  }
  std::vector<float> u_safe(static_cast<size_t>(A));
  float c_safe = 0;
  {
    filter::RobustValue rv2(*nets);
    rv2.set_obs(obs.data());
    c_safe = rv2.value(u_safe.data());
  }

  auto filt_check = [&](FilterCase& fc) {
    auto filt = filter::make_filter(p, fc.nets, s.obs, A);
    auto scratch = filt->make_scratch();
    auto state = filt->make_state();
    std::vector<float> out(static_cast<size_t>(A));
    const filter::Decision d = filt->apply(fc.obs.data(), fc.proposed.data(), out.data(), scratch.get(), state.get());
    fc.iterations = d.iterations;
    if (d.mode != fc.expect)
      fc.problem = std::string("took '") + filter::mode_name(d.mode) + "', not '" + filter::mode_name(fc.expect) + "'";
  };
  // Shift both critics' output bias by b so that the threshold kappa V falls
  // between the path's running maximum before step K and c[K]:
  //   Q^ = c + b,  V = c_safe + b,  c[K] + b >= kappa V  <=>  b >= (kappa c_safe - c[K]) / (1 - kappa).
  const double kappa = p.kappa;
  auto make_projection = [&](const std::string& name, int target) {
    FilterCase fc;
    fc.name = name;
    fc.expect = filter::Mode::Projected;
    fc.obs = obs;
    fc.proposed = proposal;
    const int last = int(c.size()) - 1;
    int K = -1;
    double m = 0;
    auto try_k = [&](int k) {
      const double before = *std::max_element(c.begin(), c.begin() + k);
      const double mid = 0.5 * (double(c[size_t(k)]) + before);
      if (double(c[size_t(k)]) - before > 1e-4 * (1 + std::abs(mid)) && c_safe > mid) {
        K = k;
        m = mid;
        return true;
      }
      return false;
    };
    if (target >= last) {
      for (int k = last; k >= 1 && !try_k(k); --k) {}
    } else {
      for (int k = std::max(1, target); k <= last && !try_k(k); ++k) {}
    }
    if (K < 0) {
      fc.problem = "no step of the ascent path crosses a usable threshold";
      return fc;
    }
    fc.grad_steps = K;
    const double b = (kappa * c_safe - m) / (1 - kappa);
    auto shifted = std::make_shared<filter::SafetyNetworks>(*nets);
    for (nn::Mlp* q : {&shifted->critic1, &shifted->critic2}) q->bias(q->layers() - 1)[0] += float(b);
    fc.nets = shifted;
    filt_check(fc);
    return fc;
  };
  FilterCase k1 = make_projection("project_k1", 1);
  FilterCase kmax = make_projection("project_max", N);
  // Pass: the same networks as project_max, proposing the fallback's action
  // (Q^(u_safe) = V >= kappa V since V > 0).
  FilterCase pass;
  pass.name = "pass";
  pass.expect = filter::Mode::Pass;
  pass.obs = obs;
  pass.proposed = u_safe;
  pass.nets = kmax.nets ? kmax.nets : k1.nets;
  if (pass.nets)
    filt_check(pass);
  else
    pass.problem = "no networks (the projection constructions failed)";
  f.cases = {pass, k1, kmax};
  return f;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size())));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

Agreement measure_agreement(const SizeFixture& f, int states, uint64_t seed) {
  using clock = std::chrono::steady_clock;
  const FilterSize& s = f.size;
  Agreement ag;
  ag.states = states;
  Rng rng(seed);
  std::vector<float> obs(size_t(states) * s.obs), prop(size_t(states) * s.act);
  for (float& x : obs) x = float(rng.normal());
  for (float& x : prop) x = float(rng.uniform(-1.0, 1.0));
  // Calibrate: shift both critics so that a third of the states have V < 0.
  auto nets = std::make_shared<filter::SafetyNetworks>(*f.base);
  {
    filter::RobustValue rv(*nets);
    std::vector<float> v, u(size_t(s.act));
    for (int i = 0; i < std::min(states, 600); ++i) {
      rv.set_obs(obs.data() + size_t(i) * s.obs);
      v.push_back(rv.value(u.data()));
    }
    std::nth_element(v.begin(), v.begin() + long(v.size() / 3), v.end());
    const float b = -v[v.size() / 3];
    for (nn::Mlp* q : {&nets->critic1, &nets->critic2}) q->bias(q->layers() - 1)[0] += b;
  }
  std::vector<float> out[2] = {std::vector<float>(prop.size()), std::vector<float>(prop.size())};
  std::vector<filter::Decision> dec[2] = {std::vector<filter::Decision>(size_t(states)),
                                          std::vector<filter::Decision>(size_t(states))};
  for (int a = 0; a < 2; ++a) {
    auto filt = filter::make_filter(search_params(kSearches[a]), nets, s.obs, s.act);
    auto scratch = filt->make_scratch();
    std::vector<double> us(static_cast<size_t>(states)), us_proj;
    for (int i = 0; i < states; ++i) {
      const auto t0 = clock::now();
      dec[a][size_t(i)] = filt->apply(obs.data() + size_t(i) * s.obs, prop.data() + size_t(i) * s.act,
                                      out[a].data() + size_t(i) * s.act, scratch.get(), nullptr);
      us[size_t(i)] = std::chrono::duration<double, std::micro>(clock::now() - t0).count();
      ++ag.modes[a][int(dec[a][size_t(i)].mode)];
      if (dec[a][size_t(i)].mode == filter::Mode::Projected) us_proj.push_back(us[size_t(i)]);
    }
    ag.p50[a] = quantile(us, 0.5);
    ag.p99[a] = quantile(us, 0.99);
    ag.max[a] = *std::max_element(us.begin(), us.end());
    ag.p99_projected[a] = quantile(us_proj, 0.99);
    if (a == 1) {
      double sum = 0;
      for (double x : us) sum += x;
      ag.single_us = sum / states;
      std::vector<filter::Decision> db(static_cast<size_t>(states));
      std::vector<float> ob(prop.size());
      const auto t0 = clock::now();
      for (int r0 = 0; r0 < states; r0 += filter::kFilterBlock) {
        const int m = std::min(filter::kFilterBlock, states - r0);
        filt->apply_batch(m, obs.data() + size_t(r0) * s.obs, prop.data() + size_t(r0) * s.act,
                          ob.data() + size_t(r0) * s.act, db.data() + r0, scratch.get(), nullptr);
      }
      ag.batch_us = std::chrono::duration<double, std::micro>(clock::now() - t0).count() / states;
    }
  }
  filter::RobustValue rv(*nets);
  for (int i = 0; i < states; ++i) {
    const auto& da = dec[0][size_t(i)];
    const auto& dn = dec[1][size_t(i)];
    if (da.mode == dn.mode) ++ag.same_mode;
    for (int a = 0; a < 2; ++a) {
      const auto& d = dec[a][size_t(i)];
      if (d.mode == filter::Mode::Fallback) continue;
      rv.set_obs(obs.data() + size_t(i) * s.obs);
      if (rv.q_hat(out[a].data() + size_t(i) * s.act) < d.threshold) ++ag.uncertified;
    }
    if (da.mode == filter::Mode::Projected && dn.mode == filter::Mode::Projected) {
      ++ag.projected_both;
      double e = 0;
      for (int k = 0; k < s.act; ++k)
        e = std::max(e, double(std::fabs(out[0][size_t(i) * s.act + k] - out[1][size_t(i) * s.act + k])));
      ag.mean_diff += e;
      ag.max_diff = std::max(ag.max_diff, e);
      ag.mean_corr[0] += da.correction;
      ag.mean_corr[1] += dn.correction;
    }
  }
  if (ag.projected_both) {
    ag.mean_diff /= ag.projected_both;
    for (double& c : ag.mean_corr) c /= ag.projected_both;
  }
  return ag;
}

template <class F>
void timed_loop(benchmark::State& st, F&& body) {
  body();
  for (auto _ : st) {
    body();
    benchmark::ClobberMemory();
  }
}

void bench_apply(benchmark::State& st, const SizeFixture& f, const FilterCase& fc, const std::string& search) {
  if (!fc.problem.empty()) {
    st.SkipWithError(("case construction failed: " + fc.problem).c_str());
    return;
  }
  auto filt = filter::make_filter(search_params(search), fc.nets, f.size.obs, f.size.act);
  auto scratch = filt->make_scratch();
  auto state = filt->make_state();
  std::vector<float> out(static_cast<size_t>(f.size.act));
  int iterations = 0;
  filter::Mode mode = fc.expect;
  timed_loop(st, [&] {
    const filter::Decision d = filt->apply(fc.obs.data(), fc.proposed.data(), out.data(), scratch.get(), state.get());
    iterations = d.iterations;
    mode = d.mode;
    benchmark::DoNotOptimize(out.data());
  });
  if (mode != fc.expect) st.SkipWithError("the case changed branch while timed");
  st.counters["iterations"] = iterations;
}

// Reference: one critic forward + gradient with respect to its input.
void bench_critic_grad(benchmark::State& st, const SizeFixture& f) {
  const nn::Mlp& q = f.base->critic1;
  nn::Mlp::SingleWorkspace ws(q);
  Rng rng(5);
  Eigen::VectorXf x(q.inputs()), w = Eigen::VectorXf::Ones(1);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = float(rng.normal());
  timed_loop(st, [&] { benchmark::DoNotOptimize(q.input_gradient1(x, w, ws).data()); });
}

// Reference: one step of the ascent (Q^ and its total derivative).
void bench_q_hat_grad(benchmark::State& st, const SizeFixture& f) {
  filter::RobustValue rv(*f.base);
  const FilterCase& fc = f.cases.back();
  rv.set_obs(fc.obs.data());
  std::vector<float> g(static_cast<size_t>(f.size.act));
  timed_loop(st, [&] {
    benchmark::DoNotOptimize(rv.q_hat_grad(fc.proposed.data(), g.data()));
    benchmark::DoNotOptimize(g.data());
  });
}

std::string spec_text(const std::vector<int>& h) {
  std::string s;
  for (int w : h) s += (s.empty() ? "" : "x") + std::to_string(w);
  return s;
}

constexpr int kAgreementStates = 10000;

void summarize(const BenchResults& res, const std::vector<std::shared_ptr<SizeFixture>>& fixtures) {
  const filter::FilterParams p = default_params();
  std::printf("\nfilter summary: Q-CBF, kappa %.2f, N = %d steps; ascent: eta %.2f, M = %d bisections; newton: trust %.2f,"
              " %d refinements; one thread\n",
              p.kappa, p.steps, p.eta, p.bisections, p.trust, p.refine);
  double load[1] = {0};
  const int hw = ThreadPool::hardware_threads();
  if (getloadavg(load, 1) == 1 && load[0] > 0.75 * hw)
    std::printf("  machine busy (load average %.1f on %d hardware threads): times are inflated; the ratios\n"
                "  to the reference (same run) say more.\n",
                load[0], hw);
  for (const auto& f : fixtures) {
    const FilterSize& s = f->size;
    const BenchResult* ref = find_result(res, "filter/ref_critic_grad_" + s.name);
    const BenchResult* qg = find_result(res, "filter/ref_q_hat_grad_" + s.name);
    std::printf("  %s: obs %d, act %d, opp %d, critic %s, fallback/adversary %s\n", s.name.c_str(), s.obs, s.act,
                s.opp, spec_text(s.critic).c_str(), spec_text(s.actor).c_str());
    if (ref) std::printf("    %-34s %9.1f us\n", "ref: critic forward + input grad", ref->seconds * 1e6);
    if (qg)
      std::printf("    %-34s %9.1f us  = %5.1f x ref\n", "ref: one ascent step (q_hat_grad)", qg->seconds * 1e6,
                  ref ? qg->seconds / ref->seconds : 0.0);
    for (const std::string search : kSearches) {
      std::printf("    search = %s%s\n", search.c_str(), search == "ascent" ? " (the reference cascade)" : " (default)");
      for (const FilterCase& fc : f->cases) {
        const BenchResult* r = find_result(res, "filter/" + fc.name + "_" + search + "_" + s.name);
        std::string label = "  " + fc.name;
        if (search == "ascent" && fc.expect == filter::Mode::Projected && fc.problem.empty())
          label += " (" + std::to_string(fc.grad_steps) + " steps + " + std::to_string(p.bisections) + " bis.)";
        if (!fc.problem.empty()) {
          std::printf("    %-34s not measured: %s\n", label.c_str(), fc.problem.c_str());
          continue;
        }
        if (!r) continue;
        const auto it = r->counters.find("iterations");
        std::printf("    %-34s %9.1f us  = %5.1f x ref  iterations %d", label.c_str(), r->seconds * 1e6,
                    ref ? r->seconds / ref->seconds : 0.0, it != r->counters.end() ? int(it->second) : fc.iterations);
        if (is_go2(s) && fc.expect == filter::Mode::Projected)
          std::printf("  goal < 50 us: %s", r->seconds < 50e-6 ? "met" : "MISS");
        std::printf("\n");
      }
    }
    const Agreement& a = f->agree;
    std::printf("    %d random states (critic shifted so a third have V < 0), one decision at a time:\n", a.states);
    for (int k = 0; k < 2; ++k)
      std::printf("      %-7s pass %5d  projected %5d  fallback %5d   us/decision p50 %7.1f  p99 %7.1f  max %7.1f"
                  "  p99 of projections %7.1f\n",
                  kSearches[k], a.modes[k][0], a.modes[k][1], a.modes[k][2], a.p50[k], a.p99[k], a.max[k],
                  a.p99_projected[k]);
    std::printf("      agreement: same mode %.2f %% (%d of %d); both projected %d: |u_newton - u_ascent|max mean %.3f,"
                " max %.3f; mean correction newton %.3f, ascent %.3f; uncertified outputs %d\n",
                100.0 * a.same_mode / std::max(1, a.states), a.same_mode, a.states, a.projected_both, a.mean_diff,
                a.max_diff, a.mean_corr[1], a.mean_corr[0], a.uncertified);
    std::printf("      batched (newton): apply_batch of %d rows %.1f us/decision vs apply %.1f us/decision (%.2fx)\n",
                filter::kFilterBlock, a.batch_us, a.single_us, a.batch_us > 0 ? a.single_us / a.batch_us : 0.0);
  }
  std::printf("  Floor at the go2 sizes: a decision needs pi_safe(x), pi_d at two actions and four critic passes;\n"
              "  compare \"pass\" with 3 x the adversary's share of \"ref: one ascent step\" (see BENCHMARKS.md).\n");
  std::printf("  (wall time per SafetyFilter::apply on one thread; \"iterations\" = gradient steps + bisections\n"
              "   reported by the filter; \"ref\" = one critic forward + input gradient measured in this run.)\n");
}

}  // namespace

BenchSuite bench_filter() {
  auto fixtures = std::make_shared<std::vector<std::shared_ptr<SizeFixture>>>();
  BenchSuite s;
  s.name = "filter";
  s.help = "Q-CBF safety filter: microseconds per call (pass, projection) at go2 and planar sizes";
  s.details =
      "SafetyFilter::apply of the Q-CBF filter with default parameters (N = 25, M = 12), random\n"
      "orthogonal weights, one thread. Sizes: go2_opp3 (64/12/3), go2_opp12 (64/12/12) with critic\n"
      "3x256 and fallback/adversary 3x512 ELU; planar (22/3/3) with critic 2x128, actors 3x64.\n"
      "Benchmarks per size S:\n"
      "  filter/ref_critic_grad_S    reference: one critic forward + input gradient\n"
      "  filter/ref_q_hat_grad_S     reference: one ascent step (Q^ and dQ^/du)\n"
      "  filter/pass_S               proposal certified as is\n"
      "  filter/project_k1_S         projected after the fewest gradient steps (+ M bisections)\n"
      "  filter/project_max_S        projected after the most gradient steps (normally N, + M)\n"
      "Inputs are constructed so each case takes its branch (checked; see app/bench_filter.cpp).\n"
      "Goal: a projection under 50 us at go2 sizes on one core.";
  s.register_benchmarks = [fixtures] {
    fixtures->clear();
    uint64_t seed = 3;
    for (const FilterSize& sz : sizes()) {
      auto f = std::make_shared<SizeFixture>(make_size_fixture(sz, seed++));
      f->agree = measure_agreement(*f, kAgreementStates, derive_seed(seed, 0xA6E));
      fixtures->push_back(f);
      auto reg = [&](const std::string& name, auto fn) {
        benchmark::RegisterBenchmark(("filter/" + name + "_" + sz.name).c_str(), fn)
            ->Unit(benchmark::kMicrosecond)
            ->UseRealTime();
      };
      reg("ref_critic_grad", [f](benchmark::State& st) { bench_critic_grad(st, *f); });
      reg("ref_q_hat_grad", [f](benchmark::State& st) { bench_q_hat_grad(st, *f); });
      for (const std::string search : kSearches)
        for (size_t i = 0; i < f->cases.size(); ++i)
          reg(f->cases[i].name + "_" + search,
              [f, i, search](benchmark::State& st) { bench_apply(st, *f, f->cases[i], search); });
    }
  };
  s.summarize = [fixtures](const BenchResults& r) { summarize(r, *fixtures); };
  return s;
}

}  // namespace s2c::app
