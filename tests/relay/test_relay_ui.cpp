// A trial watched and run remotely over the relay, in one process: the console
// and the twin on memq:// (tests/console/console_fixtures.h), an s2c lcm relay
// on 127.0.0.1, the operator UI headless (ui::run_ui, EGL) on a tcpq:// bus,
// and a remote operator that arms and starts the round through the relay. The
// UI sees the same TRIAL_STATE messages, byte for byte and in order, as a
// subscriber on the console's own bus, while a stalled client sits on the
// relay without slowing the console's tick.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "backend/comm/relay.h"
#include "tests/console/console_fixtures.h"
#include "ui/app.h"

using namespace s2c;
using namespace s2c::console::testing;
using s2c_lcm::round_event_t;

namespace {

struct Seen {
  std::mutex mu;
  std::vector<std::string> msgs;
  std::vector<int64_t> at_us;
  void attach(comm::Bus& bus) {
    bus.subscribe_raw(comm::channel::kTrialState, [this](const comm::RawMessage& m) {
      std::lock_guard<std::mutex> l(mu);
      msgs.emplace_back(reinterpret_cast<const char*>(m.data), m.size);
      at_us.push_back(comm::Bus::monotonic_us());
    });
  }
  std::vector<std::string> copy() {
    std::lock_guard<std::mutex> l(mu);
    return msgs;
  }
};

int stalled_client(uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  auto u32 = [](uint32_t v) {
    v = htonl(v);
    return std::string(reinterpret_cast<const char*>(&v), 4);
  };
  const std::string hello = u32(comm::Relay::kMagicClient) + u32(comm::Relay::kVersion) +
                            u32(comm::Relay::kSubscribe) + u32(2) + ".*";
  EXPECT_EQ(::send(fd, hello.data(), hello.size(), MSG_NOSIGNAL), ssize_t(hello.size()));
  return fd;  // never read
}

}  // namespace

TEST(RelayUi, RemoteUiSeesTheSameTrialStatesAsALocalSubscriber) {
  auto c = quick_config();
  // This test is about what crosses the relay, not the watchdog: a rendering
  // UI in the same process on a loaded 2-core machine can hold the twin up
  // for more than the default 100 ms.
  c.console.watchdog_ms = 1000;
  c.ui.fps = 10;
  Live live(c);
  Seen local;
  local.attach(live.bus);

  comm::RelayOptions ro;
  ro.listen = "127.0.0.1:0";
  // Everything allowed, so the stalled client (subscribed to ".*") gets the
  // robot, tracker and BULK streams too; the UI and the operator subscribe
  // to their own channels only.
  ro.allow = {".*"};
  ro.queue_bytes = 64 * 1024;
  ro.log = [](const std::string&) {};
  comm::Relay relay(live.bus, ro);
  const std::string url = "tcpq://127.0.0.1:" + std::to_string(relay.port());
  const int stalled = stalled_client(relay.port());
  // A bulky stream on the bus (a camera, say: 16 KiB at 200 Hz) that only
  // the stalled client subscribed to: its socket and queue fill in seconds,
  // whatever the kernel's buffers.
  std::atomic<bool> bulk_stop{false};
  std::thread bulk([&] {
    const std::string m(16 * 1024, 'b');
    for (int i = 0; i < 4000 && !bulk_stop.load(); ++i) {
      live.bus.publish_raw("BULK", m.data(), m.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  struct StopBulk {
    std::atomic<bool>& stop;
    std::thread& t;
    ~StopBulk() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } stop_bulk{bulk_stop, bulk};

  // The remote operator: its own tcpq connection, with a receive thread.
  comm::Bus op_bus(url);
  Recorder op(op_bus);
  op_bus.start_receive_thread();

  // The remote UI: another connection, pumped by run_ui between frames.
  comm::Bus ui_bus(url);
  Seen remote;
  remote.attach(ui_bus);
  ui::UiOptions u;
  u.lcm_url = url;
  u.headless = true;
  u.width = 320;
  u.height = 240;
  u.duration_s = 9;
  u.rules = c.game;
  u.sim = c.sim;
  u.ui = c.ui;
  ui::UiRunResult res;
  std::string ui_error;
  std::thread ui_thread([&] {
    try {
      res = ui::run_ui(u, ui_bus);
    } catch (const std::exception& e) {
      ui_error = e.what();
    }
  });
  struct Join {
    std::thread& t;
    ~Join() {
      if (t.joinable()) t.join();
    }
  } join_ui{ui_thread};
  auto relay_state = [&] {
    const auto st = relay.stats();
    std::string s = "relay: " + std::to_string(st.clients) + " clients, " + std::to_string(st.dropped_slow) +
                    " dropped slow, " + std::to_string(st.sent) + " sent, " + std::to_string(st.published) +
                    " published;";
    for (const auto& k : relay.clients())
      s += " client " + std::to_string(k.id) + " sent " + std::to_string(k.sent) + " queued " +
           std::to_string(k.queued_bytes) + " max lag " +
           std::to_string(k.max_lag_us) + " us;";
    return s;
  };

  ASSERT_TRUE(op.wait_status(10)) << "CONSOLE_STATUS through the relay";
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  op.arm("attacker", "goal");
  auto armed = op.wait_event(round_event_t::ARMED);
  ASSERT_TRUE(armed) << "an ARM sent through the relay; last rejection: "
                     << live.console->counters().last_rejection;
  op.start();
  ASSERT_TRUE(op.wait_event(round_event_t::STARTED)) << relay_state();
  auto fin = op.wait_event(round_event_t::FINISHED, 30);
  ASSERT_TRUE(fin) << "no outcome; last rejection: " << live.console->counters().last_rejection << "; "
                   << relay_state() << "\n" << op.event_log();
  ui_thread.join();
  ASSERT_EQ(ui_error, "");
  op_bus.stop_receive_thread();

  const auto l = local.copy();
  const auto r = remote.copy();
  ASSERT_GT(r.size(), 50u) << "TRIAL_STATE over the relay";
  // The remote messages are a contiguous run of the local ones: same bytes,
  // same order, none lost.
  size_t start = 0;
  while (start < l.size() && l[start] != r[0]) ++start;
  ASSERT_LT(start, l.size()) << "the first remote TRIAL_STATE is not one the console published";
  ASSERT_LE(start + r.size(), l.size());
  for (size_t i = 0; i < r.size(); ++i) ASSERT_EQ(r[i], l[start + i]) << "message " << i;
  int running = 0;
  for (const auto& m : r) {
    s2c_lcm::trial_state_t s{};
    ASSERT_EQ(comm::decode(reinterpret_cast<const uint8_t*>(m.data()), m.size(), s), comm::DecodeStatus::ok);
    running += s.phase == s2c_lcm::trial_state_t::PHASE_RUNNING && s.round_id == fin->ev.round_id;
  }
  EXPECT_GT(running, 10) << "the remote UI saw the round run";
  EXPECT_GT(res.trial_states, 50);
  EXPECT_LE(res.trial_states, int64_t(r.size())) << "the UI decoded what came over the relay";
  EXPECT_GT(res.frames, 10);

  const auto st = relay.stats();
  EXPECT_EQ(st.dropped_slow, 1) << "the stalled client was dropped; " << relay_state();
  EXPECT_GE(st.published, 2) << "ARM and START went through the relay";
  EXPECT_LT(st.max_handler_us, 100000) << "the console's loop never waited on a socket";
  // The console's tick kept its rate while the stalled client sat there:
  // TRIAL_STATE gaps on the local bus stay small (generous: a loaded machine).
  int64_t worst_gap = 0;
  {
    std::lock_guard<std::mutex> g(local.mu);
    for (size_t i = 1; i < local.at_us.size(); ++i) worst_gap = std::max(worst_gap, local.at_us[i] - local.at_us[i - 1]);
  }
  EXPECT_LT(worst_gap, 1000000) << "largest gap between local TRIAL_STATE messages, us";
  ::close(stalled);
  relay.stop();
  live.shutdown();
}
