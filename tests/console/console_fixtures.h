// Helpers for the console tests: a per-test folder, a quick config (planar
// robot, short rounds), an in-process console + twin on one memq:// bus, and
// a recorder that plays the UI: it keeps what the console publishes and
// sends operator commands with the announced session id.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/config.h"
#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "backend/console/console.h"
#include "backend/trial/store.h"
#include "hardware/twin/twin.h"

namespace s2c::console::testing {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

inline fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = fs::temp_directory_path() / ("s2c_console_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Short asymmetric rounds with a planar robot (fast to simulate).
inline app::Config quick_config() {
  app::Config c;
  c.game.variant = "asymmetric";
  c.game.episode_s = 3.0;
  c.console.robot = "planar";
  c.console.countdown_s = 0.2;
  c.console.finished_hold_s = 0.3;
  c.twin.human = "scripted";
  c.twin.human_strategy = "intercept";
  return c;
}

// Waits until pred() holds (checked every 5 ms) or the timeout passes.
inline bool wait_until(const std::function<bool()>& pred, double timeout_s = 20.0) {
  auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

// The test's UI: records the console's outputs (handlers run on the console's
// loop thread) and sends commands.
class Recorder {
 public:
  struct Cmd {
    int64_t order;
    s2c_lcm::robot_cmd_t cmd;
  };
  struct Event {
    int64_t order;
    s2c_lcm::round_event_t ev;
  };

  explicit Recorder(comm::Bus& bus, std::optional<comm::HmacKey> key = std::nullopt)
      : bus_(bus), key_(std::move(key)) {
    bus.subscribe<s2c_lcm::round_event_t>(comm::channel::kRoundEvent,
                                          [this](const s2c_lcm::round_event_t& m, const comm::MessageInfo&) {
                                            std::lock_guard<std::mutex> l(mu_);
                                            events_.push_back({++order_, m});
                                          });
    bus.subscribe<s2c_lcm::console_status_t>(
        comm::channel::kConsoleStatus, [this](const s2c_lcm::console_status_t& m, const comm::MessageInfo&) {
          std::lock_guard<std::mutex> l(mu_);
          status_ = m;
          ++statuses_;
        });
    bus.subscribe<s2c_lcm::trial_state_t>(comm::channel::kTrialState,
                                          [this](const s2c_lcm::trial_state_t& m, const comm::MessageInfo&) {
                                            std::lock_guard<std::mutex> l(mu_);
                                            last_state_ = m;
                                            ++states_;
                                            if (m.phase == s2c_lcm::trial_state_t::PHASE_RUNNING) ++running_states_;
                                          });
    bus.subscribe<s2c_lcm::robot_cmd_t>(comm::channel::kRobotCmd,
                                        [this](const s2c_lcm::robot_cmd_t& m, const comm::MessageInfo&) {
                                          std::lock_guard<std::mutex> l(mu_);
                                          cmds_.push_back({++order_, m});
                                          if (cmds_.size() > 4000) cmds_.erase(cmds_.begin(), cmds_.begin() + 2000);
                                        });
  }

  // Sends a command with the announced session id (or `session` when given).
  void send(int8_t command, const std::string& role = "", const std::string& method = "",
            std::optional<int64_t> session = std::nullopt, const std::string& text = "",
            const std::string& override_ = "", int32_t round = 0, bool sign = true) {
    s2c_lcm::operator_cmd_t c{};
    // Sent now (the console refuses commands outside its freshness window).
    c.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();
    c.session_id = session ? *session : session_id();
    c.seq = ++seq_;
    c.sender = "test-ui";
    c.command = command;
    c.role = role;
    c.method = method;
    c.text = text;
    c.outcome_override = override_;
    c.round_id = round;
    if (key_ && sign) comm::sign(c, *key_);
    bus_.publish(comm::channel::kOperatorCmd, c);
  }
  void arm(const std::string& role, const std::string& method) { send(s2c_lcm::operator_cmd_t::ARM, role, method); }
  void start() { send(s2c_lcm::operator_cmd_t::START); }

  int64_t session_id() {
    std::lock_guard<std::mutex> l(mu_);
    return statuses_ ? status_.session_id : -1;
  }
  bool wait_status(double timeout = 10) {
    return wait_until([&] { return session_id() > 0; }, timeout);
  }
  // The first event of `kind` after `after` (an order number), if any.
  std::optional<Event> event(int8_t kind, int64_t after = 0) {
    std::lock_guard<std::mutex> l(mu_);
    for (const auto& e : events_)
      if (e.ev.kind == kind && e.order > after) return e;
    return std::nullopt;
  }
  std::optional<Event> wait_event(int8_t kind, double timeout = 20, int64_t after = 0) {
    std::optional<Event> e;
    wait_until([&] { return (e = event(kind, after)).has_value(); }, timeout);
    return e;
  }
  s2c_lcm::console_status_t status() {
    std::lock_guard<std::mutex> l(mu_);
    return status_;
  }
  int64_t statuses() {
    std::lock_guard<std::mutex> l(mu_);
    return statuses_;
  }
  int64_t states() {
    std::lock_guard<std::mutex> l(mu_);
    return states_;
  }
  int64_t running_states() {
    std::lock_guard<std::mutex> l(mu_);
    return running_states_;
  }
  s2c_lcm::trial_state_t last_state() {
    std::lock_guard<std::mutex> l(mu_);
    return last_state_;
  }
  std::vector<Cmd> cmds() {
    std::lock_guard<std::mutex> l(mu_);
    return cmds_;
  }
  int64_t order() {
    std::lock_guard<std::mutex> l(mu_);
    return order_;
  }
  std::vector<Event> events() {
    std::lock_guard<std::mutex> l(mu_);
    return events_;
  }
  // The events so far, one per line (for failure messages).
  std::string event_log() {
    std::string out;
    for (const auto& e : events())
      out += "  round " + std::to_string(e.ev.round_id) + " kind " + std::to_string(int(e.ev.kind)) +
             " cause '" + e.ev.cause + "' reason '" + e.ev.reason + "'\n";
    return out;
  }

 private:
  comm::Bus& bus_;
  std::optional<comm::HmacKey> key_;
  std::mutex mu_;
  std::vector<Event> events_;
  std::vector<Cmd> cmds_;
  s2c_lcm::console_status_t status_{};
  s2c_lcm::trial_state_t last_state_{};
  int64_t statuses_ = 0, states_ = 0, running_states_ = 0, order_ = 0, seq_ = 0;
};

inline twin::TwinSetup twin_setup(const app::Config& c) {
  twin::TwinSetup t;
  t.twin = c.twin;
  t.rules = c.game;
  t.sim = c.sim;
  t.robot = c.console.robot;
  t.robot_tracker = c.console.robot_tracker;
  t.human_tracker = c.console.human_tracker;
  t.go2_bridge = c.go2_bridge;
  return t;
}

inline ConsoleSetup console_setup(const app::Config& c, const std::string& store, bool twin = true) {
  ConsoleSetup s;
  s.console = c.console;
  s.rules = c.game;
  s.sim = c.sim;
  s.filter = c.filter;
  s.store_path = store;
  s.config_text = "test";
  s.twin = twin;
  return s;
}

// Console + twin in-process on one memq:// bus, the console's loop on a thread.
struct Live {
  fs::path dir;
  std::string store_path;
  comm::Bus bus{"memq://"};
  std::unique_ptr<trial::TrialStore> store;
  std::unique_ptr<Console> console;
  std::unique_ptr<twin::Twin> twin;
  std::unique_ptr<Recorder> ui;
  std::atomic<bool> stop{false};
  std::thread loop;

  explicit Live(const app::Config& c, std::optional<comm::HmacKey> key = std::nullopt, fs::path d = temp_dir())
      : dir(std::move(d)), store_path((dir / "trials.db").string()) {
    store = std::make_unique<trial::TrialStore>(store_path);
    ui = std::make_unique<Recorder>(bus, key);
    console = std::make_unique<Console>(console_setup(c, store_path), bus, *store);
    twin = std::make_unique<twin::Twin>(twin_setup(c), bus);
    twin->start();
    loop = std::thread([this] { console->run(stop); });
  }
  ~Live() { shutdown(); }
  void shutdown() {
    stop.store(true);
    if (loop.joinable()) loop.join();
    if (twin) twin->stop();
  }
};

}  // namespace s2c::console::testing
