// Training curves: one CSV log per (method, seed) training run, read and
// averaged over seeds for the report's training-curve figure.
//
// A log has a header and at least the columns
//   iteration,env_steps,mean_return,win_rate,safe_rate
// in any order (other columns are ignored); an empty or "nan" value is a
// missing value. find_training_curves(DIR) finds the logs of a training folder
// laid out as DIR/<method>/seed<K>.csv or DIR/<method>/seed<K>/train.csv.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "training/eval/aggregate.h"

namespace s2c::eval {

struct CurvePoint {
  int64_t iteration = 0;
  double env_steps = 0;
  double mean_return = kNaN, win_rate = kNaN, safe_rate = kNaN;
};

struct TrainingCurve {
  std::string method;
  int seed = 0;
  std::string path;  // where it was read from (messages)
  std::vector<CurvePoint> points;
};

const std::vector<std::string>& curve_columns();  // the required columns
TrainingCurve parse_training_curve(const std::string& text, const std::string& where,
                                   const std::string& method, int seed);
TrainingCurve read_training_curve(const std::string& path, const std::string& method, int seed);
// Sorted by (method, seed). Throws InputError when DIR is not a folder.
std::vector<TrainingCurve> find_training_curves(const std::string& dir);

// A method's curves on one env_steps grid: each seed linearly interpolated at
// `points` evenly spaced env_steps over the range every seed covers (over the
// union of ranges when they do not overlap; then a grid point averages the
// seeds that cover it), then mean ± std over seeds.
struct CurveBand {
  std::string method;
  int seeds = 0;
  std::vector<double> env_steps;
  std::vector<MeanStd> win_rate, safe_rate, mean_return;
};
std::vector<CurveBand> curve_bands(const std::vector<TrainingCurve>& curves, int points = 100);

}  // namespace s2c::eval
