// SIGINT and SIGTERM stop the long-running commands (console, twin,
// go2-bridge, go2-sim-port) cleanly: while a StopOnSignal lives, either
// signal sets its flag, which the command's run loop polls; the default
// handlers come back when it goes out of scope (also on an exception).
#pragma once

#include <atomic>
#include <csignal>

namespace s2c::app {

class StopOnSignal {
 public:
  StopOnSignal() {
    flag_().store(false);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
  }
  ~StopOnSignal() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  std::atomic<bool>& flag() { return flag_(); }

 private:
  static std::atomic<bool>& flag_() {
    static std::atomic<bool> f{false};
    return f;
  }
  static void on_signal(int) { flag_().store(true); }
};

}  // namespace s2c::app
