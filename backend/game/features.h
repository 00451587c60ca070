// Observation blocks shared by every robot model, the simulation and the
// console (written once): field geometry seen by a player, and the opponent
// block of the filter observation (ALGORITHMS.md section 1).
#pragma once

#include <limits>

#include "backend/game/referee.h"
#include "backend/game/rules.h"

namespace s2c::game {

constexpr int kWallDim = 4;
constexpr int kOpponentDim = 8;

// Distances from the ego's trunk centre to the four field edges (+x, -x, +y,
// -y), clamped above at `clamp` (m). Negative outside the field.
void wall_margins(const Rules& r, const PlayerState& ego, double clamp, double* out4);

// [hull distance clamped to d_max, unit direction to the opponent in the ego
// frame (2), closing speed (m/s, > 0 approaching), opponent velocity relative
// to the ego in the ego frame (2), cos and sin of the relative yaw]. Beyond
// `sense_range` the block is blanked to [d, 0, 0, 0, 0, 0, 1, 0].
// `hull_distance`: the players' signed hull distance when the caller already
// has it (the referee computes it every step); NaN: computed here.
void opponent_block(const PlayerState& ego, const PlayerState& opp, double d_max,
                    double sense_range, double* out8,
                    double hull_distance = std::numeric_limits<double>::quiet_NaN());
// The same with the ego's heading axis given (Axis::of(ego.yaw)), for a caller
// that rotates by it too.
void opponent_block(const PlayerState& ego, Axis ego_axis, const PlayerState& opp, double d_max,
                    double sense_range, double* out8, double hull_distance);

}  // namespace s2c::game
