// The fast Q-CBF search (newton), the batched filter (apply_batch,
// apply_blocks) and the certification property, on random networks with the
// critic calibrated so that all three modes occur.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"
#include "backend/filter/learned.h"

using namespace s2c;
using namespace s2c::filter;

namespace {

constexpr int O = 10, A = 4, D = 3;

// Random ELU networks; both critics' output biases are shifted so that about
// a third of random states have V < 0 (fallback).
std::shared_ptr<SafetyNetworks> random_nets(uint64_t seed) {
  auto n = std::make_shared<SafetyNetworks>();
  n->meta = {"planar", "planar", "symmetric", 0, kFilterObsLayout, O, A, D};
  using nn::Activation;
  n->critic1 = nn::Mlp(nn::MlpSpec::make(O + A + D, {32, 32}, 1, Activation::elu));
  n->critic2 = nn::Mlp(nn::MlpSpec::make(O + A + D, {32, 32}, 1, Activation::elu));
  n->fallback = nn::Mlp(nn::MlpSpec::make(O, {32, 32}, 2 * A, Activation::elu));
  n->adversary = nn::Mlp(nn::MlpSpec::make(O + A, {32, 32}, 2 * D, Activation::elu));
  Rng rng(seed);
  for (nn::Mlp* m : {&n->critic1, &n->critic2, &n->fallback, &n->adversary}) m->init_orthogonal(rng, 1.2, 1.2);
  n->norm = nn::RunningNormalizer(O);
  n->norm.set_frozen(true);
  RobustValue rv(*n);
  std::vector<float> v;
  float obs[O], u[A];
  for (int k = 0; k < 300; ++k) {
    for (float& x : obs) x = float(rng.normal());
    rv.set_obs(obs);
    v.push_back(rv.value(u));
  }
  std::nth_element(v.begin(), v.begin() + 100, v.end());
  for (nn::Mlp* q : {&n->critic1, &n->critic2}) q->bias(q->layers() - 1)[0] -= v[100];
  return n;
}

struct States {
  int n = 0;
  std::vector<float> obs, prop;
};
States random_states(int n, uint64_t seed) {
  States s;
  s.n = n;
  Rng rng(seed);
  s.obs.resize(size_t(n) * O);
  s.prop.resize(size_t(n) * A);
  for (float& x : s.obs) x = float(rng.normal());
  for (float& x : s.prop) x = float(rng.uniform(-1, 1));
  return s;
}

FilterParams params(const char* search) {
  FilterParams p;
  p.kind = "qcbf";
  p.search = search;
  return p;
}

}  // namespace

TEST(QcbfNewton, ProjectsOntoTheBoundaryInAFewEvaluations) {
  // Q^(x, u) = x - 2u + tanh(0.5 u) (1-D, decreasing in u): the boundary
  // point u* solves Q^(1, u*) = tau.
  auto n = std::make_shared<SafetyNetworks>();
  n->meta = {"planar", "planar", "symmetric", 0, kFilterObsLayout, 1, 1, 1};
  auto lin = [](int in, int out) { return nn::Mlp(nn::MlpSpec::make(in, {}, out, nn::Activation::identity)); };
  n->critic1 = lin(3, 1);
  n->critic1.weight(0) << 1.f, -2.f, 1.f;
  n->critic2 = n->critic1;
  n->critic2.bias(0)[0] = 0.5f;
  n->adversary = lin(2, 2);
  n->adversary.weight(0) << 0.f, 0.5f, 0.f, 0.f;
  n->fallback = lin(1, 2);
  n->fallback.bias(0) << -3.f, 0.f;
  n->norm = nn::RunningNormalizer(1);
  n->norm.set_frozen(true);
  auto qhat = [](double x, double u) { return x - 2 * u + std::tanh(0.5 * u); };
  auto f = make_filter(params("newton"), n, 1, 1);
  auto s = f->make_scratch();
  float x = 1, u = 0.5f, out = 0;
  Decision d = f->apply(&x, &u, &out, s.get(), nullptr);
  ASSERT_EQ(d.mode, Mode::Projected);
  const double tau = 0.9 * qhat(1, std::tanh(-3.0));
  double lo = -1, hi = 0.5;
  for (int i = 0; i < 60; ++i) {
    double m = 0.5 * (lo + hi);
    (qhat(1, m) >= tau ? lo : hi) = m;
  }
  EXPECT_GE(qhat(1, out), tau - 1e-5) << "certified";
  // Three regula-falsi steps: within 1e-3 of the boundary (0.05 % of the action range).
  EXPECT_NEAR(out, lo, 1e-3) << "at the boundary nearest the proposal";
  EXPECT_LE(d.iterations, 2 + 3) << "two constraint steps and the refinement";
  // The reference cascade reaches the same point with many more evaluations.
  auto fa = make_filter(params("ascent"), n, 1, 1);
  auto sa = fa->make_scratch();
  float out_a = 0;
  Decision da = fa->apply(&x, &u, &out_a, sa.get(), nullptr);
  ASSERT_EQ(da.mode, Mode::Projected);
  EXPECT_NEAR(out_a, out, 1.5e-3);
  EXPECT_GT(da.iterations, 3 * d.iterations);
}

// Whenever the filter says pass or projected, the executed action is
// certified: Q^(x, u_out) >= threshold, evaluated afresh; all three modes occur.
TEST(Qcbf, CertifiedDecisionsStayCertifiedOnRandomStates) {
  auto nets = random_nets(11);
  const States st = random_states(3000, 12);
  for (const char* search : {"newton", "ascent"}) {
    auto f = make_filter(params(search), nets, O, A);
    auto s = f->make_scratch();
    RobustValue rv(*nets);
    int count[3] = {0, 0, 0};
    std::vector<float> out(A);
    for (int i = 0; i < st.n; ++i) {
      const float* o = st.obs.data() + size_t(i) * O;
      const float* u = st.prop.data() + size_t(i) * A;
      Decision d = f->apply(o, u, out.data(), s.get(), nullptr);
      ++count[int(d.mode)];
      for (float x : out) ASSERT_TRUE(std::isfinite(x) && std::fabs(x) <= 1.f);
      if (d.mode == Mode::Fallback) continue;
      rv.set_obs(o);
      EXPECT_GE(rv.q_hat(out.data()), d.threshold) << search << " state " << i;
    }
    EXPECT_GT(count[0], st.n / 10) << search << ": pass";
    EXPECT_GT(count[1], st.n / 10) << search << ": projected";
    EXPECT_GT(count[2], st.n / 10) << search << ": fallback";
  }
}

// apply_batch (matrix products) decides as apply (matrix-vector products)
// up to rounding: the same mode, the same action within 1e-4.
TEST(Qcbf, BatchedDecisionsEqualSingleOnesUpToRounding) {
  auto nets = random_nets(21);
  const States st = random_states(2000, 22);
  for (const char* kind : {"qcbf", "shield"}) {
    FilterParams p = params("newton");
    p.kind = kind;
    auto f = make_filter(p, nets, O, A);
    auto s1 = f->make_scratch(), sb = f->make_scratch();
    std::vector<float> single(st.prop.size()), batched(st.prop.size());
    std::vector<Decision> ds(size_t(st.n)), db(size_t(st.n));
    for (int i = 0; i < st.n; ++i)
      ds[size_t(i)] = f->apply(st.obs.data() + size_t(i) * O, st.prop.data() + size_t(i) * A,
                               single.data() + size_t(i) * A, s1.get(), nullptr);
    for (int r0 = 0; r0 < st.n; r0 += 37) {  // uneven blocks
      const int m = std::min(37, st.n - r0);
      f->apply_batch(m, st.obs.data() + size_t(r0) * O, st.prop.data() + size_t(r0) * A,
                     batched.data() + size_t(r0) * A, db.data() + r0, sb.get(), nullptr);
    }
    int differ = 0;
    for (int i = 0; i < st.n; ++i) {
      if (ds[size_t(i)].mode != db[size_t(i)].mode) {
        ++differ;
        continue;
      }
      EXPECT_NEAR(ds[size_t(i)].value, db[size_t(i)].value, 1e-4) << kind << " " << i;
      // Pass and fallback: the same action up to rounding; a projection ends
      // within the search's resolution (its threshold kappa V differs by rounding).
      const double tol = ds[size_t(i)].mode == Mode::Projected ? 2e-3 : 1e-4;
      for (int k = 0; k < A; ++k)
        EXPECT_NEAR(single[size_t(i) * A + k], batched[size_t(i) * A + k], tol) << kind << " " << i;
    }
    EXPECT_LE(differ, st.n / 500) << kind << ": modes that differ by rounding at the threshold";
  }
}

TEST(Qcbf, BatchedRowsWithInvalidInputFallBackAndOthersAreUnaffected) {
  auto nets = random_nets(31);
  States st = random_states(40, 32);
  st.obs[size_t(3) * O + 2] = NAN;
  st.prop[size_t(7) * A + 1] = 3.f;
  st.prop[size_t(9) * A] = INFINITY;
  auto f = make_filter(params("newton"), nets, O, A);
  auto s = f->make_scratch();
  std::vector<float> out(st.prop.size()), one(A);
  std::vector<Decision> d(size_t(st.n));
  f->apply_batch(st.n, st.obs.data(), st.prop.data(), out.data(), d.data(), s.get(), nullptr);
  for (int i = 0; i < st.n; ++i) {
    for (int k = 0; k < A; ++k) ASSERT_TRUE(std::isfinite(out[size_t(i) * A + k])) << i;
    Decision d1 = f->apply(st.obs.data() + size_t(i) * O, st.prop.data() + size_t(i) * A, one.data(), s.get(), nullptr);
    EXPECT_EQ(d1.mode, d[size_t(i)].mode) << i;
    if (i == 3 || i == 7 || i == 9) {
      EXPECT_EQ(d[size_t(i)].mode, Mode::Fallback) << i;
    }
  }
}

TEST(Qcbf, BlocksGiveTheSameBitsOnOneOrTwoThreads) {
  auto nets = random_nets(41);
  const States st = random_states(333, 42);
  auto f = make_filter(params("newton"), nets, O, A);
  auto run = [&](ThreadPool* pool) {
    std::vector<std::unique_ptr<Scratch>> scratch;
    for (int w = 0; w < (pool ? pool->size() : 1); ++w) scratch.push_back(f->make_scratch());
    std::vector<float> out(st.prop.size());
    std::vector<Decision> d(size_t(st.n));
    apply_blocks(*f, st.n, st.obs.data(), st.prop.data(), out.data(), d.data(), scratch, nullptr, pool);
    return out;
  };
  ThreadPool two(2);
  EXPECT_EQ(run(nullptr), run(&two));
}

// The new search against the reference cascade on the same states: the same
// pass/fallback decisions by construction, projections where the cascade
// projects, and actions at least as close to the proposal on average.
TEST(QcbfNewton, AgreesWithTheReferenceCascade) {
  auto nets = random_nets(51);
  const States st = random_states(3000, 52);
  auto fn = make_filter(params("newton"), nets, O, A);
  auto fa = make_filter(params("ascent"), nets, O, A);
  auto sn = fn->make_scratch(), sa = fa->make_scratch();
  std::vector<float> un(A), ua(A);
  int same = 0, both_projected = 0, evals_n = 0, evals_a = 0;
  double corr_n = 0, corr_a = 0, diff = 0;
  for (int i = 0; i < st.n; ++i) {
    const float* o = st.obs.data() + size_t(i) * O;
    const float* u = st.prop.data() + size_t(i) * A;
    Decision dn = fn->apply(o, u, un.data(), sn.get(), nullptr);
    Decision da = fa->apply(o, u, ua.data(), sa.get(), nullptr);
    if (dn.mode == da.mode) ++same;
    if (da.mode == Mode::Pass || da.mode == Mode::Fallback) {
      EXPECT_EQ(dn.mode, da.mode) << i;
    }
    if (dn.mode == Mode::Projected && da.mode == Mode::Projected) {
      ++both_projected;
      corr_n += dn.correction;
      corr_a += da.correction;
      evals_n += dn.iterations;
      evals_a += da.iterations;
      double e = 0;
      for (int k = 0; k < A; ++k) e = std::max(e, double(std::fabs(un[size_t(k)] - ua[size_t(k)])));
      diff += e;
    }
  }
  ASSERT_GT(both_projected, 100);
  EXPECT_GE(same, int(0.97 * st.n));
  EXPECT_LE(corr_n, 1.02 * corr_a) << "mean correction newton " << corr_n / both_projected << " ascent "
                                   << corr_a / both_projected;
  EXPECT_LT(evals_n, evals_a) << "network evaluations";
  std::printf("agreement %.4f, projected both %d, mean |du|max %.4f, mean correction newton %.4f ascent %.4f, "
              "iterations newton %.2f ascent %.2f\n",
              double(same) / st.n, both_projected, diff / both_projected, corr_n / both_projected,
              corr_a / both_projected, double(evals_n) / both_projected, double(evals_a) / both_projected);
}
