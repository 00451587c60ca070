// `s2c bench filter`: microseconds per SafetyFilter::apply of the Q-CBF
// filter (backend/filter) at the paper's sizes, one core, default parameters
// (kappa 0.9, eta 0.2, N = 25 gradient steps, M = 12 bisections):
//   go2, planar opponent:  obs 62, act 12, opp 3
//   go2, go2 opponent:     obs 62, act 12, opp 12
//     critic 3 x 256 ELU, fallback and adversary 3 x 512 ELU
//   planar:                obs 20, act 3, opp 3, critic 2 x 128, actors 3 x 64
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
      {"go2_opp3", 62, 12, 3, {256, 256, 256}, {512, 512, 512}},
      {"go2_opp12", 62, 12, 12, {256, 256, 256}, {512, 512, 512}},
      {"planar", 20, 3, 3, {128, 128}, {64, 64, 64}},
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

struct SizeFixture {
  FilterSize size;
  std::shared_ptr<filter::SafetyNetworks> base;  // random weights, unmodified
  std::vector<FilterCase> cases;
};

filter::FilterParams default_params() { return filter::FilterParams{}; }  // qcbf, N 25, M 12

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
  const filter::FilterParams p = default_params();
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

template <class F>
void timed_loop(benchmark::State& st, F&& body) {
  body();
  for (auto _ : st) {
    body();
    benchmark::ClobberMemory();
  }
}

void bench_apply(benchmark::State& st, const SizeFixture& f, const FilterCase& fc) {
  if (!fc.problem.empty()) {
    st.SkipWithError(("case construction failed: " + fc.problem).c_str());
    return;
  }
  auto filt = filter::make_filter(default_params(), fc.nets, f.size.obs, f.size.act);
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

void summarize(const BenchResults& res, const std::vector<std::shared_ptr<SizeFixture>>& fixtures) {
  const filter::FilterParams p = default_params();
  std::printf("\nfilter summary: Q-CBF, kappa %.2f, eta %.2f, N = %d gradient steps, M = %d bisections, one thread\n",
              p.kappa, p.eta, p.steps, p.bisections);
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
    for (const FilterCase& fc : f->cases) {
      const BenchResult* r = find_result(res, "filter/" + fc.name + "_" + s.name);
      std::string label = fc.name;
      if (fc.expect == filter::Mode::Projected && fc.problem.empty())
        label += " (" + std::to_string(fc.grad_steps) + " steps + " + std::to_string(p.bisections) + " bis.)";
      if (!fc.problem.empty()) {
        std::printf("    %-34s not measured: %s\n", label.c_str(), fc.problem.c_str());
        continue;
      }
      if (!r) continue;
      std::printf("    %-34s %9.1f us  = %5.1f x ref  iterations %d", label.c_str(), r->seconds * 1e6,
                  ref ? r->seconds / ref->seconds : 0.0, fc.iterations);
      if (is_go2(s) && fc.expect == filter::Mode::Projected)
        std::printf("  goal < 50 us: %s", r->seconds < 50e-6 ? "met" : "MISS");
      std::printf("\n");
    }
  }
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
      "orthogonal weights, one thread. Sizes: go2_opp3 (62/12/3), go2_opp12 (62/12/12) with critic\n"
      "3x256 and fallback/adversary 3x512 ELU; planar (20/3/3) with critic 2x128, actors 3x64.\n"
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
      fixtures->push_back(f);
      auto reg = [&](const std::string& name, auto fn) {
        benchmark::RegisterBenchmark(("filter/" + name + "_" + sz.name).c_str(), fn)
            ->Unit(benchmark::kMicrosecond)
            ->UseRealTime();
      };
      reg("ref_critic_grad", [f](benchmark::State& st) { bench_critic_grad(st, *f); });
      reg("ref_q_hat_grad", [f](benchmark::State& st) { bench_q_hat_grad(st, *f); });
      for (size_t i = 0; i < f->cases.size(); ++i)
        reg(f->cases[i].name, [f, i](benchmark::State& st) { bench_apply(st, *f, f->cases[i]); });
    }
  };
  s.summarize = [fixtures](const BenchResults& r) { summarize(r, *fixtures); };
  return s;
}

}  // namespace s2c::app
