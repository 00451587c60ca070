// Velocity-response identification (backend/trial/response.h): the model's
// step response by hand, the fit recovering a known dead time and lag from
// noisy samples of an independently integrated response, and body-frame
// velocities from tracker poses on a circle across the heading wrap.
#include <gtest/gtest.h>

#include <cmath>

#include "backend/base/rng.h"
#include "backend/trial/response.h"

using namespace s2c;
using namespace s2c::trial;

namespace {

// y' = (u(t - L) - y) / tau integrated with 0.1 ms Euler steps (not the
// fit's exact discretization), sampled every `period`, plus Gaussian noise.
ResponseSegment synthetic(double L, double tau, double noise, uint64_t seed) {
  ResponseSegment s;
  // A feint-like command: steps every 0.7 s among levels, 50 Hz.
  const double levels[] = {0.0, 0.8, -0.4, 0.5, 0.8, 0.0, -0.5, 0.3};
  for (int k = 0; k < 8 * 35; ++k) s.cmd.push_back({0.02 * k, levels[(k / 35) % 8]});
  Rng rng(seed);
  double y = 0, t = 0;
  const double h = 1e-4, period = 0.01;
  double next = 0;
  size_t j = 0;
  while (t < s.cmd.back().t) {
    const double td = t - L;
    while (j + 1 < s.cmd.size() && s.cmd[j + 1].t <= td) ++j;
    const double u = td < 0 ? 0.0 : s.cmd[j].v;
    if (t >= next - 1e-12) {
      s.meas.push_back({t, y + noise * rng.normal()});
      next += period;
    }
    y += h * (u - y) / tau;
    t += h;
  }
  return s;
}

}  // namespace

TEST(Response, StepResponseOfTheModelByHand) {
  ResponseSegment s;
  s.cmd = {{0.0, 0.0}, {0.5, 1.0}};
  for (int k = 0; k <= 200; ++k) s.meas.push_back({0.01 * k, 0.0});
  const auto y = simulate_fopdt(s, 0.1, 0.2, 0.005);
  ASSERT_EQ(y.size(), s.meas.size());
  // The step reaches the output at 0.5 + L = 0.6 s (to within one 5 ms
  // simulation step, hence the tolerances: dt / tau * e^-1 ~ 0.01).
  EXPECT_EQ(y[59], 0.0);                           // t = 0.59: not yet
  EXPECT_NEAR(y[80], 1 - std::exp(-1.0), 0.01);    // one tau after it arrived
  EXPECT_NEAR(y[100], 1 - std::exp(-2.0), 0.005);
  EXPECT_NEAR(y[200], 1 - std::exp(-7.0), 1e-3);
}

TEST(Response, FitRecoversDeadTimeAndLagFromNoisySamples) {
  for (auto [L, tau] : {std::pair{0.08, 0.15}, std::pair{0.2, 0.4}, std::pair{0.0, 0.05}}) {
    SCOPED_TRACE(std::to_string(L) + " " + std::to_string(tau));
    std::vector<ResponseSegment> segs = {synthetic(L, tau, 0.03, 1), synthetic(L, tau, 0.03, 2)};
    FopdtFit f = fit_fopdt(segs);
    ASSERT_TRUE(f.ok);
    EXPECT_NEAR(f.latency_s, L, 0.011);
    EXPECT_NEAR(f.tau_s, tau, 0.021);
    EXPECT_NEAR(f.rms, 0.03, 0.006) << "the residual is the noise";
    EXPECT_GT(f.rms_hold, 2 * f.rms) << "the command alone explains the response worse";
    EXPECT_NEAR(f.cmd_range, 1.3, 1e-12);
    EXPECT_EQ(f.samples, int64_t(segs[0].meas.size() + segs[1].meas.size()));
  }
  EXPECT_FALSE(fit_fopdt({}).ok);
}

TEST(Response, BodyVelocitiesOnACircleAcrossTheHeadingWrap) {
  // Forward 0.6 m/s, turning 0.5 rad/s, heading from 2.5 rad past pi.
  const double v = 0.6, w = 0.5, r = v / w, yaw0 = 2.5;
  std::vector<PlanarPose> p;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.005 * k, yaw = yaw0 + w * t;
    PlanarPose q;
    q.t = t;
    q.x = r * (std::sin(yaw) - std::sin(yaw0));
    q.y = -r * (std::cos(yaw) - std::cos(yaw0));
    q.yaw = std::remainder(yaw, 2 * M_PI);
    p.push_back(q);
  }
  const auto bv = body_velocities(p, 0.05);
  ASSERT_GT(bv.size(), 350u);
  EXPECT_NEAR(bv.front().t, 0.05, 1e-9);
  for (const auto& b : bv) {
    EXPECT_NEAR(b.forward, v, 1e-3);
    EXPECT_NEAR(b.lateral, 0.0, 1e-9 + 1e-3);
    EXPECT_NEAR(b.yaw_rate, w, 1e-9);
  }
}
