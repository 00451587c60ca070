#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "backend/base/error.h"
#include "backend/base/rng.h"
#include "backend/filter/learned.h"
#include "tests/base/config_choices.h"

using namespace s2c;
using namespace s2c::filter;

namespace {

// A hand-built filter with 1-D observation, action and opponent action:
//   Q(x, u, d) = x - 2u + d,  pi_d(x, u) = tanh(0.5 u),  pi_safe(x) = tanh(-3)
// so Q^(x, u) = x - 2u + tanh(0.5u), decreasing in u, and V = Q^(x, tanh(-3)).
std::shared_ptr<SafetyNetworks> hand_built() {
  auto n = std::make_shared<SafetyNetworks>();
  n->meta = {"planar", "planar", "symmetric", 0, kFilterObsLayout, 1, 1, 1};
  auto lin = [](int in, int out) { return nn::Mlp(nn::MlpSpec::make(in, {}, out, nn::Activation::identity)); };
  n->critic1 = lin(3, 1);
  n->critic1.weight(0) << 1.f, -2.f, 1.f;
  n->critic2 = n->critic1;
  n->critic2.bias(0)[0] = 0.5f;  // the twin is larger: the min is critic1
  n->adversary = lin(2, 2);
  n->adversary.weight(0) << 0.f, 0.5f, 0.f, 0.f;
  n->fallback = lin(1, 2);
  n->fallback.bias(0) << -3.f, 0.f;
  n->norm = nn::RunningNormalizer(1);
  n->norm.set_state(1e6, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1));
  n->norm.set_frozen(true);
  return n;
}
double qhat(double x, double u) { return x - 2 * u + std::tanh(0.5 * u); }

FilterParams qcbf() {
  FilterParams p;
  p.kind = "qcbf";
  p.kappa = 0.9;
  p.eta = 0.2;
  p.steps = 25;
  p.bisections = 12;
  return p;
}
}  // namespace

TEST(Qcbf, PassesACertifiedProposal) {
  auto f = make_filter(qcbf(), hand_built(), 1, 1);
  auto s = f->make_scratch();
  float x = 1, u = -0.9f, out = 0;
  Decision d = f->apply(&x, &u, &out, s.get(), nullptr);
  EXPECT_EQ(d.mode, Mode::Pass);
  EXPECT_EQ(out, u);
  double V = qhat(1, std::tanh(-3.0));
  EXPECT_NEAR(d.value, V, 1e-5);
  EXPECT_NEAR(d.q_hat, qhat(1, -0.9), 1e-5);
  EXPECT_NEAR(d.threshold, 0.9 * V, 1e-5);
  EXPECT_EQ(d.iterations, 0);
}

TEST(Qcbf, ProjectsOntoTheBoundaryNearestTheProposal) {
  FilterParams p = qcbf();
  p.search = "ascent";  // the reference cascade (N steps + M bisections)
  auto f = make_filter(p, hand_built(), 1, 1);
  auto s = f->make_scratch();
  float x = 1, u = 0.5f, out = 0;
  Decision d = f->apply(&x, &u, &out, s.get(), nullptr);
  ASSERT_EQ(d.mode, Mode::Projected);
  double tau = 0.9 * qhat(1, std::tanh(-3.0));
  // The boundary point u* solves Q^(1, u*) = tau (Q^ decreasing): bisect for it.
  double lo = -1, hi = 0.5;
  for (int i = 0; i < 60; ++i) {
    double m = 0.5 * (lo + hi);
    (qhat(1, m) >= tau ? lo : hi) = m;
  }
  EXPECT_GE(qhat(1, out), tau - 1e-5) << "executed action is certified";
  // u_f lies at most 8 steps of 0.2 from the proposal: 12 bisections of that
  // interval put the result within 1.6 / 2^12 of the boundary.
  EXPECT_NEAR(out, lo, 1.6 / 4096) << "within the bisection resolution of the boundary";
  EXPECT_LT(out, lo + 1e-6) << "on the certified side";
  EXPECT_NEAR(d.correction, std::fabs(out - u), 1e-6);
  EXPECT_GT(d.iterations, 12);
}

TEST(Qcbf, FallsBackWhereNothingIsCertified) {
  auto f = make_filter(qcbf(), hand_built(), 1, 1);
  auto s = f->make_scratch();
  float x = -5, u = 0.2f, out = 0;
  Decision d = f->apply(&x, &u, &out, s.get(), nullptr);
  EXPECT_EQ(d.mode, Mode::Fallback);
  EXPECT_NEAR(out, std::tanh(-3.0), 1e-6);
  EXPECT_LT(d.value, 0);
  // No gradient steps allowed: a fixable proposal falls back too.
  FilterParams p = qcbf();
  p.steps = 0;
  auto f0 = make_filter(p, hand_built(), 1, 1);
  auto s0 = f0->make_scratch();
  x = 1;
  u = 0.5f;
  EXPECT_EQ(f0->apply(&x, &u, &out, s0.get(), nullptr).mode, Mode::Fallback);
}

TEST(Filters, NanOrOutOfRangeInputGoesToTheFallback) {
  for (std::string kind : {"qcbf", "shield", "latched"}) {
    FilterParams p = qcbf();
    p.kind = kind;
    auto f = make_filter(p, hand_built(), 1, 1);
    auto s = f->make_scratch();
    auto st = f->make_state();
    float x = 1, out = 0;
    float bad[3] = {std::nanf(""), 5.f, -INFINITY};
    for (float u : bad) {
      Decision d = f->apply(&x, &u, &out, s.get(), st.get());
      EXPECT_EQ(d.mode, Mode::Fallback) << kind;
      EXPECT_NEAR(out, std::tanh(-3.0), 1e-6) << kind;
    }
    float nan_obs = std::nanf(""), u = 0;
    Decision d = f->apply(&nan_obs, &u, &out, s.get(), st.get());
    EXPECT_EQ(d.mode, Mode::Fallback);
    EXPECT_TRUE(std::isfinite(out));
  }
  IdentityFilter id(1, 1);
  float x = 0, u = std::nanf(""), out = 1;
  EXPECT_EQ(id.apply(&x, &u, &out, nullptr, nullptr).mode, Mode::Fallback);
  EXPECT_EQ(out, 0.f);
  u = 0.3f;
  EXPECT_EQ(id.apply(&x, &u, &out, nullptr, nullptr).mode, Mode::Pass);
  EXPECT_EQ(out, 0.3f);
}

// The filter recipe (docs/ARCHITECTURE.md, "A safety filter"): every kind
// that filter.kind accepts is built by make_filter, as a filter of that kind;
// a name it does not know is an InputError.
TEST(Filters, EveryConfigKindIsBuiltByMakeFilter) {
  FilterParams p = qcbf();
  const auto kinds = test::config_choices(p, "kind");
  ASSERT_GE(kinds.size(), 4u);
  for (const auto& k : kinds) {
    p.kind = k;
    auto f = make_filter(p, hand_built(), 1, 1);
    ASSERT_TRUE(f) << k;
    EXPECT_EQ(f->kind(), k);
    EXPECT_EQ(f->obs_dim(), 1) << k;
    EXPECT_EQ(f->action_dim(), 1) << k;
  }
  p.kind = "no_such_filter";
  EXPECT_THROW(make_filter(p, hand_built(), 1, 1), InputError);
}

TEST(Shield, PassesAboveEpsilonElseFallback) {
  FilterParams p;
  p.kind = "shield";
  p.epsilon = 0.0;
  auto f = make_filter(p, hand_built(), 1, 1);
  auto s = f->make_scratch();
  float x = 1, u = 0.4f, out;  // Q^ = 1 - 0.8 + tanh(0.2) > 0
  EXPECT_EQ(f->apply(&x, &u, &out, s.get(), nullptr).mode, Mode::Pass);
  u = 0.9f;  // Q^ = 1 - 1.8 + tanh(0.45) < 0
  EXPECT_EQ(f->apply(&x, &u, &out, s.get(), nullptr).mode, Mode::Fallback);
}

TEST(LatchedShield, EngagesOnLowValueAndReleasesWithHysteresisAndLowSpeed) {
  FilterParams p;
  p.kind = "latched";
  p.epsilon = 0.0;
  p.latch_window = 3;
  p.latch_margin = 0.15;
  auto n = hand_built();
  // A 2-D observation: entries 0 and 1 are the planar speed components; Q uses
  // only entry 0 through the critic (x - 2u + d), V = x + 1.53.
  n->meta.obs_dim = 2;
  auto lin = [](int in, int out) { return nn::Mlp(nn::MlpSpec::make(in, {}, out, nn::Activation::identity)); };
  n->critic1 = lin(4, 1);
  n->critic1.weight(0) << 1.f, 0.f, -2.f, 1.f;
  n->critic2 = n->critic1;
  n->adversary = lin(3, 2);
  n->adversary.weight(0) << 0.f, 0.f, 0.5f, 0.f, 0.f, 0.f;
  n->fallback = lin(2, 2);
  n->fallback.bias(0) << -3.f, 0.f;
  n->norm = nn::RunningNormalizer(2);
  n->norm.set_state(1e6, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2));
  auto f = make_filter(p, n, 2, 1);
  auto s = f->make_scratch();
  auto st = f->make_state();
  float u = -0.5f, out;
  auto step = [&](float x0, float speed) {
    float obs[2] = {x0, speed};
    return f->apply(obs, &u, &out, s.get(), st.get()).mode;
  };
  // V = x + 1.53: safe at x = 0.
  EXPECT_EQ(step(0.0f, 0.0f), Mode::Pass);
  // A sudden raw V <= -0.15 engages at once.
  EXPECT_EQ(step(-1.8f, 0.0f), Mode::Fallback);
  EXPECT_EQ(step(-1.8f, 0.0f), Mode::Fallback);
  // Median of the last 3 values still low: stays latched.
  EXPECT_EQ(step(0.0f, 0.0f), Mode::Fallback);
  // Median high again but moving fast: stays latched.
  EXPECT_EQ(step(0.0f, 1.0f), Mode::Fallback);
  // Slow and the median above eps + margin: releases.
  EXPECT_EQ(step(0.0f, 0.1f), Mode::Pass);
  st->reset();
  EXPECT_EQ(step(0.0f, 0.0f), Mode::Pass);
}

TEST(RobustValue, TotalDerivativeThroughTheAdversaryMatchesFiniteDifferences) {
  Rng rng(5);
  auto n = std::make_shared<SafetyNetworks>();
  const int O = 5, A = 3, D = 2;
  n->meta = {"planar", "planar", "symmetric", 0, kFilterObsLayout, O, A, D};
  n->critic1 = nn::Mlp(nn::MlpSpec::make(O + A + D, {16, 16}, 1, nn::Activation::tanh));
  n->critic2 = nn::Mlp(nn::MlpSpec::make(O + A + D, {16, 16}, 1, nn::Activation::elu));
  n->fallback = nn::Mlp(nn::MlpSpec::make(O, {16}, 2 * A, nn::Activation::tanh));
  n->adversary = nn::Mlp(nn::MlpSpec::make(O + A, {16}, 2 * D, nn::Activation::sin));
  for (auto* m : {&n->critic1, &n->critic2, &n->fallback, &n->adversary}) m->init_orthogonal(rng, 1.5, 1.5);
  n->norm = nn::RunningNormalizer(O);
  n->norm.set_state(10, Eigen::VectorXd::Constant(O, 0.2), Eigen::VectorXd::Constant(O, 2.0));
  RobustValue rv(*n);
  RobustValue rv_d(*n);
  for (int trial = 0; trial < 20; ++trial) {
    float obs[O], u[A], g[A];
    for (auto& x : obs) x = float(rng.uniform(-2, 2));
    for (auto& x : u) x = float(rng.uniform(-0.9, 0.9));
    rv.set_obs(obs);
    rv_d.set_obs(obs);
    rv.q_hat_grad(u, g);
    for (int i = 0; i < A; ++i) {
      const float h = 1e-3f;
      float up[A], um[A];
      std::copy(u, u + A, up);
      std::copy(u, u + A, um);
      up[i] += h;
      um[i] -= h;
      double fd = (double(rv_d.q_hat(up)) - rv_d.q_hat(um)) / (2 * h);
      EXPECT_NEAR(g[i], fd, 2e-2 * (1 + std::fabs(fd))) << "trial " << trial << " dim " << i;
    }
  }
}

TEST(SafetyNetworks, SaveLoadRoundTripAndIncompatibleFilterIsAClearError) {
  auto n = hand_built();
  auto dir = (std::filesystem::temp_directory_path() / "s2c_filter_rt").string();
  std::filesystem::remove_all(dir);
  n->save(dir);
  auto back = SafetyNetworks::load(dir);
  EXPECT_EQ(back->meta.robot, "planar");
  EXPECT_EQ(back->critic1.params(), n->critic1.params());
  FilterMeta want = n->meta;
  EXPECT_NO_THROW(load_filter(dir, qcbf(), want));
  want.robot = "go2";
  try {
    load_filter(dir, qcbf(), want);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("filter robot = 'planar'"), std::string::npos) << m;
    EXPECT_NE(m.find("go2"), std::string::npos) << m;
  }
  want = n->meta;
  want.layout = "filter-obs-v0";
  EXPECT_THROW(load_filter(dir, qcbf(), want), InputError);
  want = n->meta;
  want.obs_dim = 62;
  EXPECT_THROW(load_filter(dir, qcbf(), want), InputError);
  EXPECT_THROW(SafetyNetworks::load(dir + "_missing"), InputError);
}
