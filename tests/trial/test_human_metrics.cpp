// Human peak speed / acceleration from synthetic tracker tracks with known
// peaks, irregular sampling, noise, dropouts, gaps and glitches.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "backend/base/rng.h"
#include "backend/trial/human_metrics.h"

using namespace s2c;
using namespace s2c::trial;

namespace {

struct Truth {
  double x, y;
};

// Samples `f` from t0 to t1 at ~90 Hz with +-3 ms jitter, Gaussian position
// noise and `drop` probability of an invalid (lost-tracking) sample.
std::vector<TrackSample> sample_track(const std::function<Truth(double)>& f, double t0, double t1,
                                      double noise, double drop, uint64_t seed) {
  Rng rng(seed);
  std::vector<TrackSample> out;
  double t = t0;
  while (t <= t1) {
    Truth p = f(t);
    TrackSample s{t, p.x + noise * rng.normal(), p.y + noise * rng.normal(), true};
    if (rng.uniform() < drop) s.valid = false;
    out.push_back(s);
    t += 1.0 / 90.0 + 0.003 * (2 * rng.uniform() - 1);
  }
  return out;
}

double rel_err(double got, double want) { return std::abs(got - want) / want; }

}  // namespace

TEST(HumanMetrics, SinusoidPeaksWithNoiseDropoutsAndGlitches) {
  // x = A sin(w t): peak speed A w = 2.0 m/s, peak acceleration A w^2 = 5.0 m/s^2.
  const double A = 0.8, w = 2.5;
  auto track = sample_track([&](double t) { return Truth{A * std::sin(w * t), 0.3}; }, 0, 6,
                            0.005, 0.1, 1);
  // A 0.2 s occlusion and three single-sample glitches of half a metre.
  track.erase(std::remove_if(track.begin(), track.end(),
                             [](const TrackSample& s) { return s.t > 3.0 && s.t < 3.2; }),
              track.end());
  for (size_t i : {100u, 250u, 400u}) track[i].x += 0.5;

  SmoothedTrack s = smooth_track(track);
  EXPECT_GE(s.outliers, 3);
  EXPECT_EQ(s.segments, 1);
  HumanPeaks h = peaks(s);
  ASSERT_TRUE(h.valid());
  EXPECT_LT(rel_err(h.hps, 2.0), 0.05) << "HPS " << h.hps;
  EXPECT_LT(rel_err(h.hpa, 5.0), 0.10) << "HPA " << h.hpa;
}

TEST(HumanMetrics, TrapezoidalSprintAlongADiagonal) {
  // Speed along (0.6, 0.8): +4 m/s^2 for 0.6 s to 2.4 m/s, 1 s cruise, -3 m/s^2
  // for 0.8 s, then standing. Peaks: 2.4 m/s and 4 m/s^2.
  auto dist = [](double t) {
    if (t < 0.5) return 0.0;
    double u = t - 0.5;
    if (u < 0.6) return 2.0 * u * u;
    double d1 = 2.0 * 0.36;
    u -= 0.6;
    if (u < 1.0) return d1 + 2.4 * u;
    double d2 = d1 + 2.4;
    u -= 1.0;
    if (u < 0.8) return d2 + 2.4 * u - 1.5 * u * u;
    return d2 + 2.4 * 0.8 - 1.5 * 0.64;
  };
  auto track = sample_track([&](double t) { return Truth{-2 + 0.6 * dist(t), -1 + 0.8 * dist(t)}; },
                            0, 4.5, 0.005, 0.05, 2);
  HumanPeaks h = human_peaks(track);
  ASSERT_TRUE(h.valid());
  EXPECT_LT(rel_err(h.hps, 2.4), 0.05) << "HPS " << h.hps;
  // Acceleration jumps from 0 to 4 m/s^2 in no time here, which no smoother
  // can follow exactly; a real body's acceleration ramps.
  EXPECT_LT(rel_err(h.hpa, 4.0), 0.20) << "HPA " << h.hpa;
}

TEST(HumanMetrics, StandingStillGivesNoPeaksFromNoise) {
  auto track = sample_track([](double) { return Truth{1.0, -0.5}; }, 0, 5, 0.01, 0.1, 3);
  HumanPeaks h = human_peaks(track);
  ASSERT_TRUE(h.valid());
  EXPECT_LT(h.hps, 0.15);
  EXPECT_LT(h.hpa, 1.0);
}

TEST(HumanMetrics, AGapRestartsTheFilterInsteadOfInventingSpeed) {
  // Walking at 1 m/s, then the tracker is lost for 0.6 s and comes back 3 m
  // away (5 m/s if it were believed), then walks on at 1 m/s.
  auto a = sample_track([](double t) { return Truth{t, 0}; }, 0, 2, 0.005, 0, 4);
  auto b = sample_track([](double t) { return Truth{t + 3.0, 0}; }, 2.6, 4.6, 0.005, 0, 5);
  a.insert(a.end(), b.begin(), b.end());
  SmoothedTrack s = smooth_track(a);
  EXPECT_EQ(s.segments, 2);
  HumanPeaks h = peaks(s);
  EXPECT_LT(rel_err(h.hps, 1.0), 0.1) << "HPS " << h.hps;
}

TEST(HumanMetrics, OrderOfSamplesDoesNotMatter) {
  auto track = sample_track([](double t) { return Truth{std::sin(2 * t), std::cos(t)}; }, 0, 3,
                            0.005, 0, 6);
  auto shuffled = track;
  Rng rng(9);
  for (size_t i = shuffled.size() - 1; i > 0; --i)
    std::swap(shuffled[i], shuffled[rng.next() % (i + 1)]);
  shuffled.push_back(shuffled.front());  // a repeated time is dropped
  HumanPeaks a = human_peaks(track), b = human_peaks(shuffled);
  EXPECT_DOUBLE_EQ(a.hps, b.hps);
  EXPECT_DOUBLE_EQ(a.hpa, b.hpa);
  EXPECT_EQ(smooth_track(shuffled).dropped, 1);
}

TEST(HumanMetrics, NothingUsableGivesNoPeaks) {
  EXPECT_FALSE(human_peaks({}).valid());
  std::vector<TrackSample> lost = {{0, 0, 0, false}, {0.1, 1, 1, false}};
  HumanPeaks h = human_peaks(lost);
  EXPECT_FALSE(h.valid());
  EXPECT_TRUE(std::isnan(h.hps));
  // Too short a segment (0.1 s) is not trusted either.
  std::vector<TrackSample> blip;
  for (int i = 0; i < 10; ++i) blip.push_back({i * 0.011, i * 0.01, 0, true});
  EXPECT_FALSE(human_peaks(blip).valid());
  std::vector<TrackSample> nan = {{0, NAN, 0, true}};
  EXPECT_EQ(smooth_track(nan).dropped, 1);
}

TEST(HumanMetrics, OnlineFilterFollowsAndKeepsRunningPeaks) {
  const double A = 0.8, w = 2.5;  // peaks 2.0 m/s and 5.0 m/s^2
  auto track = sample_track([&](double t) { return Truth{A * std::sin(w * t), 0}; }, 0, 6, 0.005,
                            0.1, 7);
  HumanKinematics k;
  double worst = 0;
  for (const auto& s : track) {
    k.update(s);
    if (s.valid && s.t > 0.5)
      worst = std::max(worst, std::abs(k.speed() - std::abs(A * w * std::cos(w * s.t))));
  }
  EXPECT_TRUE(k.initialized());
  EXPECT_LT(worst, 0.35) << "live speed error";
  // The causal filter is for the live display; it is looser than the smoother.
  EXPECT_LT(rel_err(k.peak_speed(), 2.0), 0.15) << k.peak_speed();
  EXPECT_LT(rel_err(k.peak_accel(), 5.0), 0.40) << k.peak_accel();
  EXPECT_FALSE(k.update({1.0, 0, 0, true}));  // time went backwards
  k.reset();
  EXPECT_FALSE(k.initialized());
  EXPECT_EQ(k.peak_speed(), 0.0);
}

TEST(HumanMetrics, ParamsAreAConfigSection) {
  KinematicsParams p;
  config::apply_overrides({"jerk_psd=40", "max_gap_s=0.5"}, p);
  EXPECT_DOUBLE_EQ(p.jerk_psd, 40.0);
  EXPECT_DOUBLE_EQ(p.max_gap_s, 0.5);
  EXPECT_THROW(config::apply_overrides({"jerk_psd=-1"}, p), InputError);
  EXPECT_THROW(config::apply_overrides({"no_such_key=1"}, p), InputError);
}
