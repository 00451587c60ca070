// The run loop of the commands that serve the bus to remote clients
// (`s2c lcm relay`, `s2c foxglove`): handles the bus until Ctrl-C / SIGTERM
// or `seconds` (0: no limit), calling status("status") every `status_s`
// seconds (0: never).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>

#include "app/stop_signal.h"
#include "backend/comm/bus.h"

namespace s2c::app {

inline void serve_bus(comm::Bus& bus, double seconds, double status_s, const std::function<void(const char*)>& status) {
  StopOnSignal stop;
  auto now_us = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const int64_t start = now_us();
  const int64_t deadline = seconds > 0 ? start + int64_t(seconds * 1e6) : INT64_MAX;
  int64_t next_status = status_s > 0 ? start + int64_t(status_s * 1e6) : INT64_MAX;
  while (!stop.flag().load()) {
    const int64_t now = now_us();
    if (now >= deadline) break;
    bus.handle(int(std::clamp<int64_t>((deadline - now) / 1000, 1, 100)));
    if (now_us() >= next_status) {
      status("status");
      next_status += int64_t(status_s * 1e6);
    }
  }
}

}  // namespace s2c::app
