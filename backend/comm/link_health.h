// Per-channel link health: how many messages arrived on each input channel,
// how many were rejected and why, the accepted rate over the last second and
// the age of the last accepted message, as s2c_lcm::link_health_t for
// CONSOLE_STATUS. Times are passed in (microseconds on any monotonic clock),
// so the arithmetic is testable without sleeping; Bus feeds it steady-clock time.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "backend/comm/messages.h"

namespace s2c::comm {

enum class Reject { none, malformed, wrong_type, by_handler };

struct ChannelStats {
  std::string channel;
  int64_t received = 0;            // every message that arrived, good or bad
  int64_t rejected_malformed = 0;  // did not decode (truncated, garbage, bad lengths)
  int64_t rejected_type = 0;       // fingerprint of another message type
  int64_t rejected_handler = 0;    // decoded, but the handler refused it (session, HMAC, range)
  int64_t last_accepted_us = -1;   // monotonic time of the last accepted message; -1 never
  int64_t rejected() const { return rejected_malformed + rejected_type + rejected_handler; }
  int64_t accepted() const { return received - rejected(); }
};

// Thread-safe: the receive thread records, the console loop snapshots.
class LinkMonitor {
 public:
  // Makes `channel` appear in snapshots before its first message (age -1).
  void watch(const std::string& channel);
  void record(const std::string& channel, Reject why, int64_t now_us);

  ChannelStats stats(const std::string& channel) const;
  // Accepted messages with a time in (now - 1 s, now].
  double rate_hz(const std::string& channel, int64_t now_us) const;
  // Milliseconds since the last accepted message; -1 when none yet.
  double age_ms(const std::string& channel, int64_t now_us) const;
  // One entry per channel, in the order channels were first watched or seen.
  std::vector<s2c_lcm::link_health_t> snapshot(int64_t now_us) const;

 private:
  struct Entry {
    ChannelStats stats;
    std::deque<int64_t> recent;  // accepted-message times within the last second
  };
  Entry& entry(const std::string& channel);  // lock held
  static void prune(std::deque<int64_t>& q, int64_t now_us);
  static double rate_of(const std::deque<int64_t>& q, int64_t now_us);

  mutable std::mutex mu_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;
};

}  // namespace s2c::comm
