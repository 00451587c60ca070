#include "backend/comm/link_health.h"

#include <algorithm>
#include <limits>

namespace s2c::comm {

namespace {
constexpr int64_t kWindowUs = 1'000'000;
// Bound the per-channel history even if a sender floods the channel.
constexpr size_t kMaxRecent = 100'000;

int32_t clamp32(int64_t v) {
  return static_cast<int32_t>(std::min<int64_t>(v, std::numeric_limits<int32_t>::max()));
}
}  // namespace

LinkMonitor::Entry& LinkMonitor::entry(const std::string& channel) {
  auto it = entries_.find(channel);
  if (it == entries_.end()) {
    it = entries_.try_emplace(channel).first;
    it->second.stats.channel = channel;
    order_.push_back(channel);
  }
  return it->second;
}

void LinkMonitor::watch(const std::string& channel) {
  std::lock_guard<std::mutex> lock(mu_);
  entry(channel);
}

void LinkMonitor::prune(std::deque<int64_t>& q, int64_t now_us) {
  while (!q.empty() && q.front() <= now_us - kWindowUs) q.pop_front();
}

double LinkMonitor::rate_of(const std::deque<int64_t>& q, int64_t now_us) {
  // Count (now - 1 s, now]; entries newer than `now` (a caller's clock read
  // before the receive thread's) are not in the window yet.
  int64_t n = 0;
  for (int64_t t : q)
    if (t > now_us - kWindowUs && t <= now_us) ++n;
  return static_cast<double>(n);
}

void LinkMonitor::record(const std::string& channel, Reject why, int64_t now_us) {
  std::lock_guard<std::mutex> lock(mu_);
  Entry& e = entry(channel);
  e.stats.received++;
  switch (why) {
    case Reject::none:
      e.stats.last_accepted_us = now_us;
      e.recent.push_back(now_us);
      prune(e.recent, now_us);
      if (e.recent.size() > kMaxRecent) e.recent.pop_front();
      break;
    case Reject::malformed: e.stats.rejected_malformed++; break;
    case Reject::wrong_type: e.stats.rejected_type++; break;
    case Reject::by_handler: e.stats.rejected_handler++; break;
  }
}

ChannelStats LinkMonitor::stats(const std::string& channel) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(channel);
  if (it == entries_.end()) {
    ChannelStats s;
    s.channel = channel;
    return s;
  }
  return it->second.stats;
}

double LinkMonitor::rate_hz(const std::string& channel, int64_t now_us) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(channel);
  return it == entries_.end() ? 0.0 : rate_of(it->second.recent, now_us);
}

double LinkMonitor::age_ms(const std::string& channel, int64_t now_us) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(channel);
  if (it == entries_.end() || it->second.stats.last_accepted_us < 0) return -1.0;
  return std::max<double>(0.0, static_cast<double>(now_us - it->second.stats.last_accepted_us) / 1e3);
}

std::vector<s2c_lcm::link_health_t> LinkMonitor::snapshot(int64_t now_us) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<s2c_lcm::link_health_t> out;
  out.reserve(order_.size());
  for (const auto& name : order_) {
    const Entry& e = entries_.at(name);
    s2c_lcm::link_health_t h{};
    h.channel = name;
    h.rate_hz = static_cast<float>(rate_of(e.recent, now_us));
    h.age_ms = e.stats.last_accepted_us < 0
                   ? -1.0f
                   : static_cast<float>(
                         std::max<double>(0.0, (now_us - e.stats.last_accepted_us) / 1e3));
    h.received = clamp32(e.stats.received);
    h.rejected = clamp32(e.stats.rejected());
    out.push_back(h);
  }
  return out;
}

}  // namespace s2c::comm
