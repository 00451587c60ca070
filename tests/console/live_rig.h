// Helpers for the process-level console tests over udpm:// (inside
// tests/tools/lcm-netns): a child `s2c` process with its stdout and stderr in
// files, and an observer that plays the UI — it keeps every ROBOT_CMD,
// ROUND_EVENT, CONSOLE_STATUS and TRIAL_STATE the console publishes with its
// arrival time (steady clock, µs), and sends raw operator commands.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "backend/comm/bus.h"

extern char** environ;

namespace s2c::test::live {

namespace fs = std::filesystem;

inline int64_t mono_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline fs::path temp_dir(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = fs::temp_directory_path() /
           (prefix + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Printable excerpt of untrusted output (for failure messages).
inline std::string printable(const std::string& s, size_t max = 4000) {
  std::string o;
  for (unsigned char c : s.substr(s.size() > max ? s.size() - max : 0)) {
    if (c == '\n' || (c >= 0x20 && c < 0x7f)) o += char(c);
    else o += "\\x" + std::string(1, "0123456789abcdef"[c >> 4]) + "0123456789abcdef"[c & 15];
  }
  return o;
}

// A child `s2c` process (S2C_EXE) with stdout and stderr in their own files.
struct Child {
  pid_t pid = -1;
  std::string out_path, err_path;
  Child(const std::vector<std::string>& args, const std::string& base) : out_path(base + ".out"), err_path(base + ".err") {
    std::vector<std::string> a = {S2C_EXE};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool alive() const { return pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == 0; }
  // Signals (0: only waits) and waits; the exit code, 128 + signal when killed.
  int stop(int sig, double timeout_s = 20) {
    if (pid <= 0) return -1;
    if (sig) ::kill(pid, sig);
    int st = 0;
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (::waitpid(pid, &st, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &st, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  std::string out() const { return slurp(out_path); }
  std::string err() const { return slurp(err_path); }
};

// Runs `s2c ARGS` to completion (for `s2c ctl`); its exit code.
inline int run_s2c(const std::vector<std::string>& args, const std::string& base, double timeout_s = 30) {
  Child c(args, base);
  return c.stop(0, timeout_s);
}

// The UI side: everything the console publishes, with arrival times.
class Observer {
 public:
  template <class T>
  struct At {
    int64_t t;  // mono_us() on arrival
    T m;
  };

  explicit Observer(const std::string& url) : bus_(url) {
    bus_.subscribe<s2c_lcm::robot_cmd_t>(comm::channel::kRobotCmd,
                                         [this](const s2c_lcm::robot_cmd_t& m, const comm::MessageInfo&) {
                                           std::lock_guard<std::mutex> l(mu_);
                                           cmds_.push_back({mono_us(), m});
                                         });
    bus_.subscribe<s2c_lcm::round_event_t>(comm::channel::kRoundEvent,
                                           [this](const s2c_lcm::round_event_t& m, const comm::MessageInfo&) {
                                             std::lock_guard<std::mutex> l(mu_);
                                             events_.push_back({mono_us(), m});
                                           });
    bus_.subscribe<s2c_lcm::console_status_t>(
        comm::channel::kConsoleStatus, [this](const s2c_lcm::console_status_t& m, const comm::MessageInfo&) {
          std::lock_guard<std::mutex> l(mu_);
          statuses_.push_back({mono_us(), m});
        });
    bus_.subscribe<s2c_lcm::trial_state_t>(comm::channel::kTrialState,
                                           [this](const s2c_lcm::trial_state_t& m, const comm::MessageInfo&) {
                                             std::lock_guard<std::mutex> l(mu_);
                                             // Only what the tests read, to keep memory small.
                                             State s;
                                             s.phase = m.phase;
                                             s.round_id = m.round_id;
                                             s.robot_speed = std::hypot(m.robot.velocity[0], m.robot.velocity[1]);
                                             s.human_speed = std::hypot(m.human.velocity[0], m.human.velocity[1]);
                                             states_.push_back({mono_us(), s});
                                           });
    bus_.start_receive_thread();
  }
  ~Observer() { bus_.stop_receive_thread(); }

  struct State {
    int8_t phase = 0;
    int32_t round_id = 0;
    double robot_speed = 0, human_speed = 0;
  };

  comm::Bus& bus() { return bus_; }
  std::vector<At<s2c_lcm::robot_cmd_t>> cmds() {
    std::lock_guard<std::mutex> l(mu_);
    return cmds_;
  }
  std::vector<At<s2c_lcm::round_event_t>> events() {
    std::lock_guard<std::mutex> l(mu_);
    return events_;
  }
  std::vector<At<s2c_lcm::console_status_t>> statuses() {
    std::lock_guard<std::mutex> l(mu_);
    return statuses_;
  }
  std::vector<At<State>> states() {
    std::lock_guard<std::mutex> l(mu_);
    return states_;
  }
  std::optional<s2c_lcm::console_status_t> last_status() {
    std::lock_guard<std::mutex> l(mu_);
    if (statuses_.empty()) return std::nullopt;
    return statuses_.back().m;
  }
  int64_t session() {
    auto s = last_status();
    return s ? s->session_id : 0;
  }
  // The first event of `kind` that arrived after `after_us`.
  std::optional<At<s2c_lcm::round_event_t>> event_after(int8_t kind, int64_t after_us) {
    std::lock_guard<std::mutex> l(mu_);
    for (const auto& e : events_)
      if (e.m.kind == kind && e.t > after_us) return e;
    return std::nullopt;
  }
  // Robot and both trackers fresh in the console's link health.
  bool links_fresh() {
    auto s = last_status();
    if (!s) return false;
    int fresh = 0;
    for (const auto& k : s->links)
      if ((k.channel == comm::channel::kRobotState || k.channel == comm::channel::kTrackerPose) &&
          k.age_ms >= 0 && k.age_ms < 100)
        ++fresh;
    return fresh == 2;
  }
  // Messages of a kind per second over [from, to) (µs, mono_us()).
  template <class V>
  static double rate(const V& v, int64_t from, int64_t to) {
    int64_t n = 0;
    for (const auto& x : v) n += x.t >= from && x.t < to;
    return to > from ? double(n) / (double(to - from) * 1e-6) : 0.0;
  }

 private:
  comm::Bus bus_;
  std::mutex mu_;
  std::vector<At<s2c_lcm::robot_cmd_t>> cmds_;
  std::vector<At<s2c_lcm::round_event_t>> events_;
  std::vector<At<s2c_lcm::console_status_t>> statuses_;
  std::vector<At<State>> states_;
};

}  // namespace s2c::test::live
