#include "backend/game/features.h"

#include <algorithm>
#include <cmath>

namespace s2c::game {

void wall_margins(const Rules& r, const PlayerState& ego, double clamp, double* out) {
  out[0] = std::min(clamp, r.xmax() - ego.pos.x);
  out[1] = std::min(clamp, ego.pos.x - r.xmin());
  out[2] = std::min(clamp, r.ymax() - ego.pos.y);
  out[3] = std::min(clamp, ego.pos.y - r.ymin());
}

void opponent_block(const PlayerState& ego, const PlayerState& opp, double d_max,
                    double sense_range, double* out, double hull_distance) {
  opponent_block(ego, Axis::of(ego.yaw), opp, d_max, sense_range, out, hull_distance);
}

void opponent_block(const PlayerState& ego, Axis ego_axis, const PlayerState& opp, double d_max,
                    double sense_range, double* out, double hull_distance) {
  const double d = std::isfinite(hull_distance) ? hull_distance
                                                : hull_signed_distance(ego.placed(), opp.placed());
  out[0] = std::min(d, d_max);
  if (d > sense_range) {
    out[1] = out[2] = out[3] = out[4] = out[5] = 0.0;
    out[6] = 1.0;
    out[7] = 0.0;
    return;
  }
  Vec2 rel = opp.pos - ego.pos;
  double n = rel.norm();
  Vec2 dir = n > 1e-9 ? to_body(rel * (1.0 / n), ego_axis) : Vec2{1, 0};
  out[1] = dir.x;
  out[2] = dir.y;
  out[3] = closing_speed(ego, opp) + closing_speed(opp, ego);
  Vec2 rv = to_body(opp.vel - ego.vel, ego_axis);
  out[4] = rv.x;
  out[5] = rv.y;
  double dy = wrap_angle(opp.yaw - ego.yaw);
  out[6] = std::cos(dy);
  out[7] = std::sin(dy);
}

}  // namespace s2c::game
