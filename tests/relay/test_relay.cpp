// backend/comm/relay.h: the tcpq:// server bridged to a memq:// bus in this
// process, with liblcm's own tcpq client (lcm::LCM("tcpq://127.0.0.1:PORT"))
// and raw sockets on loopback: both directions, per-client channel filters,
// the allow list, no echo without a subscription, a stalled client dropped
// without delaying a healthy one or the bus, bad handshakes, a client that
// never completes its handshake closed in time, the BUS_CLIENTS status
// (queue and lag per client), bad options.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/comm/relay.h"

using namespace s2c;
using comm::Relay;
using comm::RelayOptions;

namespace {

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool wait_until(const std::function<bool()>& pred, double timeout_s = 10.0) {
  const int64_t end = now_us() + int64_t(timeout_s * 1e6);
  while (now_us() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

RelayOptions quiet(std::vector<std::string> allow = comm::relay_default_allow()) {
  RelayOptions o;
  o.listen = "127.0.0.1:0";
  o.allow = std::move(allow);
  o.log = [](const std::string&) {};
  return o;
}

struct Got {
  std::string channel, data;
  int64_t at_us;
};

// liblcm's tcpq client with a thread calling handle().
class Remote {
 public:
  explicit Remote(uint16_t port) : lcm_("tcpq://127.0.0.1:" + std::to_string(port)) {
    EXPECT_TRUE(lcm_.good());
    EXPECT_GE(lcm_.getFileno(), 0) << "the tcpq client did not connect";
  }
  ~Remote() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  void subscribe(const std::string& pattern) {
    lcm_.subscribeFunction<Remote*>(pattern, &Remote::on_msg, this);
  }
  void start() {
    thread_ = std::thread([this] {
      // liblcm 1.3.1 leaves fd -1 after the relay closes the connection
      // (and its handleTimeout would FD_SET(-1)): stop there.
      while (!stop_ && lcm_.getFileno() >= 0) lcm_.handleTimeout(20);
    });
  }
  int publish(const std::string& ch, const std::string& data) {
    return lcm_.publish(ch, data.data(), unsigned(data.size()));
  }
  std::vector<Got> got() {
    std::lock_guard<std::mutex> l(mu_);
    return got_;
  }
  size_t count(const std::string& ch) {
    size_t n = 0;
    for (const auto& g : got()) n += g.channel == ch;
    return n;
  }

 private:
  static void on_msg(const lcm::ReceiveBuffer* rb, const std::string& ch, Remote* self) {
    std::lock_guard<std::mutex> l(self->mu_);
    self->got_.push_back({ch, std::string(static_cast<const char*>(rb->data), rb->data_size), now_us()});
  }
  lcm::LCM lcm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mu_;
  std::vector<Got> got_;
};

// What the local side of the bus heard.
struct Local {
  std::mutex mu;
  std::vector<Got> got;
  explicit Local(comm::Bus& bus, const std::string& pattern = ".*") {
    bus.subscribe_raw(pattern, [this](const comm::RawMessage& m) {
      std::lock_guard<std::mutex> l(mu);
      got.push_back({m.channel, std::string(reinterpret_cast<const char*>(m.data), m.size), now_us()});
    });
  }
  size_t count(const std::string& ch) {
    std::lock_guard<std::mutex> l(mu);
    size_t n = 0;
    for (const auto& g : got) n += g.channel == ch;
    return n;
  }
  std::string last(const std::string& ch) {
    std::lock_guard<std::mutex> l(mu);
    for (auto it = got.rbegin(); it != got.rend(); ++it)
      if (it->channel == ch) return it->data;
    return "";
  }
};

void publish(comm::Bus& bus, const std::string& ch, const std::string& data) {
  ASSERT_TRUE(bus.publish_raw(ch, data.data(), data.size()));
}

// Waits until the relay has seen `n` subscriptions from its clients in all.
bool subscribed(const Relay& r, size_t n) {
  return wait_until([&] {
    size_t k = 0;
    for (const auto& c : r.clients()) k += c.subscriptions.size();
    return k >= n;
  });
}

// A raw TCP client speaking the wire protocol by hand.
struct RawClient {
  int fd = -1;
  explicit RawClient(uint16_t port, int rcvbuf = 0) {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~RawClient() {
    if (fd >= 0) ::close(fd);
  }
  void send_bytes(const std::string& b) { ASSERT_EQ(::send(fd, b.data(), b.size(), MSG_NOSIGNAL), ssize_t(b.size())); }
  static std::string u32(uint32_t v) {
    v = htonl(v);
    return std::string(reinterpret_cast<const char*>(&v), 4);
  }
  void hello() { send_bytes(u32(Relay::kMagicClient) + u32(Relay::kVersion)); }
  void subscribe(const std::string& p) { send_bytes(u32(Relay::kSubscribe) + u32(uint32_t(p.size())) + p); }
  // Reads exactly n bytes (blocking, with a timeout); "" on failure.
  std::string read_n(size_t n, int timeout_ms = 5000) {
    timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string out(n, '\0');
    size_t got = 0;
    while (got < n) {
      ssize_t r = ::recv(fd, out.data() + got, n - got, 0);
      if (r <= 0) return "";
      got += size_t(r);
    }
    return out;
  }
};

}  // namespace

TEST(Relay, RemoteClientReceivesFromTheBusAndPublishesOnIt) {
  comm::Bus bus("memq://");
  Local local(bus);
  Relay relay(bus, quiet());
  bus.start_receive_thread();
  ASSERT_GT(relay.port(), 0);
  EXPECT_EQ(relay.address(), "127.0.0.1:" + std::to_string(relay.port()));

  Remote remote(relay.port());
  remote.subscribe("TRIAL_STATE");
  remote.start();
  ASSERT_TRUE(subscribed(relay, 1));
  ASSERT_EQ(relay.clients().size(), 1u);
  EXPECT_EQ(relay.clients()[0].subscriptions, std::vector<std::string>{"TRIAL_STATE"});

  std::string payload(3000, '\0');
  for (size_t i = 0; i < payload.size(); ++i) payload[i] = char(i * 7 + 1);  // NULs and high bytes
  publish(bus, "TRIAL_STATE", payload);
  ASSERT_TRUE(wait_until([&] { return remote.count("TRIAL_STATE") == 1; }));
  EXPECT_EQ(remote.got()[0].data, payload) << "the bytes arrive unchanged";

  // The other way: a remote operator command appears on the bus as sent.
  ASSERT_EQ(remote.publish("OPERATOR_CMD", "signed-by-sender"), 0);
  ASSERT_TRUE(wait_until([&] { return local.count("OPERATOR_CMD") == 1; }));
  EXPECT_EQ(local.last("OPERATOR_CMD"), "signed-by-sender");
  EXPECT_EQ(relay.stats().published, 1);
  EXPECT_EQ(relay.stats().clients, 1);
  bus.stop_receive_thread();
}

TEST(Relay, EachClientGetsOnlyWhatItSubscribedTo) {
  comm::Bus bus("memq://");
  Relay relay(bus, quiet({".*"}));
  bus.start_receive_thread();
  Remote a(relay.port()), b(relay.port());
  a.subscribe("CONSOLE_STATUS");
  // liblcm sends the pattern; the relay anchors it as liblcm does, "^A|B$",
  // so TRIAL_STATE_X matches too (as it would for a handler on a local bus).
  b.subscribe("TRIAL_STATE|ROUND_EVENT");
  a.start();
  b.start();
  ASSERT_TRUE(subscribed(relay, 2));
  for (const char* ch : {"TRIAL_STATE", "CONSOLE_STATUS", "ROUND_EVENT", "ROBOT_STATE", "TRIAL_STATE_X"})
    publish(bus, ch, std::string("m:") + ch);
  publish(bus, "CONSOLE_STATUS", "last");
  ASSERT_TRUE(wait_until([&] { return a.count("CONSOLE_STATUS") == 2 && b.count("TRIAL_STATE_X") == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(a.got().size(), 2u);
  EXPECT_EQ(b.got().size(), 3u);
  EXPECT_EQ(b.count("TRIAL_STATE"), 1u);
  EXPECT_EQ(b.count("TRIAL_STATE_X"), 1u);
  // Filtered at the relay, not only by the client: nothing else was sent.
  int64_t sent = 0;
  for (const auto& c : relay.clients()) sent += c.sent;
  EXPECT_EQ(sent, 5);
  EXPECT_EQ(relay.stats().sent, 5);
  bus.stop_receive_thread();
}

TEST(Relay, AllowListBoundsWhatRemoteClientsReceiveAndPublish) {
  comm::Bus bus("memq://");
  Local local(bus);
  std::vector<std::string> lines;
  std::mutex lines_mu;
  RelayOptions o = quiet({"TRIAL_STATE", "OPERATOR_.*"});
  o.log = [&](const std::string& l) {
    std::lock_guard<std::mutex> g(lines_mu);
    lines.push_back(l);
  };
  Relay relay(bus, o);
  bus.start_receive_thread();
  Remote remote(relay.port());
  remote.subscribe(".*");
  remote.start();
  ASSERT_TRUE(subscribed(relay, 1));
  publish(bus, "ROBOT_STATE", "500 Hz stream");
  publish(bus, "TRACKER_POSE", "pose");
  publish(bus, "TRIAL_STATE", "state");
  ASSERT_TRUE(wait_until([&] { return remote.count("TRIAL_STATE") == 1; }));
  ASSERT_EQ(remote.publish("ROBOT_CMD", "drive"), 0);
  ASSERT_EQ(remote.publish("OPERATOR_CMD", "cmd"), 0);
  ASSERT_TRUE(wait_until([&] { return local.count("OPERATOR_CMD") == 1; }));
  // The relay's own echo of OPERATOR_CMD comes back to the subscribed sender.
  ASSERT_TRUE(wait_until([&] { return remote.count("OPERATOR_CMD") == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(remote.count("ROBOT_STATE"), 0u);
  EXPECT_EQ(remote.count("TRACKER_POSE"), 0u);
  EXPECT_EQ(local.count("ROBOT_CMD"), 0u) << "a channel off the allow list is not published";
  EXPECT_EQ(relay.stats().refused, 1);
  EXPECT_EQ(relay.stats().clients, 1) << "a refused publish keeps the connection";
  std::lock_guard<std::mutex> g(lines_mu);
  bool logged = false;
  for (const auto& l : lines) logged = logged || l.find("ROBOT_CMD") != std::string::npos;
  EXPECT_TRUE(logged);
  bus.stop_receive_thread();
}

// BUS_CLIENTS (who is connected) reaches a remote UI's link panel, but no
// client can forge it: read-only by default, beside the allow list.
TEST(Relay, ServerReportsReachClientsButAreReadOnly) {
  comm::Bus bus("memq://");
  Local local(bus);
  std::vector<std::string> lines;
  std::mutex lines_mu;
  RelayOptions o = quiet();
  o.status_ms = 100;
  o.log = [&](const std::string& l) {
    std::lock_guard<std::mutex> g(lines_mu);
    lines.push_back(l);
  };
  Relay relay(bus, o);
  // A channel on both lists is read-only; one on neither is not received.
  RelayOptions both = quiet({"TRIAL_STATE", "BUS_CLIENTS"});
  both.read_only = {"BUS_.*"};
  both.status_ms = 0;
  Relay relay2(bus, both);
  RelayOptions none = quiet();
  none.read_only = {};
  none.status_ms = 0;
  Relay relay3(bus, none);
  bus.start_receive_thread();

  Remote remote(relay.port());
  remote.subscribe("BUS_CLIENTS");
  remote.start();
  ASSERT_TRUE(subscribed(relay, 1));
  ASSERT_TRUE(wait_until([&] { return remote.count("BUS_CLIENTS") >= 1; })) << "the relay's report never arrived";
  s2c_lcm::bus_clients_t r{};
  const std::string got = remote.got().back().data;
  ASSERT_EQ(comm::decode(got.data(), got.size(), r), comm::DecodeStatus::ok);
  EXPECT_EQ(r.server, "relay");
  ASSERT_EQ(remote.publish("BUS_CLIENTS", "forged report"), 0);
  ASSERT_TRUE(wait_until([&] { return relay.stats().refused == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_NE(local.last("BUS_CLIENTS"), "forged report");
  {
    std::lock_guard<std::mutex> g(lines_mu);
    bool logged = false;
    for (const auto& l : lines)
      logged = logged || (l.find("BUS_CLIENTS") != std::string::npos && l.find("read-only") != std::string::npos);
    EXPECT_TRUE(logged) << "the refusal does not say the channel is read-only";
  }

  Remote remote2(relay2.port());
  remote2.subscribe(".*");
  remote2.start();
  ASSERT_TRUE(subscribed(relay2, 1));
  ASSERT_EQ(remote2.publish("BUS_CLIENTS", "forged again"), 0);
  ASSERT_TRUE(wait_until([&] { return relay2.stats().refused == 1; })) << "allowed and read-only: refused";
  EXPECT_EQ(relay2.stats().published, 0);

  Remote remote3(relay3.port());
  remote3.subscribe("BUS_CLIENTS");
  remote3.start();
  ASSERT_TRUE(subscribed(relay3, 1));
  const size_t reports = local.count("BUS_CLIENTS");
  ASSERT_TRUE(wait_until([&] { return local.count("BUS_CLIENTS") >= reports + 2; })) << "relay 1 stopped reporting";
  EXPECT_EQ(remote3.count("BUS_CLIENTS"), 0u) << "read_only = [] and not allowed: not received";
  bus.stop_receive_thread();
}

TEST(Relay, APublisherGetsItsOwnMessageBackOnlyWhenSubscribed) {
  comm::Bus bus("memq://");
  Relay relay(bus, quiet());
  bus.start_receive_thread();
  Remote a(relay.port()), b(relay.port());
  a.subscribe("TRIAL_STATE");
  b.subscribe("OPERATOR_CMD");
  a.start();
  b.start();
  ASSERT_TRUE(subscribed(relay, 2));
  ASSERT_EQ(a.publish("OPERATOR_CMD", "one"), 0);
  ASSERT_TRUE(wait_until([&] { return b.count("OPERATOR_CMD") == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(a.count("OPERATOR_CMD"), 0u);
  a.subscribe("OPERATOR_CMD");
  ASSERT_TRUE(subscribed(relay, 3));
  ASSERT_EQ(a.publish("OPERATOR_CMD", "two"), 0);
  ASSERT_TRUE(wait_until([&] { return a.count("OPERATOR_CMD") == 1 && b.count("OPERATOR_CMD") == 2; }));
  EXPECT_EQ(a.got().back().data, "two");
  bus.stop_receive_thread();
}

TEST(Relay, RawProtocolHandshakeSubscribeAndUnsubscribe) {
  comm::Bus bus("memq://");
  Relay relay(bus, quiet());
  bus.start_receive_thread();
  RawClient c(relay.port());
  c.hello();
  EXPECT_EQ(c.read_n(8), RawClient::u32(Relay::kMagicServer) + RawClient::u32(Relay::kVersion));
  c.subscribe("TRIAL_.*");
  ASSERT_TRUE(subscribed(relay, 1));
  publish(bus, "TRIAL_STATE", "xyz");
  EXPECT_EQ(c.read_n(12 + 11 + 3), RawClient::u32(Relay::kPublish) + RawClient::u32(11) + "TRIAL_STATE" +
                                        RawClient::u32(3) + "xyz");
  c.send_bytes(RawClient::u32(Relay::kUnsubscribe) + RawClient::u32(8) + "TRIAL_.*");
  ASSERT_TRUE(wait_until([&] { return relay.clients().at(0).subscriptions.empty(); }));
  publish(bus, "TRIAL_STATE", "not sent");
  EXPECT_EQ(c.read_n(1, 200), "");
  EXPECT_EQ(relay.stats().sent, 1);
  bus.stop_receive_thread();
}

TEST(Relay, BadHandshakeOrFrameDropsOnlyThatClient) {
  comm::Bus bus("memq://");
  Relay relay(bus, quiet());
  bus.start_receive_thread();
  Remote good(relay.port());
  good.subscribe("TRIAL_STATE");
  good.start();
  ASSERT_TRUE(subscribed(relay, 1));
  {
    RawClient http(relay.port());
    http.send_bytes("GET / HTTP/1.1\r\n\r\n");
    EXPECT_EQ(http.read_n(1, 3000), "") << "closed";
  }
  {
    RawClient huge(relay.port());
    huge.hello();
    EXPECT_EQ(huge.read_n(8).size(), 8u);
    huge.send_bytes(RawClient::u32(Relay::kPublish) + RawClient::u32(1u << 30));
    EXPECT_EQ(huge.read_n(1, 3000), "") << "closed";
  }
  {
    RawClient bad_type(relay.port());
    bad_type.hello();
    EXPECT_EQ(bad_type.read_n(8).size(), 8u);
    bad_type.send_bytes(RawClient::u32(77) + RawClient::u32(0));
    EXPECT_EQ(bad_type.read_n(1, 3000), "") << "closed";
  }
  ASSERT_TRUE(wait_until([&] { return relay.stats().dropped_bad == 3; }));
  publish(bus, "TRIAL_STATE", "still served");
  ASSERT_TRUE(wait_until([&] { return good.count("TRIAL_STATE") == 1; }));
  EXPECT_EQ(relay.stats().clients, 1);
  bus.stop_receive_thread();
}

// A client that subscribes to everything and never reads: its queue fills,
// it is dropped, and meanwhile the healthy client and the bus keep going.
TEST(Relay, StalledClientIsDroppedWithoutDelayingOthers) {
  comm::Bus bus("memq://");
  Local local(bus, "DATA");
  std::vector<std::string> lines;
  std::mutex lines_mu;
  RelayOptions o = quiet({".*"});
  o.queue_bytes = 2 * 1024 * 1024;
  o.log = [&](const std::string& l) {
    std::lock_guard<std::mutex> g(lines_mu);
    lines.push_back(l);
  };
  Relay relay(bus, o);
  bus.start_receive_thread();
  RawClient stalled(relay.port(), 4096);
  stalled.hello();
  stalled.subscribe(".*");
  Remote healthy(relay.port());
  healthy.subscribe("DATA");
  healthy.start();
  ASSERT_TRUE(subscribed(relay, 2));

  // 900 messages of 16 KiB at about 1 ms intervals (15 MB in all: more than
  // the stalled socket's kernel buffers, at most 4 MiB by default, plus its
  // queue). The queue leaves the healthy client ~120 ms of scheduling hiccups.
  const int n = 900;
  const size_t size = 16 * 1024;
  std::vector<int64_t> sent_at(n);
  int64_t max_publish_us = 0;
  for (int i = 0; i < n; ++i) {
    std::string m(size, char('a' + i % 26));
    std::memcpy(m.data(), &i, sizeof i);
    sent_at[size_t(i)] = now_us();
    publish(bus, "DATA", m);
    max_publish_us = std::max(max_publish_us, now_us() - sent_at[size_t(i)]);
    std::this_thread::sleep_for(std::chrono::microseconds(1000));
  }
  ASSERT_TRUE(wait_until([&] { return healthy.count("DATA") == size_t(n); }, 20))
      << "healthy client got " << healthy.count("DATA") << " of " << n;
  ASSERT_TRUE(wait_until([&] { return local.count("DATA") == size_t(n); }));
  auto got = healthy.got();
  int64_t worst = 0;
  for (int i = 0; i < n; ++i) {
    int k;
    std::memcpy(&k, got[size_t(i)].data.data(), sizeof k);
    ASSERT_EQ(k, i) << "in order, none lost";
    worst = std::max(worst, got[size_t(i)].at_us - sent_at[size_t(i)]);
  }
  const auto st = relay.stats();
  EXPECT_EQ(st.dropped_slow, 1) << "the stalled client is dropped";
  EXPECT_EQ(st.clients, 1);
  // Generous bounds (a loaded 2-core machine), not a benchmark: the stalled
  // client must not hold the healthy one up for as long as it stays stalled.
  EXPECT_LT(worst, 2000000) << "worst delivery latency to the healthy client, us";
  EXPECT_LT(st.max_handler_us, 100000) << "the bus handler never waits on a socket";
  EXPECT_LT(max_publish_us, 100000);
  std::lock_guard<std::mutex> g(lines_mu);
  bool logged = false;
  for (const auto& l : lines) logged = logged || l.find("queue full") != std::string::npos;
  EXPECT_TRUE(logged) << "the drop is logged";
  bus.stop_receive_thread();
}

// BUS_CLIENTS reports as the bus hears them.
struct Reports {
  std::mutex mu;
  std::vector<s2c_lcm::bus_clients_t> got;
  explicit Reports(comm::Bus& bus) {
    bus.subscribe<s2c_lcm::bus_clients_t>(comm::channel::kBusClients,
                                          [this](const s2c_lcm::bus_clients_t& m, const comm::MessageInfo&) {
                                            std::lock_guard<std::mutex> l(mu);
                                            got.push_back(m);
                                          });
  }
  // The first report after `from` (an index into got) that satisfies pred.
  std::optional<s2c_lcm::bus_clients_t> wait(size_t from, const std::function<bool(const s2c_lcm::bus_clients_t&)>& pred,
                                             double timeout_s = 10) {
    std::optional<s2c_lcm::bus_clients_t> out;
    wait_until(
        [&] {
          std::lock_guard<std::mutex> l(mu);
          for (size_t i = from; i < got.size() && !out; ++i)
            if (pred(got[i])) out = got[i];
          return out.has_value();
        },
        timeout_s);
    return out;
  }
  size_t size() {
    std::lock_guard<std::mutex> l(mu);
    return got.size();
  }
};

const s2c_lcm::bus_client_t* client_with(const s2c_lcm::bus_clients_t& m, const std::string& channel) {
  for (const auto& c : m.clients)
    if (c.channels.size() == 1 && c.channels[0] == channel) return &c;
  return nullptr;
}

// A client that stops reading: its queue and lag in the status grow while
// the healthy client's stay at zero.
TEST(Relay, StatusReportsEachClientsQueueAndLag) {
  comm::Bus bus("memq://");
  Reports reports(bus);
  RelayOptions o = quiet({"DATA", "TRIAL_STATE"});
  o.queue_bytes = 64 << 20;
  o.status_ms = 100;
  const int64_t t0 = std::chrono::duration_cast<std::chrono::microseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
  Relay relay(bus, o);
  bus.start_receive_thread();
  RawClient stalled(relay.port(), 4096);
  stalled.hello();
  stalled.subscribe("DATA");
  Remote healthy(relay.port());
  healthy.subscribe("TRIAL_STATE");
  healthy.start();
  ASSERT_TRUE(subscribed(relay, 2));
  publish(bus, "TRIAL_STATE", "state");
  ASSERT_TRUE(wait_until([&] { return healthy.count("TRIAL_STATE") == 1; }));
  // 8 MiB for the stalled client: more than its socket's kernel buffers take.
  for (int i = 0; i < 512; ++i) publish(bus, "DATA", std::string(16 * 1024, 'x'));
  const int64_t published_us = now_us();
  auto stuck = [&](const s2c_lcm::bus_clients_t& m) {
    const auto* c = client_with(m, "DATA");
    return c && c->queue_bytes > 0 && c->lag_ms >= 300;
  };
  auto r = reports.wait(0, stuck);
  ASSERT_TRUE(r.has_value()) << "no report with the stalled client 300 ms behind";
  EXPECT_GE(double(now_us() - published_us) / 1000.0, 300.0);
  EXPECT_EQ(r->server, "relay");
  EXPECT_EQ(r->listen, relay.address());
  ASSERT_EQ(r->clients.size(), 2u);
  const auto* s = client_with(*r, "DATA");
  const auto* h = client_with(*r, "TRIAL_STATE");
  ASSERT_TRUE(s && h);
  EXPECT_EQ(s->queue_limit, o.queue_bytes);
  EXPECT_LE(s->queue_bytes, 512 * (16 * 1024 + 16));
  EXPECT_LT(s->sent, 512);
  EXPECT_EQ(h->queue_bytes, 0);
  EXPECT_EQ(h->lag_ms, 0.f) << "nothing queued for the healthy client";
  EXPECT_EQ(h->sent, 1);
  EXPECT_EQ(h->peer.rfind("127.0.0.1:", 0), 0u) << h->peer;
  EXPECT_GE(h->connected_utime, t0);
  EXPECT_LE(h->connected_utime, r->utime);
  EXPECT_GE(r->accepted, 2);
  // The lag keeps growing while the client does not read.
  const size_t n = reports.size();
  auto later = reports.wait(n, [&](const s2c_lcm::bus_clients_t& m) {
    const auto* c = client_with(m, "DATA");
    return c && c->lag_ms > s->lag_ms + 150;
  });
  EXPECT_TRUE(later.has_value());
  // Relay::clients() says the same.
  bool found = false;
  for (const auto& c : relay.clients())
    if (!c.subscriptions.empty() && c.subscriptions[0] == "DATA") {
      found = true;
      EXPECT_GT(c.lag_us, 300000);
    }
  EXPECT_TRUE(found);
  bus.stop_receive_thread();
}

// With a long period, a report still comes when a client completes its
// handshake and when it goes.
TEST(Relay, StatusIsPublishedWhenAClientComesAndGoes) {
  comm::Bus bus("memq://");
  Reports reports(bus);
  RelayOptions o = quiet();
  o.status_ms = 3600000;
  Relay relay(bus, o);
  bus.start_receive_thread();
  auto none = reports.wait(0, [](const s2c_lcm::bus_clients_t& m) { return m.clients.empty(); });
  ASSERT_TRUE(none.has_value()) << "the first report, at start";
  size_t n = reports.size();
  {
    Remote c(relay.port());
    c.subscribe("TRIAL_STATE");
    c.start();
    auto one = reports.wait(n, [](const s2c_lcm::bus_clients_t& m) { return m.clients.size() == 1; }, 3);
    ASSERT_TRUE(one.has_value()) << "a report when the client connected";
    EXPECT_EQ(one->accepted, 1);
    n = reports.size();
  }
  auto gone = reports.wait(n, [](const s2c_lcm::bus_clients_t& m) { return m.clients.empty(); }, 3);
  EXPECT_TRUE(gone.has_value()) << "a report when it went";
  bus.stop_receive_thread();
}

// A client that connects and never sends its handshake is closed after
// handshake_ms; meanwhile another client connects and is served, and a
// client that did its handshake is not closed for staying quiet.
TEST(Relay, ClientWithoutAHandshakeIsClosedInTimeWithoutBlockingOthers) {
  comm::Bus bus("memq://");
  RelayOptions o = quiet();
  o.handshake_ms = 400;
  Relay relay(bus, o);
  bus.start_receive_thread();
  const int64_t t0 = now_us();
  RawClient silent(relay.port());
  Remote good(relay.port());
  good.subscribe("TRIAL_STATE");
  good.start();
  ASSERT_TRUE(subscribed(relay, 1));
  publish(bus, "TRIAL_STATE", "served meanwhile");
  ASSERT_TRUE(wait_until([&] { return good.count("TRIAL_STATE") == 1; }));
  EXPECT_EQ(relay.bus_clients().clients.size(), 1u) << "a client is listed once its handshake is done";
  EXPECT_EQ(silent.read_n(1, 5000), "") << "closed";
  const double closed_ms = double(now_us() - t0) / 1000.0;
  EXPECT_GE(closed_ms, 390.0);
  EXPECT_LT(closed_ms, 3000.0);
  ASSERT_TRUE(wait_until([&] { return relay.stats().dropped_bad == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // past the deadline for the good one too
  publish(bus, "TRIAL_STATE", "still served");
  ASSERT_TRUE(wait_until([&] { return good.count("TRIAL_STATE") == 2; }));
  EXPECT_EQ(relay.stats().clients, 1);
  EXPECT_EQ(relay.stats().dropped_bad, 1);
  bus.stop_receive_thread();
}

TEST(Relay, BadOptionsNameTheFlag) {
  comm::Bus bus("memq://");
  auto error_of = [&](RelayOptions o) -> std::string {
    try {
      Relay r(bus, std::move(o));
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  for (const char* bad : {"", "7700", "127.0.0.1", "127.0.0.1:", ":7700", "127.0.0.1:65536", "127.0.0.1:-1",
                          "127.0.0.1:http", "no.such.host:7700", "::1:7700", "300.1.1.1:7700"}) {
    RelayOptions o = quiet();
    o.listen = bad;
    const std::string e = error_of(o);
    EXPECT_NE(e.find("--listen"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find(std::string("'") + bad + "'"), std::string::npos) << bad << ": " << e;
  }
  RelayOptions first = quiet();
  Relay taken(bus, first);
  RelayOptions again = quiet();
  again.listen = "127.0.0.1:" + std::to_string(taken.port());
  const std::string in_use = error_of(again);
  EXPECT_NE(in_use.find("--listen"), std::string::npos) << in_use;
  EXPECT_NE(in_use.find("in use"), std::string::npos) << in_use;

  RelayOptions re = quiet({"TRIAL_STATE", "ROUND_(EVENT"});
  const std::string e = error_of(re);
  EXPECT_NE(e.find("--allow"), std::string::npos) << e;
  EXPECT_NE(e.find("ROUND_(EVENT"), std::string::npos) << e;
  EXPECT_NE(error_of(quiet({})).find("--allow"), std::string::npos);
  RelayOptions q = quiet();
  q.queue_bytes = 10;
  EXPECT_NE(error_of(q).find("--queue-bytes"), std::string::npos);
}

TEST(Relay, BusOpensTcpqAndRefusesARelayThatIsNotThere) {
  comm::Bus bus("memq://");
  uint16_t port;
  {
    Relay relay(bus, quiet());
    port = relay.port();
    bus.start_receive_thread();
    comm::Bus remote("tcpq://127.0.0.1:" + std::to_string(port));
    std::atomic<int> n{0};
    remote.subscribe_raw("TRIAL_STATE", [&](const comm::RawMessage&) { ++n; });
    remote.start_receive_thread();
    ASSERT_TRUE(subscribed(relay, 1));
    publish(bus, "TRIAL_STATE", "x");
    EXPECT_TRUE(wait_until([&] { return n.load() == 1; }));
    remote.stop_receive_thread();
    bus.stop_receive_thread();
  }
  try {
    comm::Bus none("tcpq://127.0.0.1:" + std::to_string(port));
    FAIL() << "opened a tcpq bus with no relay behind it";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tcpq://127.0.0.1:"), std::string::npos) << e.what();
  }
}
