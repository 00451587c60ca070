// MLP: activations, parameter and input gradients, JVP and Fisher products
// against finite differences; single-sample path; threads; initialization.
#include <gtest/gtest.h>

#include <thread>

#include "backend/base/error.h"
#include "backend/base/rng.h"
#include "backend/nn/fisher.h"
#include "backend/nn/distributions.h"
#include "backend/nn/mlp.h"
#include "backend/nn/parallel.h"
#include "tests/nn/fd.h"

namespace s2c::nn {
namespace {

using test::fd_gradient;
using test::random_matrix;
using test::rel_error;

const Activation kAll[] = {Activation::identity, Activation::relu, Activation::elu, Activation::tanh,
                           Activation::sin};

// ---------------------------------------------------------------- activations

TEST(Activation, ValuesMatchDefinitions) {
  Eigen::ArrayXd x(7);
  x << -3.0, -0.5, -1e-3, 0.0, 1e-3, 0.7, 2.5;
  for (Activation a : kAll) {
    Eigen::VectorXd y(x.size());
    activate(a, x.matrix(), y);
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double v = x(i);
      double want = v;
      switch (a) {
        case Activation::identity: want = v; break;
        case Activation::relu: want = v > 0 ? v : 0; break;
        case Activation::elu: want = v > 0 ? v : std::expm1(v); break;
        case Activation::tanh: want = std::tanh(v); break;
        case Activation::sin: want = std::sin(v); break;
      }
      EXPECT_NEAR(y(i), want, 1e-15) << activation_name(a) << " at " << v;
    }
  }
}

TEST(Activation, DerivativeMatchesFiniteDifferences) {
  // Points away from relu's and elu's kink at 0 (where the FD is meaningless).
  Eigen::VectorXd x(8);
  x << -3.0, -1.2, -0.4, -0.05, 0.05, 0.3, 1.1, 2.7;
  for (Activation a : kAll) {
    Eigen::VectorXd y(x.size()), d = Eigen::VectorXd::Ones(x.size());
    activate(a, x, y);
    scale_by_derivative(a, x, y, d);
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double h = 1e-6;
      Eigen::VectorXd xp = x, xm = x, yp(x.size()), ym(x.size());
      xp(i) += h;
      xm(i) -= h;
      activate(a, xp, yp);
      activate(a, xm, ym);
      const double fd = (yp(i) - ym(i)) / (2 * h);
      EXPECT_NEAR(d(i), fd, 1e-8) << activation_name(a) << " at " << x(i);
    }
  }
}

TEST(Activation, FloatAgreesWithDouble) {
  Eigen::VectorXd x = random_matrix(64, 1, 3, 2.0);
  for (Activation a : kAll) {
    Eigen::VectorXd yd(64), dd = Eigen::VectorXd::Ones(64);
    Eigen::VectorXf yf(64), df = Eigen::VectorXf::Ones(64);
    const Eigen::VectorXf xf = x.cast<float>();
    activate(a, x, yd);
    activate(a, xf, yf);
    scale_by_derivative(a, x, yd, dd);
    scale_by_derivative(a, xf, yf, df);
    EXPECT_LT((yf.cast<double>() - yd).cwiseAbs().maxCoeff(), 1e-6) << activation_name(a);
    EXPECT_LT((df.cast<double>() - dd).cwiseAbs().maxCoeff(), 1e-5) << activation_name(a);
  }
}

TEST(Activation, NamesRoundTripAndBadNameIsInputError) {
  for (Activation a : kAll) EXPECT_EQ(parse_activation(activation_name(a)), a);
  EXPECT_THROW(parse_activation("gelu", "cfg.yaml"), InputError);
}

// ---------------------------------------------------------------- spec / layout

TEST(MlpSpec, SizesLayoutAndValidation) {
  const MlpSpec s = MlpSpec::make(62, {512, 256, 128}, 12, Activation::elu);
  EXPECT_EQ(s.sizes(), (std::vector<int>{62, 512, 256, 128, 12}));
  EXPECT_EQ(s.layers(), 4);
  EXPECT_EQ(s.activation(0), Activation::elu);
  EXPECT_EQ(s.activation(3), Activation::identity);
  Mlp net(s);
  EXPECT_EQ(net.num_params(), 62 * 512 + 512 + 512 * 256 + 256 + 256 * 128 + 128 + 128 * 12 + 12);
  EXPECT_EQ(net.grads().size(), net.num_params());
  EXPECT_EQ(net.weight_offset(0), 0);
  EXPECT_EQ(net.bias_offset(0), 62 * 512);
  EXPECT_EQ(net.weight_offset(1), 62 * 512 + 512);
  // Maps are views into the flat vector.
  net.weight(1)(3, 5) = 7.0f;
  EXPECT_EQ(net.params()(net.weight_offset(1) + 5 * 256 + 3), 7.0f);
  net.bias(2)(4) = -2.0f;
  EXPECT_EQ(net.params()(net.bias_offset(2) + 4), -2.0f);

  MlpSpec bad = s;
  bad.hidden_activations.pop_back();
  EXPECT_THROW(bad.validate(), InputError);
  MlpSpec zero = MlpSpec::make(3, {0}, 1, Activation::relu);
  EXPECT_THROW(Mlp{zero}, InputError);
}

// ---------------------------------------------------------------- gradients

// A small double network with the given activations: 5 → 7 → 6 → 3.
MlpD small_net(Activation hidden, Activation out, uint64_t seed) {
  MlpD net(MlpSpec::make(5, {7, 6}, 3, hidden, out));
  Rng rng(seed);
  net.init_fan_in_uniform(rng);
  // Random biases too, so every term of the gradient is exercised.
  net.params() = random_matrix(net.num_params(), 1, seed + 1, 0.6);
  return net;
}

// L(θ, X) = Σ R ⊙ f(X; θ): dL/dY = R.
double weighted_output(const MlpD& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& R) {
  MlpD::Workspace ws;
  return (net.forward(X, ws).array() * R.array()).sum();
}

TEST(MlpGradient, ParametersAndInputsMatchFiniteDifferencesForEveryActivation) {
  for (Activation hidden : kAll) {
    for (Activation out : {Activation::identity, Activation::tanh}) {
      MlpD net = small_net(hidden, out, 11);
      const Eigen::MatrixXd X = random_matrix(5, 9, 21);
      const Eigen::MatrixXd R = random_matrix(3, 9, 22);
      MlpD::Workspace ws;
      net.forward(X, ws);
      net.zero_grad();
      Eigen::MatrixXd dX;
      net.backward(ws, R, &dX);

      const Eigen::VectorXd theta = net.params();
      MlpD probe = net;
      const Eigen::VectorXd fd_theta = fd_gradient(
          [&](const Eigen::VectorXd& t) {
            probe.params() = t;
            return weighted_output(probe, X, R);
          },
          theta);
      EXPECT_LT(rel_error(net.grads(), fd_theta), 1e-6)
          << "param gradient, hidden " << activation_name(hidden) << " out " << activation_name(out);

      const Eigen::VectorXd xflat = Eigen::Map<const Eigen::VectorXd>(X.data(), X.size());
      const Eigen::VectorXd fd_x = fd_gradient(
          [&](const Eigen::VectorXd& xv) {
            return weighted_output(net, Eigen::Map<const Eigen::MatrixXd>(xv.data(), 5, 9), R);
          },
          xflat);
      EXPECT_LT(rel_error(Eigen::Map<const Eigen::VectorXd>(dX.data(), dX.size()), fd_x), 1e-6)
          << "input gradient, hidden " << activation_name(hidden);
    }
  }
}

TEST(MlpGradient, BackwardAccumulatesAndCanSkipParameters) {
  MlpD net = small_net(Activation::tanh, Activation::identity, 5);
  const Eigen::MatrixXd X = random_matrix(5, 4, 1), R = random_matrix(3, 4, 2);
  MlpD::Workspace ws;
  net.forward(X, ws);
  net.zero_grad();
  net.backward(ws, R);
  const Eigen::VectorXd once = net.grads();
  EXPECT_GT(once.norm(), 0.0);
  net.backward(ws, R);
  EXPECT_LT((net.grads() - 2 * once).norm(), 1e-12 * once.norm());
  // grad = nullptr: only dX, parameters untouched.
  Eigen::MatrixXd dX1, dX2;
  net.backward_into(ws, R, nullptr, &dX1);
  EXPECT_LT((net.grads() - 2 * once).norm(), 1e-12 * once.norm());
  net.backward(ws, R, &dX2);
  EXPECT_EQ(dX1, dX2);
}

TEST(MlpGradient, FloatNetworkAgreesWithDoubleReference) {
  // The production float path against the same network evaluated in double.
  Mlp f(MlpSpec::make(62, {64, 32}, 12, Activation::elu));
  Rng rng(3);
  f.init_orthogonal(rng);
  f.bias(0) = random_matrix(64, 1, 4, 0.1).cast<float>();
  const MlpD d = f.cast<double>();
  const Eigen::MatrixXd X = random_matrix(62, 33, 5);
  const Eigen::MatrixXd R = random_matrix(12, 33, 6);
  Mlp::Workspace wf;
  MlpD::Workspace wd;
  const Eigen::MatrixXd yf = f.forward(X.cast<float>(), wf).cast<double>();
  const Eigen::MatrixXd yd = d.forward(X, wd);
  EXPECT_LT((yf - yd).cwiseAbs().maxCoeff(), 1e-5 * (1 + yd.cwiseAbs().maxCoeff()));
  Eigen::MatrixXf dXf;
  Eigen::MatrixXd dXd;
  f.zero_grad();
  f.backward(wf, R.cast<float>(), &dXf);
  MlpD dd = d;
  dd.zero_grad();
  dd.backward(wd, R, &dXd);
  EXPECT_LT(rel_error(f.grads().cast<double>(), dd.grads(), 1e-2), 1e-3);
  EXPECT_LT(rel_error(dXf.cast<double>(), dXd, 1e-2), 1e-3);
}

// ---------------------------------------------------------------- JVP and Fisher

TEST(MlpJvp, MatchesFiniteDifferenceOfForward) {
  for (Activation hidden : kAll) {
    MlpD net = small_net(hidden, Activation::identity, 31);
    const Eigen::MatrixXd X = random_matrix(5, 6, 32);
    const Eigen::VectorXd v = random_matrix(net.num_params(), 1, 33);
    MlpD::Workspace ws;
    net.forward(X, ws);
    const Eigen::MatrixXd jv = net.jvp(ws, v);
    const double h = 1e-6;
    MlpD plus = net, minus = net;
    plus.params() += h * v;
    minus.params() -= h * v;
    MlpD::Workspace wp, wm;
    const Eigen::MatrixXd fd = (plus.forward(X, wp) - minus.forward(X, wm)) / (2 * h);
    EXPECT_LT(rel_error(jv, fd), 1e-6) << activation_name(hidden);
    EXPECT_EQ(ws.jvp_output(), jv);
  }
}

TEST(MlpJvp, IsLinearAndAdjointToBackward) {
  // <J v, R> = <v, Jᵀ R>: forward and reverse mode describe the same Jacobian.
  MlpD net = small_net(Activation::elu, Activation::tanh, 41);
  const Eigen::MatrixXd X = random_matrix(5, 8, 42), R = random_matrix(3, 8, 43);
  const Eigen::VectorXd v = random_matrix(net.num_params(), 1, 44);
  MlpD::Workspace ws;
  net.forward(X, ws);
  const double lhs = (net.jvp(ws, v).array() * R.array()).sum();
  net.zero_grad();
  net.backward(ws, R);
  const double rhs = net.grads().dot(v);
  EXPECT_NEAR(lhs, rhs, 1e-10 * (std::abs(lhs) + 1));
  const Eigen::MatrixXd j2 = net.jvp(ws, 2.5 * v);
  EXPECT_LT((j2 - 2.5 * net.jvp(ws, v)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Fisher, EqualsHessianOfMeanKlByFiniteDifferences) {
  // F v must equal d/dt ∇_φ mean KL(π_old ‖ π_{φ+tv}) at φ = φ_old, where the
  // gradient of the KL is computed with kl_backward + Mlp::backward.
  MlpD net = small_net(Activation::tanh, Activation::identity, 51);
  const Eigen::MatrixXd S = random_matrix(5, 10, 52);
  Eigen::VectorXd log_std(3);
  log_std << -0.3, 0.2, -1.0;
  const Eigen::Index n = net.num_params();
  const Eigen::VectorXd v = random_matrix(n + 3, 1, 53);
  MlpD::Workspace ws;
  const Eigen::MatrixXd mean_old = net.forward(S, ws);
  Eigen::VectorXd fv(n + 3);
  gaussian_fisher_vector_product(net, ws, log_std, v, fv);

  auto kl_grad = [&](const Eigen::VectorXd& phi) {
    MlpD p = net;
    p.params() = phi.head(n);
    const Eigen::VectorXd ls = phi.tail(3);
    MlpD::Workspace w;
    const Eigen::MatrixXd mean_new = p.forward(S, w);
    Eigen::MatrixXd dmean = Eigen::MatrixXd::Zero(3, 10);
    Eigen::VectorXd dls = Eigen::VectorXd::Zero(3);
    const Eigen::RowVectorXd wts = Eigen::RowVectorXd::Constant(10, 1.0 / 10);
    DiagGaussianT<double>::kl_backward(mean_old, log_std, mean_new, ls, wts, dmean, dls);
    p.zero_grad();
    p.backward(w, dmean);
    Eigen::VectorXd g(n + 3);
    g << p.grads(), dls;
    return g;
  };
  Eigen::VectorXd phi(n + 3);
  phi << net.params(), log_std;
  const double h = 1e-5;
  const Eigen::VectorXd hv = (kl_grad(phi + h * v) - kl_grad(phi - h * v)) / (2 * h);
  EXPECT_LT(rel_error(fv, hv), 1e-6);
  // Positive semi-definite, and damping adds damping·v.
  EXPECT_GT(v.dot(fv), 0.0);
  Eigen::VectorXd fvd(n + 3);
  gaussian_fisher_vector_product(net, ws, log_std, v, fvd, 0.1);
  EXPECT_LT((fvd - fv - 0.1 * v).cwiseAbs().maxCoeff(), 1e-12);
}

// ---------------------------------------------------------------- single sample

TEST(MlpSingle, Forward1AndInputGradientMatchBatchedPath) {
  Mlp net(MlpSpec::make(62, {512, 256, 128}, 12, Activation::elu));
  Rng rng(7);
  net.init_orthogonal(rng);
  const Eigen::MatrixXf X = random_matrix(62, 5, 8).cast<float>();
  Mlp::Workspace ws;
  const Eigen::MatrixXf Y = net.forward(X, ws);
  Mlp::SingleWorkspace one(net);
  for (int b = 0; b < 5; ++b) {
    const Eigen::VectorXf y = net.forward1(X.col(b), one);
    EXPECT_LT((y - Y.col(b)).cwiseAbs().maxCoeff(), 1e-5f);
  }
  const Eigen::VectorXf w = random_matrix(12, 1, 9).cast<float>();
  const Eigen::MatrixXf R = w.replicate(1, 5);
  Eigen::MatrixXf dX;
  net.backward_into(ws, R, nullptr, &dX);
  for (int b = 0; b < 5; ++b) {
    const Eigen::VectorXf g = net.input_gradient1(X.col(b), w, one);
    EXPECT_LT((g - dX.col(b)).cwiseAbs().maxCoeff(), 1e-5f * (1 + dX.col(b).cwiseAbs().maxCoeff()));
    EXPECT_EQ(&net.input_gradient1(X.col(b), w, one), &one.input_gradient());
  }
}

TEST(MlpSingle, CriticActionGradientMatchesFiniteDifferences) {
  // Q(s, a) with a scalar output: ∂Q/∂a is the tail of the input gradient.
  MlpD critic(MlpSpec::make(5, {7, 6}, 1, Activation::relu));
  Rng rng(62);
  critic.init_orthogonal(rng, 1.0, 1.0);
  critic.params() += random_matrix(critic.num_params(), 1, 63, 0.1);
  const Eigen::VectorXd x = random_matrix(5, 1, 64);
  MlpD::SingleWorkspace ws(critic);
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(1);
  const Eigen::VectorXd g = critic.input_gradient1(x, w, ws);
  const Eigen::VectorXd fd = fd_gradient(
      [&](const Eigen::VectorXd& xv) {
        MlpD::SingleWorkspace w2(critic);
        return critic.forward1(xv, w2)(0);
      },
      x);
  EXPECT_LT(rel_error(g, fd), 1e-6);
}

TEST(MlpErrors, WrongShapesThrowInvalidArgument) {
  Mlp net(MlpSpec::make(4, {3}, 2, Activation::relu));
  Mlp::Workspace ws;
  EXPECT_THROW(net.forward(Eigen::MatrixXf::Zero(5, 2), ws), std::invalid_argument);
  EXPECT_THROW(net.backward(ws, Eigen::MatrixXf::Zero(2, 2)), std::invalid_argument);  // no forward yet
  net.forward(Eigen::MatrixXf::Zero(4, 2), ws);
  EXPECT_THROW(net.backward(ws, Eigen::MatrixXf::Zero(2, 3)), std::invalid_argument);
  EXPECT_THROW(net.jvp(ws, Eigen::VectorXf::Zero(3)), std::invalid_argument);
  Mlp::SingleWorkspace one(net);
  EXPECT_THROW(net.forward1(Eigen::VectorXf::Zero(3), one), std::invalid_argument);
}

// ---------------------------------------------------------------- threads

TEST(MlpThreads, TwoThreadsGiveTheSameResultsAsOne) {
  Mlp net(MlpSpec::make(62, {128, 64}, 12, Activation::elu));
  Rng rng(71);
  net.init_orthogonal(rng);
  const Eigen::MatrixXf X = random_matrix(62, 1000, 72).cast<float>();
  const Eigen::MatrixXf R = random_matrix(12, 1000, 73).cast<float>();
  const Eigen::VectorXf v = random_matrix(net.num_params(), 1, 74).cast<float>();
  auto run = [&](int threads, Eigen::MatrixXf& y, Eigen::VectorXf& g, Eigen::MatrixXf& dX, Eigen::MatrixXf& jv) {
    set_threads(threads);
    Mlp::Workspace ws;
    y = net.forward(X, ws);
    g = Eigen::VectorXf::Zero(net.num_params());
    net.backward_into(ws, R, g.data(), &dX);
    jv = net.jvp(ws, v);
  };
  Eigen::MatrixXf y1, y2, dX1, dX2, j1, j2;
  Eigen::VectorXf g1, g2;
  run(1, y1, g1, dX1, j1);
  run(2, y2, g2, dX2, j2);
  EXPECT_EQ(threads(), 2);
  EXPECT_EQ(detail::chunks_for(1000), 2);
  EXPECT_EQ(detail::chunks_for(100), 1);
  set_threads(1);
  // Per-sample results are computed the same way; only the gradient sum is
  // split, so allow float rounding there.
  EXPECT_LT((y1 - y2).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT((dX1 - dX2).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT((j1 - j2).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_LT((g1 - g2).cwiseAbs().maxCoeff(), 1e-4f * (1 + g1.cwiseAbs().maxCoeff()));
}

TEST(MlpThreads, ConstNetworkFromManyThreadsWithOwnWorkspaces) {
  Mlp net(MlpSpec::make(16, {64, 32}, 4, Activation::tanh));
  Rng rng(81);
  net.init_orthogonal(rng);
  const Eigen::MatrixXf X = random_matrix(16, 300, 82).cast<float>();
  const Eigen::MatrixXf R = random_matrix(4, 300, 83).cast<float>();
  for (int pool_threads : {1, 2}) {
    set_threads(pool_threads);
    Mlp::Workspace ref_ws;
    const Eigen::MatrixXf ref_y = net.forward(X, ref_ws);
    Eigen::VectorXf ref_g = Eigen::VectorXf::Zero(net.num_params());
    net.backward_into(ref_ws, R, ref_g.data());
    const Mlp& cnet = net;
    std::vector<Eigen::MatrixXf> ys(4);
    std::vector<Eigen::VectorXf> gs(4);
    std::vector<std::thread> th;
    for (int t = 0; t < 4; ++t)
      th.emplace_back([&, t] {
        Mlp::Workspace ws;
        for (int rep = 0; rep < 20; ++rep) {
          ys[size_t(t)] = cnet.forward(X, ws);
          gs[size_t(t)] = Eigen::VectorXf::Zero(cnet.num_params());
          cnet.backward_into(ws, R, gs[size_t(t)].data());
        }
      });
    for (auto& t : th) t.join();
    // Busy pool or not, the same chunks give bit-identical numbers.
    for (int t = 0; t < 4; ++t) {
      EXPECT_EQ(ys[size_t(t)], ref_y) << "thread " << t << " pool " << pool_threads;
      EXPECT_EQ(gs[size_t(t)], ref_g) << "thread " << t << " pool " << pool_threads;
    }
  }
  set_threads(1);
}

// ---------------------------------------------------------------- init

TEST(MlpInit, OrthogonalWithGainAndZeroBias) {
  Mlp net(MlpSpec::make(62, {512, 256}, 12, Activation::elu));
  Rng rng(91);
  net.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  for (int l = 0; l < net.layers(); ++l) {
    const Eigen::MatrixXd w = net.weight(l).cast<double>();
    const double gain = l == net.layers() - 1 ? 0.01 : std::sqrt(2.0);
    // Orthonormal columns (tall) or rows (wide), times the gain.
    const Eigen::MatrixXd gram = w.rows() >= w.cols() ? Eigen::MatrixXd(w.transpose() * w) : Eigen::MatrixXd(w * w.transpose());
    const Eigen::MatrixXd want = gain * gain * Eigen::MatrixXd::Identity(gram.rows(), gram.cols());
    EXPECT_LT((gram - want).cwiseAbs().maxCoeff(), 1e-5 * gain * gain) << "layer " << l;
    EXPECT_EQ(net.bias(l).cwiseAbs().maxCoeff(), 0.0f);
  }
  // Same seed, same weights; another seed, others.
  Mlp a(net.spec()), b(net.spec()), c(net.spec());
  Rng r1(5), r2(5), r3(6);
  a.init_orthogonal(r1);
  b.init_orthogonal(r2);
  c.init_orthogonal(r3);
  EXPECT_EQ(a.params(), b.params());
  EXPECT_NE(a.params(), c.params());
}

TEST(MlpInit, PolyakUpdateMovesTargetTowardSource) {
  Mlp a(MlpSpec::make(3, {4}, 2, Activation::relu)), b(a.spec());
  a.params().setConstant(1.0f);
  b.params().setConstant(3.0f);
  polyak_update(a, b, 0.25f);
  EXPECT_NEAR(a.params().maxCoeff(), 1.5f, 1e-6f);
  EXPECT_NEAR(a.params().minCoeff(), 1.5f, 1e-6f);
}

}  // namespace
}  // namespace s2c::nn
