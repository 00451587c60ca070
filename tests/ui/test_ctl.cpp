// `s2c ctl` against a tiny fake console over memq://: it waits for the
// session, sends the command, and reports what the console answered (event,
// rejection or silence) with exit codes 0 / 1, and bad requests as
// InputErrors (exit 2).
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <sstream>
#include <thread>

#include "backend/base/error.h"
#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "tests/ui/ui_fixtures.h"
#include "ui/ctl.h"
#include "ui/operator.h"

namespace s2c::ui {
namespace {

using RE = s2c_lcm::round_event_t;

// Publishes CONSOLE_STATUS every 20 ms from its own thread; answers commands
// (in the handler, on the thread that drains the bus) with ROUND_EVENTs, and
// counts rejected ones (wrong session, bad HMAC) in the next status.
class FakeConsole {
 public:
  FakeConsole(comm::Bus& bus, std::optional<comm::HmacKey> key = {}, bool answer = true)
      : bus_(bus), key_(std::move(key)), answer_(answer) {
    bus_.subscribe<Cmd>(comm::channel::kOperatorCmd, [this](const Cmd& c, const comm::MessageInfo&) {
      on_command(c);
    });
    thread_ = std::thread([this] {
      while (!stop_) {
        publish_status();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~FakeConsole() {
    stop_ = true;
    thread_.join();
  }
  std::vector<Cmd> received() {
    std::lock_guard<std::mutex> l(mu_);
    return got_;
  }

 private:
  void publish_status() {
    s2c_lcm::console_status_t s = test::status(42);
    {
      std::lock_guard<std::mutex> l(mu_);
      s.commands_accepted = accepted_;
      s.commands_rejected = rejected_;
      s.hmac_required = key_.has_value();
      s.state = state_;
    }
    bus_.publish(comm::channel::kConsoleStatus, s);
  }
  void on_command(const Cmd& c) {
    std::lock_guard<std::mutex> l(mu_);
    got_.push_back(c);
    const bool ok = (c.command == Cmd::ESTOP) ||
                    (c.session_id == 42 && (!key_ || comm::verify(c, *key_)));
    if (!ok) {
      ++rejected_;
      return;
    }
    ++accepted_;
    if (!answer_) return;
    RE e{};
    e.session_id = 42;
    e.round_id = 8;
    switch (c.command) {
      case Cmd::ARM: e.kind = RE::ARMED, e.method = c.method, e.robot_role = c.role, state_ = "armed"; break;
      case Cmd::START: e.kind = RE::STARTED; break;
      case Cmd::ABORT: e.kind = RE::ABORTED, e.reason = "operator abort"; break;
      case Cmd::ESTOP: e.kind = RE::ESTOP, state_ = "estop"; break;
      case Cmd::ANNOTATE: e.kind = RE::ANNOTATED, e.reason = c.text; break;
      case Cmd::EXPORT: e.kind = RE::EXPORTED, e.reason = "/tmp/trials." + c.text; break;
      case Cmd::RESET_ESTOP: state_ = "idle"; return;  // no event: the status tells
      default: return;
    }
    bus_.publish(comm::channel::kRoundEvent, e);
  }

  comm::Bus& bus_;
  std::optional<comm::HmacKey> key_;
  bool answer_;
  std::mutex mu_;
  std::vector<Cmd> got_;
  int accepted_ = 0, rejected_ = 0;
  std::string state_ = "idle";
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

CtlRequest req(const std::string& command) {
  CtlRequest r;
  r.command = command;
  r.timeout_s = 2;
  r.sender = "ctl-test";
  return r;
}

TEST(UiCtl, ArmIsAnsweredByTheConsole) {
  comm::Bus bus("memq://");
  FakeConsole console(bus);
  CtlRequest r = req("arm");
  r.role = "attacker";
  r.method = "ppo_lag";
  std::ostringstream out;
  EXPECT_EQ(run_ctl(bus, r, out), 0) << out.str();
  EXPECT_NE(out.str().find("ARMED round 8"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("session 42"), std::string::npos) << out.str();
  auto got = console.received();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].command, Cmd::ARM);
  EXPECT_EQ(got[0].method, "ppo_lag");
  EXPECT_EQ(got[0].session_id, 42) << "the session learnt from CONSOLE_STATUS";
}

TEST(UiCtl, EveryCommandGetsItsAnswer) {
  comm::Bus bus("memq://");
  FakeConsole console(bus);
  struct Case {
    const char* command;
    const char* expect;
  } cases[] = {{"start", "STARTED"},          {"abort", "ABORTED"},
               {"estop", "ESTOP"},            {"reset-estop", "accepted"},
               {"annotate", "ANNOTATED"},     {"export", "EXPORTED round 8: /tmp/trials.json"}};
  for (const auto& k : cases) {
    CtlRequest r = req(k.command);
    r.text = "note";
    r.format = "json";
    std::ostringstream out;
    EXPECT_EQ(run_ctl(bus, r, out), 0) << k.command << ": " << out.str();
    EXPECT_NE(out.str().find(k.expect), std::string::npos) << k.command << ": " << out.str();
  }
  EXPECT_EQ(console.received().size(), 6u);
}

TEST(UiCtl, SignedWithTheRightKeyIsAccepted) {
  comm::Bus bus("memq://");
  auto key = comm::HmacKey::from_bytes("0123456789abcdef0123456789abcdef", "key");
  FakeConsole console(bus, key);
  CtlRequest r = req("start");
  std::ostringstream out;
  // No key: refused before sending (the status says HMAC is required).
  EXPECT_THROW(run_ctl(bus, r, out), InputError);
  EXPECT_TRUE(console.received().empty());
  // Wrong key: sent, and the console's rejection is reported.
  r.key = comm::HmacKey::from_bytes("fedcba9876543210fedcba9876543210", "other");
  EXPECT_EQ(run_ctl(bus, r, out), 1) << out.str();
  EXPECT_NE(out.str().find("rejected"), std::string::npos) << out.str();
  // Right key: accepted.
  r.key = key;
  std::ostringstream ok;
  EXPECT_EQ(run_ctl(bus, r, ok), 0) << ok.str();
  EXPECT_NE(ok.str().find("signed"), std::string::npos) << ok.str();
}

TEST(UiCtl, BadRequestsAreInputErrors) {
  comm::Bus bus("memq://");
  FakeConsole console(bus);
  std::ostringstream out;
  CtlRequest r = req("arm");
  r.role = "attacker";
  r.method = "dqn";
  try {
    run_ctl(bus, r, out);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s2c, ppo_lag"), std::string::npos) << e.what();
  }
  r.method = "s2c";
  r.role = "player0";  // the console plays the asymmetric game
  EXPECT_THROW(run_ctl(bus, r, out), InputError);
  EXPECT_THROW(run_ctl(bus, req("dance"), out), InputError);
  CtlRequest a = req("annotate");
  a.outcome = "maybe";
  EXPECT_THROW(run_ctl(bus, a, out), InputError);
  EXPECT_TRUE(console.received().empty()) << "nothing sent for bad requests";
}

TEST(UiCtl, NoConsoleMeansExitOne) {
  comm::Bus bus("memq://");
  CtlRequest r = req("start");
  r.timeout_s = 0.2;
  std::ostringstream out;
  EXPECT_EQ(run_ctl(bus, r, out), 1);
  EXPECT_NE(out.str().find("no CONSOLE_STATUS"), std::string::npos) << out.str();
}

TEST(UiCtl, EstopDoesNotWaitForTheSession) {
  comm::Bus bus("memq://");
  std::vector<Cmd> got;
  bus.subscribe<Cmd>(comm::channel::kOperatorCmd,
                     [&](const Cmd& c, const comm::MessageInfo&) { got.push_back(c); });
  CtlRequest r = req("estop");
  r.timeout_s = 0.2;
  std::ostringstream out;
  EXPECT_EQ(run_ctl(bus, r, out), 1) << "sent, but nobody answered";
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].command, Cmd::ESTOP);
  EXPECT_EQ(got[0].session_id, 0);
  EXPECT_NE(out.str().find("no answer"), std::string::npos) << out.str();
}

TEST(UiCtl, SilentConsoleThatAcceptsStillCountsAsAccepted) {
  comm::Bus bus("memq://");
  FakeConsole console(bus, std::nullopt, /*answer=*/false);
  CtlRequest r = req("start");
  r.timeout_s = 0.3;
  std::ostringstream out;
  EXPECT_EQ(run_ctl(bus, r, out), 0) << out.str();
  EXPECT_NE(out.str().find("accepted"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace s2c::ui
