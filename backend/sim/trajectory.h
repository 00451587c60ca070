// Trajectory CSV files: one row per control step of a game, the format of
// `s2c sim --record`, read back by `s2c render --trajectory` (ui/replay.h).
// Columns: episode, step, t; per player x, y, yaw, vx, vy, cos_tilt, height,
// g_solo, g_coupled, g_total; hull_distance; executed actions a<p>_<k>;
// event (the cause, on the row that ends an episode, whose state fields are
// empty); per player orientation qw..qz and joint angles j<k>; game, p0_model,
// p1_model; and, when filter columns are on, player 0's filter decision
// p0_filter_mode, p0_q_hat, p0_value, p0_threshold, p0_correction.
#pragma once

#include <memory>
#include <string>

#include "backend/base/csv.h"
#include "backend/sim/env.h"

namespace s2c::sim {

struct FilterColumns {
  int mode = 0;
  double q_hat = 0, value = 0, threshold = 0, correction = 0;
};

class TrajectoryCsv {
 public:
  // Replaces `path`.
  TrajectoryCsv(const std::string& path, const World& world, bool filter_columns);
  // The state after a step, with the actions that were executed.
  void step(int episode, const Env& env, const float* executed0, const float* executed1,
            const FilterColumns* filter = nullptr);
  // The row that ends an episode.
  void end(int episode, const EpisodeSummary& s);
  const std::string& path() const { return path_; }

 private:
  const World& world_;
  std::string path_;
  bool filter_;
  std::unique_ptr<CsvAppender> out_;
};

}  // namespace s2c::sim
