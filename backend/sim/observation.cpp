#include "backend/sim/observation.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "backend/game/features.h"

namespace s2c::sim {

void build_policy_obs(const ObsInput& in, float* out) {
  const RobotModel& r = *in.robot;
  const game::PlayerState& e = in.ego->planar;
  const game::Axis axis = game::Axis::of(e.yaw);  // one sin/cos for the four uses below
  double buf[64];
  int n = 0;
  r.policy_proprio(*in.ego, buf);
  for (int i = 0; i < r.policy_proprio_dim(); ++i) out[n++] = float(buf[i]);
  for (int i = 0; i < r.action_dim(); ++i) out[n++] = float(in.action[i]);
  out[n++] = float(e.pos.x);
  out[n++] = float(e.pos.y);
  out[n++] = float(axis.c);
  out[n++] = float(axis.s);
  out[n++] = float(in.rules->distance_to_goal(in.player, e.pos));
  out[n++] = float(in.time_left_frac);
  // Unclamped: a clamped margin is constant for most of the field and its
  // running variance near zero, so the first time it moves the normalized
  // input would jump by many standard deviations.
  game::wall_margins(*in.rules, e, 1e30, buf);
  for (int i = 0; i < game::kWallDim; ++i) out[n++] = float(buf[i]);
  game::opponent_block(e, axis, *in.opp, in.cfg->opponent_dmax, 1e30, buf, in.hull_distance);
  for (int i = 0; i < game::kOpponentDim; ++i) out[n++] = float(buf[i]);
  game::Vec2 rel = game::to_body(in.opp->pos - e.pos, axis);
  out[n++] = float(rel.x);
  out[n++] = float(rel.y);
  out[n++] = float(in.rules->distance_to_goal(1 - in.player, in.opp->pos));
}

void build_filter_obs(const ObsInput& in, float* out) {
  const RobotModel& r = *in.robot;
  const game::PlayerState& e = in.ego->planar;
  const game::Axis axis = game::Axis::of(e.yaw);
  double buf[64];
  int n = 0;
  r.filter_proprio(*in.ego, buf);
  for (int i = 0; i < r.filter_proprio_dim(); ++i) out[n++] = float(buf[i]);
  for (int i = 0; i < r.action_dim(); ++i) out[n++] = float(in.action[i]);
  game::wall_margins(*in.rules, e, in.cfg->wall_clamp, buf);
  for (int i = 0; i < game::kWallDim; ++i) out[n++] = float(buf[i]);
  out[n++] = float(axis.c);
  out[n++] = float(axis.s);
  game::opponent_block(e, axis, *in.opp, in.cfg->opponent_dmax, in.cfg->filter_sense_range, buf,
                       in.hull_distance);
  for (int i = 0; i < game::kOpponentDim; ++i) out[n++] = float(buf[i]);
  if (!in.closing_ema)
    throw std::invalid_argument("build_filter_obs: the referee's closing-speed EMAs are required");
  out[n++] = float((*in.closing_ema)[size_t(in.player)]);
  out[n++] = float((*in.closing_ema)[size_t(1 - in.player)]);
}

}  // namespace s2c::sim
