#include "backend/foxglove/server.h"

#include <arpa/inet.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <system_error>
#include <thread>

#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/foxglove/protocol.h"
#include "backend/foxglove/ws_server.h"

namespace s2c::foxglove {

namespace {

constexpr uint32_t kSceneId = 1, kFilterId = 2, kFirstBusId = 3;

// A bus message on its way to the server's thread.
struct Pending {
  std::string channel;
  std::string bytes;
  int64_t recv_utime = 0;
};

}  // namespace

struct Server::Core {
  ServerOptions o;
  std::atomic<bool> stopping{false};
  std::atomic<int64_t> backlog{0};
  std::string session_id;

  // The server's thread only.
  struct Client {
    std::string peer;
    Subscriptions subs;
    int64_t connected_utime = 0;
    int64_t sent = 0, refused = 0;
    // What was handed to the WebSocket layer: payload bytes in all, and per
    // message still possibly queued, (running total at its end, Bus::monotonic_us() then).
    int64_t queued_total = 0;
    std::deque<std::pair<int64_t, int64_t>> in_queue;
  };
  std::map<int64_t, Client> clients;
  std::map<uint32_t, Channel> channels;
  std::map<std::string, uint32_t> by_topic;
  uint32_t next_channel = kFirstBusId;
  std::set<std::string> undecoded_logged;
  // The latest decoded message of each bus channel (and the latest
  // TRIAL_STATE for the derived channels): a new subscription gets it at
  // once, so the message that made a channel known is not lost, and a
  // client that joins between 1 Hz statuses or sparse round events sees the
  // current one.
  struct Latest {
    int64_t utime = 0;
    std::string bytes;
    std::string type;
  };
  std::map<uint32_t, Latest> latest;
  Latest latest_trial;

  mutable std::mutex mu;  // guards st
  ServerStats st;
  comm::Bus* bus = nullptr;
  std::string address;  // HOST:PORT bound
  std::unique_ptr<WsServer> ws;  // last: destroyed first, before what its handlers use

  // Sends a frame and notes it for the client's lag (I/O thread).
  bool send(int64_t id, const std::string& payload, bool binary) {
    const bool ok = binary ? ws->send_binary(id, payload) : ws->send_text(id, payload);
    auto it = clients.find(id);
    if (ok && it != clients.end()) {
      it->second.queued_total += int64_t(payload.size());
      it->second.in_queue.emplace_back(it->second.queued_total, comm::Bus::monotonic_us());
    }
    return ok;
  }

  // The status message (I/O thread).
  s2c_lcm::bus_clients_t status_message() {
    s2c_lcm::bus_clients_t m{};
    m.utime = comm::utime_now();
    m.server = "foxglove";
    m.listen = address;
    {
      std::lock_guard<std::mutex> l(mu);
      m.accepted = st.accepted;
      m.dropped_slow = st.dropped_slow;
    }
    const int64_t now = comm::Bus::monotonic_us();
    for (auto& [id, c] : clients) {
      // Bytes the WebSocket layer has not taken yet are the newest ones.
      const int64_t buffered = int64_t(ws->buffered(id));
      const int64_t taken = c.queued_total - buffered;
      while (!c.in_queue.empty() && c.in_queue.front().first <= taken) c.in_queue.pop_front();
      s2c_lcm::bus_client_t b{};
      b.id = id;
      b.peer = c.peer;
      b.connected_utime = c.connected_utime;
      for (const auto& [cid, ch] : channels)
        if (!c.subs.of_channel(cid).empty()) b.channels.push_back(ch.topic);
      b.queue_bytes = buffered;
      b.queue_limit = o.queue_bytes;
      b.sent = c.sent;
      b.refused = c.refused;
      b.lag_ms = buffered > 0 && !c.in_queue.empty() ? float(double(now - c.in_queue.front().second) / 1000.0) : 0.f;
      m.clients.push_back(std::move(b));
    }
    comm::sync_lengths(m);
    return m;
  }

  void publish_status() {
    if (o.status_ms <= 0 || stopping.load()) return;
    const bool ok = bus->publish(comm::channel::kBusClients, status_message());
    count([&](ServerStats& s) { s.status_published += ok; });
  }

  // The status timer: posts publish_status() to the I/O thread every status_ms.
  std::thread timer;
  std::mutex timer_mu;
  std::condition_variable timer_cv;
  bool timer_stop = false;

  void log(const std::string& line) const {
    if (o.log) {
      o.log(line);
    } else {
      std::fprintf(stderr, "s2c foxglove: %s\n", line.c_str());
      std::fflush(stderr);
    }
  }

  template <class F>
  void count(F f) {
    std::lock_guard<std::mutex> l(mu);
    f(st);
  }

  // A BUS_CLIENTS message this server published (another server's reports
  // are served like any channel).
  bool own_report(const comm::RawMessage& m) const {
    s2c_lcm::bus_clients_t r{};
    return comm::decode(m.data, m.size, r) == comm::DecodeStatus::ok && r.server == "foxglove" &&
           r.listen == address;
  }

  // The bus handler: a copy for the server's thread, nothing else.
  void on_bus(const comm::RawMessage& m) {
    if (stopping.load() || m.channel == "LCM_SELF_TEST") return;  // udpm's own probe
    if (m.channel == comm::channel::kBusClients && own_report(m)) return;
    const int64_t n = int64_t(m.size);
    if (backlog.fetch_add(n) + n > o.backlog_bytes) {
      backlog.fetch_sub(n);
      count([](ServerStats& s) { ++s.backlog_dropped; });
      return;
    }
    auto p = std::make_shared<Pending>();
    p->channel = m.channel;
    p->bytes.assign(reinterpret_cast<const char*>(m.data), m.size);
    p->recv_utime = m.recv_utime;
    // Runs on the server's thread, which stop() joins before the Core can
    // go; a function posted after that never runs.
    ws->post([this, p] { process(*p); });
  }

  void send_all(const Json& j) {
    const std::string text = comm::json_line(j);
    for (const auto& [id, c] : clients) send(id, text, false);
  }

  void add_channel(Channel c) {
    by_topic[c.topic] = c.id;
    channels[c.id] = c;
    count([&](ServerStats& s) { s.channels = int64_t(channels.size()); });
    send_all(advertise({c}));
  }

  // The channel id of a bus channel carrying `type`: advertised on first sight,
  // advertised again under a new id when the type changes.
  uint32_t channel_for(const std::string& topic, const std::string& type) {
    auto it = by_topic.find(topic);
    if (it != by_topic.end()) {
      if (channels[it->second].schema_name == type) return it->second;
      const uint32_t old = it->second;
      log("channel " + topic + " now carries " + type + " (was " + channels[old].schema_name +
          "): advertised again");
      channels.erase(old);
      by_topic.erase(it);
      for (auto& [id, c] : clients) c.subs.forget_channel(old);
      latest.erase(old);
      send_all(unadvertise({old}));
    }
    Channel c;
    c.id = next_channel++;
    c.topic = topic;
    c.schema_name = type;
    c.schema = comm::json_line(comm::json_schema(type));
    log("advertising " + topic + " (" + type + ") as channel " + std::to_string(c.id));
    add_channel(c);
    return c.id;
  }

  bool subscribed(uint32_t channel) const {
    for (const auto& [id, c] : clients)
      if (!c.subs.of_channel(channel).empty()) return true;
    return false;
  }

  // Sends one message to every subscription on the channel; drops a client
  // whose queue would pass queue_bytes.
  void deliver(uint32_t channel, int64_t utime, const std::string& payload) {
    const uint64_t ns = utime > 0 ? uint64_t(utime) * 1000 : 0;
    std::vector<int64_t> slow;
    int64_t sent = 0, bytes = 0;
    for (auto& [id, c] : clients) {
      for (uint32_t sub : c.subs.of_channel(channel)) {
        const std::string frame = message_data(sub, ns, payload);
        const size_t queued = ws->buffered(id);
        if (int64_t(queued + frame.size()) > o.queue_bytes) {
          log("client " + std::to_string(id) + " (" + c.peer + ") dropped: queue full (" + std::to_string(queued) +
              " bytes waiting, limit " + std::to_string(o.queue_bytes) + ", on " + channels[channel].topic +
              "): a stalled or slow client");
          slow.push_back(id);
          break;
        }
        if (send(id, frame, true)) ++sent, ++c.sent, bytes += int64_t(frame.size());
      }
    }
    for (int64_t id : slow) {
      clients.erase(id);
      ws->close(id, "too slow: queue over " + std::to_string(o.queue_bytes) + " bytes");
    }
    count([&](ServerStats& s) {
      s.sent += sent;
      s.sent_bytes += bytes;
      s.dropped_slow += int64_t(slow.size());
      s.clients = int64_t(clients.size());
    });
    if (!slow.empty()) publish_status();
  }

  void process(const Pending& p) {
    backlog.fetch_sub(int64_t(p.bytes.size()));
    count([](ServerStats& s) { ++s.bus_messages; });
    const std::string type = comm::type_of(p.bytes.data(), p.bytes.size());
    Json j;
    std::string why;
    if (type.empty()) {
      why = "no s2c type has this fingerprint";
    } else {
      try {
        j = comm::to_json(p.bytes.data(), p.bytes.size(), type);
      } catch (const comm::DecodeError& e) {
        why = e.what();
      }
    }
    if (!why.empty()) {
      count([](ServerStats& s) { ++s.undecoded; });
      if (undecoded_logged.size() < 64 && undecoded_logged.insert(p.channel).second)
        log("channel " + p.channel + ": a message does not decode (" + why + "); such messages are skipped");
      return;
    }
    const uint32_t id = channel_for(p.channel, type);
    latest[id] = {p.recv_utime, p.bytes, type};
    if (subscribed(id)) deliver(id, p.recv_utime, comm::json_line(j));
    if (type != "trial_state_t") return;
    latest_trial = {p.recv_utime, p.bytes, type};
    const bool scene = subscribed(kSceneId), filter = subscribed(kFilterId);
    if (!scene && !filter) return;
    s2c_lcm::trial_state_t m{};
    if (comm::decode(p.bytes.data(), p.bytes.size(), m) != comm::DecodeStatus::ok) return;
    if (scene) deliver(kSceneId, m.utime, comm::json_line(scene_update(m, o.scene)));
    if (filter) deliver(kFilterId, m.utime, comm::json_line(filter_sample(m)));
  }

  // The channel's latest message for a new subscription: (log time, JSON
  // payload); nullopt before the channel's first message.
  std::optional<std::pair<int64_t, std::string>> latest_payload(uint32_t channel) const {
    if (channel == kSceneId || channel == kFilterId) {
      if (latest_trial.bytes.empty()) return std::nullopt;
      s2c_lcm::trial_state_t m{};
      if (comm::decode(latest_trial.bytes.data(), latest_trial.bytes.size(), m) != comm::DecodeStatus::ok)
        return std::nullopt;
      if (channel == kSceneId) return std::make_pair(m.utime, comm::json_line(scene_update(m, o.scene)));
      return std::make_pair(m.utime, comm::json_line(filter_sample(m)));
    }
    auto it = latest.find(channel);
    if (it == latest.end()) return std::nullopt;
    const Latest& l = it->second;
    return std::make_pair(l.utime, comm::json_line(comm::to_json(l.bytes.data(), l.bytes.size(), l.type)));
  }

  // Sends each new subscription of client `id` its channel's latest message.
  void send_latest(int64_t id, const std::vector<std::pair<uint32_t, uint32_t>>& added) {
    for (const auto& [sub, channel] : added) {
      auto msg = latest_payload(channel);
      if (!msg) continue;
      const uint64_t ns = msg->first > 0 ? uint64_t(msg->first) * 1000 : 0;
      const std::string frame = message_data(sub, ns, msg->second);
      if (send(id, frame, true)) {
        auto it = clients.find(id);
        if (it != clients.end()) ++it->second.sent;
        count([&](ServerStats& s) {
          ++s.sent;
          s.sent_bytes += int64_t(frame.size());
        });
      }
    }
  }

  void bad_request(int64_t id, Level level, const std::string& why) {
    send(id, comm::json_line(status(level, why)), false);
    auto it = clients.find(id);
    if (it != clients.end()) ++it->second.refused;
    count([](ServerStats& s) { ++s.bad_requests; });
  }

  WsHandlers handlers() {
    WsHandlers h;
    h.open = [this](int64_t id, const std::string& peer) {
      clients[id].peer = peer;
      clients[id].connected_utime = comm::utime_now();
      count([&](ServerStats& s) {
        ++s.accepted;
        s.clients = int64_t(clients.size());
      });
      log("client " + std::to_string(id) + " connected from " + peer);
      send(id, comm::json_line(server_info(o.name, session_id)), false);
      std::vector<Channel> all;
      for (const auto& [cid, c] : channels) all.push_back(c);
      send(id, comm::json_line(advertise(all)), false);
      publish_status();
    };
    h.close = [this](int64_t id, const std::string& why) {
      auto it = clients.find(id);
      if (it == clients.end()) return;  // dropped by us: counted then
      log("client " + std::to_string(id) + " (" + it->second.peer + ") " + why);
      clients.erase(it);
      count([&](ServerStats& s) {
        ++s.disconnected;
        s.clients = int64_t(clients.size());
      });
      publish_status();
    };
    h.text = [this](int64_t id, const std::string& text) {
      auto it = clients.find(id);
      if (it == clients.end()) return;
      ParsedRequest r = parse_request(text);
      if (!r.request) return bad_request(id, Level::error, r.error);
      std::vector<std::pair<uint32_t, uint32_t>> added;  // (subscription, channel)
      for (const auto& w : it->second.subs.apply(*r.request, channels, &added)) bad_request(id, Level::warning, w);
      send_latest(id, added);
    };
    h.binary = [this](int64_t id, const std::string&) {
      if (clients.count(id))
        bad_request(id, Level::error, "binary client messages (publishing, service calls) are not offered");
    };
    h.log = [this](const std::string& line) { log(line); };
    return h;
  }
};

namespace {

std::string host_of(const ServerOptions& o) {
  const std::string host = o.listen == "localhost" ? "127.0.0.1" : o.listen;
  in_addr a{};
  if (::inet_pton(AF_INET, host.c_str(), &a) != 1)
    throw_input(o.where_listen, "listen", o.listen, "expected an IPv4 address or localhost");
  return host;
}

}  // namespace

Server::Server(comm::Bus& bus, ServerOptions options) : core_(std::make_shared<Core>()), bus_(bus) {
  Core& k = *core_;
  k.o = std::move(options);
  if (k.o.port < 0 || k.o.port > 65535)
    throw_input(k.o.where_port, "port", std::to_string(k.o.port), "expected 0..65535");
  if (k.o.queue_bytes < 1024 || k.o.queue_bytes > (int64_t(1) << 34))
    throw_input(k.o.where_queue, "queue-bytes", std::to_string(k.o.queue_bytes), "expected 1024..17179869184 bytes");
  if (k.o.status_ms < 0 || k.o.status_ms > 3600000)
    throw_input("foxglove", "status_ms", std::to_string(k.o.status_ms), "expected 0..3600000");
  if (k.o.backlog_bytes < 1024) throw_input("foxglove", "backlog_bytes", std::to_string(k.o.backlog_bytes), ">= 1024");
  WsOptions w;
  w.host = host_of(k.o);
  w.port = uint16_t(k.o.port);
  w.subprotocol = kSubprotocol;
  k.session_id = std::to_string(std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count());
  try {
    k.ws = std::make_unique<WsServer>(w, k.handlers());
  } catch (const std::system_error& e) {
    const auto c = e.code();
    if (c == std::errc::address_in_use)
      throw_input(k.o.where_port, "port", std::to_string(k.o.port), "a free port (this one is in use)");
    if (c == std::errc::address_not_available)
      throw_input(k.o.where_listen, "listen", k.o.listen, "an address of this machine");
    throw_input(k.o.where_listen, "listen", k.o.listen + ":" + std::to_string(k.o.port),
                std::string("an address to listen on (") + c.message() + ")");
  }
  Channel scene{kSceneId, kSceneTopic, "json", kSceneSchemaName, comm::json_line(scene_update_schema())};
  Channel filter{kFilterId, kFilterTopic, "json", kFilterSchemaName, comm::json_line(filter_sample_schema())};
  for (const Channel& c : {scene, filter}) {
    k.by_topic[c.topic] = c.id;
    k.channels[c.id] = c;
  }
  k.st.channels = int64_t(k.channels.size());
  k.bus = &bus;
  k.address = (k.o.listen == "localhost" ? std::string("127.0.0.1") : k.o.listen) + ":" + std::to_string(k.ws->port());
  k.ws->start();
  std::shared_ptr<Core> core = core_;
  sub_id_ = bus.subscribe_raw(".*", [core](const comm::RawMessage& m) { core->on_bus(m); });
  if (k.o.status_ms > 0)
    k.timer = std::thread([core] {
      std::unique_lock<std::mutex> l(core->timer_mu);
      while (!core->timer_stop) {
        core->ws->post([c = core.get()] { c->publish_status(); });
        core->timer_cv.wait_for(l, std::chrono::milliseconds(core->o.status_ms), [&] { return core->timer_stop; });
      }
    });
}

Server::~Server() { stop(); }

void Server::stop() {
  Core& k = *core_;
  if (k.stopping.exchange(true)) return;
  {
    std::lock_guard<std::mutex> l(k.timer_mu);
    k.timer_stop = true;
  }
  k.timer_cv.notify_all();
  if (k.timer.joinable()) k.timer.join();
  bus_.unsubscribe(sub_id_);
  k.ws->stop();
}

uint16_t Server::port() const { return core_->ws->port(); }

std::string Server::address() const { return core_->address; }

ServerStats Server::stats() const {
  std::lock_guard<std::mutex> l(core_->mu);
  return core_->st;
}

}  // namespace s2c::foxglove
