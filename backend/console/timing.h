// Deadline monitoring of the control loop: per-tick work time, the period
// between tick starts, and overruns, summarized over the last second for
// CONSOLE_STATUS (median, 99th percentile and maximum tick time, the standard
// deviation of the period around its nominal value). Times are passed in
// (microseconds on a monotonic clock), so the arithmetic is testable.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

namespace s2c::console {

struct TimingSummary {
  double tick_median_us = 0, tick_p99_us = 0, tick_max_us = 0;
  double period_jitter_us = 0;  // std of (start_k - start_{k-1}) - period
  int64_t ticks = 0;            // ticks this session
  int64_t overruns = 0;         // ticks that ended after their deadline, and skipped ticks
};

class LoopTiming {
 public:
  explicit LoopTiming(double period_us) : period_us_(period_us) {}
  // One tick: when it started and ended, and its deadline (scheduled start + period).
  void record(int64_t start_us, int64_t end_us, int64_t deadline_us);
  // Ticks the loop skipped because it fell more than a period behind.
  void skipped(int64_t n) { overruns_ += n; }
  TimingSummary summary(int64_t now_us) const;
  double period_us() const { return period_us_; }

 private:
  struct Tick {
    int64_t start, work;
  };
  double period_us_;
  std::deque<Tick> recent_;
  int64_t last_start_ = -1;
  std::deque<std::pair<int64_t, double>> periods_;  // (start, period error)
  int64_t ticks_ = 0, overruns_ = 0;
  mutable std::vector<int64_t> scratch_;
};

// The q-quantile (0..1) of values, nearest rank; 0 for none. Reorders `v`.
double quantile(std::vector<int64_t>& v, double q);

}  // namespace s2c::console
