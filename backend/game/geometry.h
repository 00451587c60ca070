// Planar geometry of the touchdown game: vectors, player hulls (rounded
// rectangles in the body frame) and exact signed distances between them.
#pragma once

#include <cmath>

namespace s2c::game {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double dot(Vec2 o) const { return x * o.x + y * o.y; }
  double cross(Vec2 o) const { return x * o.y - y * o.x; }
  double norm() const { return std::sqrt(x * x + y * y); }  // (hypot is 4x slower; no overflow here)
};

// A heading's cosine and sine, for code that rotates by one heading several
// times (one sin/cos instead of one per rotation). The rotations below give
// the same bits with a yaw or with its Axis: cos(-y) = cos(y) and
// sin(-y) = -sin(y) exactly.
struct Axis {
  double c = 1, s = 0;
  static Axis of(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }
};
inline Vec2 rotate(Vec2 v, Axis a) { return {a.c * v.x - a.s * v.y, a.s * v.x + a.c * v.y}; }
inline Vec2 rotate(Vec2 v, double yaw) { return rotate(v, Axis::of(yaw)); }
// World vector expressed in a frame rotated by `yaw` (the inverse rotation).
inline Vec2 to_body(Vec2 v, Axis a) { return {a.c * v.x + a.s * v.y, -a.s * v.x + a.c * v.y}; }
inline Vec2 to_body(Vec2 v, double yaw) { return to_body(v, Axis::of(yaw)); }
inline double wrap_angle(double a) { return std::remainder(a, 2.0 * M_PI); }

// A player's footprint: a rectangle of half extents (half_length along the
// body x axis, half_width along y) centred `offset` metres ahead of the base,
// grown by `radius` in every direction (radius with zero extents: a disc).
struct Hull {
  double half_length = 0.29;
  double half_width = 0.193;
  double offset = 0.05;
  double radius = 0.0;
};

// Where a hull is: base position and yaw.
struct PlacedHull {
  Hull hull;
  Vec2 base;
  double yaw = 0;
  Vec2 centre() const { return base + rotate({hull.offset, 0}, yaw); }
};

// Signed distance between two placed hulls: the gap when apart (> 0), minus the
// penetration depth (minimum translation distance) when they overlap (< 0).
// Exact for rounded rectangles (separating-axis theorem on the cores, minus radii).
double hull_signed_distance(const PlacedHull& a, const PlacedHull& b);

// Signed distance from a point to the boundary of an axis-aligned rectangle
// [xmin, xmax] x [ymin, ymax]: positive inside, negative outside.
double rect_inside_distance(Vec2 p, double xmin, double xmax, double ymin, double ymax);

}  // namespace s2c::game
