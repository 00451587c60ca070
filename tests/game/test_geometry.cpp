#include <gtest/gtest.h>

#include "backend/base/rng.h"
#include "backend/game/geometry.h"

using namespace s2c::game;

namespace {
PlacedHull box(double x, double y, double yaw, double hl = 0.5, double hw = 0.25, double off = 0,
               double r = 0) {
  return {{hl, hw, off, r}, {x, y}, yaw};
}
}  // namespace

TEST(Geometry, AxisAlignedGapAndPenetration) {
  // Two 1.0 x 0.5 boxes side by side along x: gap = centre distance - 1.0.
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0), box(1.3, 0, 0)), 0.3, 1e-12);
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0), box(0.8, 0, 0)), -0.2, 1e-12);
  // Overlap along y is smaller than along x: the minimum translation is along y.
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0), box(0.2, 0.45, 0)), -0.05, 1e-12);
  // Symmetric.
  EXPECT_NEAR(hull_signed_distance(box(1.3, 0, 0), box(0, 0, 0)), 0.3, 1e-12);
}

TEST(Geometry, CornerToCornerDistance) {
  // Diagonal: corners at (0.5, 0.25) and (1.5, 1.25): distance sqrt(1 + 1).
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0), box(2.0, 1.5, 0)), std::sqrt(2.0), 1e-12);
}

TEST(Geometry, RotatedBoxAndOffsetAndRadius) {
  // Box B rotated 90 degrees: its half extent along world x is 0.25.
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0), box(1.0, 0, M_PI / 2)), 0.25, 1e-12);
  // Offset moves the hull ahead of the base along the body x axis.
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0, 0.5, 0.25, 0.1), box(1.3, 0, 0)), 0.2, 1e-12);
  // Radii subtract: a disc of radius 0.25 at 1.0 from a box edge at 0.5.
  PlacedHull disc{{0, 0, 0, 0.25}, {1.0, 0}, 0};
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0), disc), 0.25, 1e-12);
  disc.base = {0.6, 0};
  EXPECT_NEAR(hull_signed_distance(box(0, 0, 0), disc), -0.15, 1e-12);
  // Two discs.
  PlacedHull d2{{0, 0, 0, 0.25}, {0.6, 1.0}, 0};
  EXPECT_NEAR(hull_signed_distance(disc, d2), 0.5, 1e-12);
}

TEST(Geometry, SignAgreesWithSampledOverlap) {
  // Sampling check: the sign of the distance agrees with a point-membership test.
  s2c::Rng rng(3);
  auto inside = [](const PlacedHull& h, Vec2 p) {
    Vec2 q = to_body(p - h.centre(), h.yaw);
    return std::fabs(q.x) <= h.hull.half_length && std::fabs(q.y) <= h.hull.half_width;
  };
  for (int trial = 0; trial < 300; ++trial) {
    PlacedHull a = box(0, 0, rng.uniform(-3, 3), 0.3, 0.2);
    PlacedHull b = box(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), rng.uniform(-3, 3), 0.3, 0.2);
    double d = hull_signed_distance(a, b);
    if (std::fabs(d) < 0.02) continue;
    bool any = false;
    for (int i = 0; i <= 40 && !any; ++i)
      for (int j = 0; j <= 40 && !any; ++j) {
        Vec2 p = b.centre() + rotate({-0.3 + 0.6 * i / 40, -0.2 + 0.4 * j / 40}, b.yaw);
        any = inside(a, p);
      }
    EXPECT_EQ(any, d < 0) << "trial " << trial << " d=" << d;
  }
}

TEST(Geometry, RectInsideDistance) {
  EXPECT_NEAR(rect_inside_distance({0, 0}, -2, 2, -1, 1), 1.0, 1e-12);
  EXPECT_NEAR(rect_inside_distance({1.5, 0.2}, -2, 2, -1, 1), 0.5, 1e-12);
  EXPECT_NEAR(rect_inside_distance({2.5, 0}, -2, 2, -1, 1), -0.5, 1e-12);
  EXPECT_NEAR(rect_inside_distance({2.3, 1.4}, -2, 2, -1, 1), -0.5, 1e-12);
}
