#include "backend/console/timing.h"

#include <algorithm>
#include <cmath>

namespace s2c::console {

double quantile(std::vector<int64_t>& v, double q) {
  if (v.empty()) return 0;
  size_t k = size_t(std::ceil(q * double(v.size()))) ;
  k = std::clamp<size_t>(k, 1, v.size()) - 1;
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return double(v[k]);
}

void LoopTiming::record(int64_t start_us, int64_t end_us, int64_t deadline_us) {
  ++ticks_;
  if (end_us > deadline_us) ++overruns_;
  recent_.push_back({start_us, end_us - start_us});
  if (last_start_ >= 0) periods_.push_back({start_us, double(start_us - last_start_) - period_us_});
  last_start_ = start_us;
  const int64_t cut = start_us - 1'000'000;
  while (!recent_.empty() && recent_.front().start <= cut) recent_.pop_front();
  while (!periods_.empty() && periods_.front().first <= cut) periods_.pop_front();
}

TimingSummary LoopTiming::summary(int64_t now_us) const {
  TimingSummary s;
  s.ticks = ticks_;
  s.overruns = overruns_;
  const int64_t cut = now_us - 1'000'000;
  scratch_.clear();
  for (const auto& t : recent_)
    if (t.start > cut) scratch_.push_back(t.work);
  if (!scratch_.empty()) {
    s.tick_max_us = double(*std::max_element(scratch_.begin(), scratch_.end()));
    s.tick_p99_us = quantile(scratch_, 0.99);
    s.tick_median_us = quantile(scratch_, 0.5);
  }
  double sum2 = 0;
  int n = 0;
  for (const auto& [t, e] : periods_)
    if (t > cut) {
      sum2 += e * e;
      ++n;
    }
  s.period_jitter_us = n ? std::sqrt(sum2 / n) : 0.0;
  return s;
}

}  // namespace s2c::console
