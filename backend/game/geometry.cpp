#include "backend/game/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace s2c::game {
namespace {

using Quad = std::array<Vec2, 4>;

// Corners of the hull's core rectangle; u = (cos yaw, sin yaw) its heading.
Quad corners(const PlacedHull& h, Vec2 u) {
  Vec2 c = h.centre();
  Vec2 ex = u * h.hull.half_length, ey = Vec2{-u.y, u.x} * h.hull.half_width;
  return {c + ex + ey, c - ex + ey, c - ex - ey, c + ex - ey};
}

// Squared distance from point p to segment [a, b].
double point_segment_sq(Vec2 p, Vec2 a, Vec2 b) {
  Vec2 ab = b - a;
  double L2 = ab.dot(ab);
  double t = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  Vec2 d = p - (a + ab * t);
  return d.dot(d);
}

// Interval overlap of two point sets projected on axis n (unit or zero).
double overlap_on(const Quad& a, const Quad& b, Vec2 n) {
  double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
  for (auto& p : a) {
    double d = p.dot(n);
    amin = std::min(amin, d);
    amax = std::max(amax, d);
  }
  for (auto& p : b) {
    double d = p.dot(n);
    bmin = std::min(bmin, d);
    bmax = std::max(bmax, d);
  }
  return std::min(amax, bmax) - std::max(amin, bmin);  // > 0: overlapping on this axis
}

}  // namespace

double hull_signed_distance(const PlacedHull& a, const PlacedHull& b) {
  // (The environment calls this every control step for every game: one
  // sin/cos per body and one square root in all.)
  const Vec2 ua{std::cos(a.yaw), std::sin(a.yaw)}, ub{std::cos(b.yaw), std::sin(b.yaw)};
  Quad qa = corners(a, ua), qb = corners(b, ub);
  double radii = a.hull.radius + b.hull.radius;
  // Separating-axis test on the four edge normals (rectangles: two per body).
  Vec2 axes[4] = {ua, {-ua.y, ua.x}, ub, {-ub.y, ub.x}};
  double min_overlap = std::numeric_limits<double>::infinity();
  bool separated = false;
  for (auto& n : axes) {
    double o = overlap_on(qa, qb, n);
    if (o < 0) separated = true;
    min_overlap = std::min(min_overlap, o);
  }
  // SAT holds for degenerate cores too (segments, points): the edge normals of
  // the proper rectangle and the segment normal are among the four axes.
  if (!separated) return -min_overlap - radii;
  // Separated cores: the distance is attained between a vertex and an edge.
  double d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      d2 = std::min(d2, point_segment_sq(qa[i], qb[j], qb[(j + 1) % 4]));
      d2 = std::min(d2, point_segment_sq(qb[i], qa[j], qa[(j + 1) % 4]));
    }
  return std::sqrt(d2) - radii;
}

double rect_inside_distance(Vec2 p, double xmin, double xmax, double ymin, double ymax) {
  double dx_in = std::min(p.x - xmin, xmax - p.x);
  double dy_in = std::min(p.y - ymin, ymax - p.y);
  if (dx_in >= 0 && dy_in >= 0) return std::min(dx_in, dy_in);
  double ox = std::max(0.0, -dx_in), oy = std::max(0.0, -dy_in);
  return -std::sqrt(ox * ox + oy * oy);
}

}  // namespace s2c::game
