#include "backend/comm/relay.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <thread>
#include <unordered_map>

#include "backend/base/error.h"
#include "backend/comm/bus.h"

namespace s2c::comm {

std::vector<std::string> relay_default_allow() {
  return {channel::kTrialState, channel::kRoundEvent, channel::kConsoleStatus, channel::kOperatorCmd};
}

std::vector<std::string> relay_default_read_only() { return {channel::kBusClients}; }

namespace {

// Longest SUBSCRIBE pattern / PUBLISH channel a client may send.
constexpr uint32_t kMaxChannelBytes = 4096;
constexpr size_t kReadChunk = 64 * 1024;

int64_t mono_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void put_u32(std::string& s, uint32_t v) {
  const uint32_t n = htonl(v);
  s.append(reinterpret_cast<const char*>(&n), 4);
}

uint32_t get_u32(const char* p) {
  uint32_t n;
  std::memcpy(&n, p, 4);
  return ntohl(n);
}

std::string peer_name(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = {0};
  ::inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

// A message for the clients: the whole server -> client frame, made once and
// shared by every queue it is in.
struct Frame {
  std::string bytes;
  int64_t queued_us = 0;
  bool message = true;  // false: the handshake answer (not counted as sent)
};

// A channel pattern of a client (or of the allow list).
// A client's is searched as "^" + text + "$", as liblcm anchors it (so
// "A|B" matches "A..." and "...B", like a handler subscribed to it); the allow
// list's must match the whole name.
struct Pattern {
  std::string text;
  std::optional<std::regex> re;  // none: std::regex cannot read it, matches everything
  bool whole = true;
  bool matches(const std::string& ch) const {
    if (!re) return true;
    return whole ? std::regex_match(ch, *re) : std::regex_search(ch, *re);
  }
};

}  // namespace

struct Relay::Core {
  Bus* bus = nullptr;
  RelayOptions o;
  std::vector<Pattern> allow, read_only;
  int listen_fd = -1, wake_fd = -1;
  sockaddr_in bound{};
  std::thread io;
  std::atomic<bool> stopping{false};

  struct Client {
    int64_t id = 0;
    int fd = -1;
    std::string peer;
    // I/O thread only.
    std::string in;             // bytes read, not yet parsed
    bool greeted = false;       // handshake received (and answered)
    int64_t accepted_us = 0;    // mono_us() at accept: the handshake deadline counts from it
    std::deque<std::shared_ptr<const Frame>> sending;  // taken from `queue`
    size_t offset = 0;          // bytes of sending.front() written
    std::set<std::string> refused_channels;
    // Guarded by mu.
    std::vector<Pattern> subs;
    std::unordered_map<std::string, bool> match_cache;  // channel -> any sub matches
    std::deque<std::shared_ptr<const Frame>> queue;
    int64_t queued_bytes = 0;   // queue + sending, not yet written
    bool ready = false;         // `greeted`, for other threads
    int64_t oldest_us = 0;      // queued_us of the oldest message not yet written (0: none)
    std::string drop_reason;    // set by the bus handler: the I/O thread closes it
    RelayClientInfo info;
  };

  mutable std::mutex mu;  // guards clients' shared parts, the list, stats, access_cache
  std::vector<std::shared_ptr<Client>> clients;
  std::unordered_map<std::string, uint8_t> access_cache;
  RelayStats st;
  int64_t next_id = 1;
  bool status_due = false;  // I/O thread: a client came or went, publish BUS_CLIENTS now

  void log(const std::string& line) const {
    if (o.log) {
      o.log(line);
    } else {
      std::fprintf(stderr, "s2c lcm relay: %s\n", line.c_str());
      std::fflush(stderr);
    }
  }

  // Under mu: stop() closes the eventfd under it, so a late bus handler
  // never writes to a closed (or reused) descriptor.
  void wake_locked() const {
    if (wake_fd < 0) return;
    const uint64_t one = 1;
    [[maybe_unused]] ssize_t r = ::write(wake_fd, &one, sizeof one);
  }

  // What clients may do on a channel, cached per channel name.
  enum Access : uint8_t { none = 0, receive = 1, publish = 2 };
  uint8_t access_locked(const std::string& ch) {
    auto it = access_cache.find(ch);
    if (it != access_cache.end()) return it->second;
    bool allowed = false, ro = false;
    for (const auto& p : allow) allowed = allowed || p.matches(ch);
    for (const auto& p : read_only) ro = ro || p.matches(ch);
    const uint8_t a = uint8_t((allowed || ro ? receive : none) | (allowed && !ro ? publish : none));
    if (access_cache.size() > 4096) access_cache.clear();
    access_cache.emplace(ch, a);
    return a;
  }

  static bool wants_locked(Client& c, const std::string& ch) {
    auto it = c.match_cache.find(ch);
    if (it != c.match_cache.end()) return it->second;
    bool ok = false;
    for (const auto& p : c.subs) ok = ok || p.matches(ch);
    if (c.match_cache.size() > 4096) c.match_cache.clear();
    c.match_cache.emplace(ch, ok);
    return ok;
  }

  // The bus handler: never touches a socket.
  void on_bus(const RawMessage& m) {
    if (stopping.load()) return;
    const int64_t t0 = mono_us();
    std::shared_ptr<Frame> frame;
    bool any = false;
    {
      std::lock_guard<std::mutex> l(mu);
      ++st.bus_messages;
      if (access_locked(m.channel) & receive) {
        for (auto& c : clients) {
          if (!c->drop_reason.empty() || !wants_locked(*c, m.channel)) continue;
          if (!frame) {
            frame = std::make_shared<Frame>();
            frame->bytes.reserve(12 + m.channel.size() + m.size);
            put_u32(frame->bytes, kPublish);
            put_u32(frame->bytes, uint32_t(m.channel.size()));
            frame->bytes += m.channel;
            put_u32(frame->bytes, uint32_t(m.size));
            frame->bytes.append(reinterpret_cast<const char*>(m.data), m.size);
            frame->queued_us = t0;
          }
          const int64_t n = int64_t(frame->bytes.size());
          if (c->queued_bytes + n > o.queue_bytes) {
            c->drop_reason = "queue full (" + std::to_string(c->queued_bytes) + " bytes waiting, limit " +
                             std::to_string(o.queue_bytes) + ", on " + m.channel + "): a stalled or slow client";
            c->queue.clear();
          } else {
            c->queue.push_back(frame);
            c->queued_bytes += n;
            if (c->oldest_us == 0) c->oldest_us = t0;
            ++st.forwarded;
            st.forwarded_bytes += n;
          }
          any = true;
        }
      }
      if (any) wake_locked();
      const int64_t dt = mono_us() - t0;
      if (dt > st.max_handler_us) st.max_handler_us = dt;
    }
  }

  void close_client(const std::shared_ptr<Client>& c, const std::string& why, int64_t RelayStats::*counter) {
    {
      std::lock_guard<std::mutex> l(mu);
      for (size_t i = 0; i < clients.size(); ++i)
        if (clients[i] == c) {
          clients.erase(clients.begin() + long(i));
          break;
        }
      if (c->greeted) --st.clients;
      ++(st.*counter);
    }
    if (c->greeted) status_due = true;
    ::close(c->fd);
    c->fd = -1;
    log("client " + std::to_string(c->id) + " (" + c->peer + ") " + why);
  }

  void accept_all() {
    for (;;) {
      sockaddr_in a{};
      socklen_t len = sizeof a;
      const int fd = ::accept4(listen_fd, reinterpret_cast<sockaddr*>(&a), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != ECONNABORTED)
          log(std::string("accept: ") + std::strerror(errno));
        return;
      }
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      auto c = std::make_shared<Client>();
      c->fd = fd;
      c->peer = peer_name(a);
      c->accepted_us = mono_us();
      {
        std::lock_guard<std::mutex> l(mu);
        c->id = next_id++;
        c->info.id = c->id;
        c->info.peer = c->peer;
        c->info.connected_utime = utime_now();
        ++st.accepted;
        clients.push_back(c);
      }
      log("client " + std::to_string(c->id) + " connected from " + c->peer);
    }
  }

  // Queues bytes for a client from the I/O thread (the handshake answer).
  void queue_raw(Client& c, std::string bytes) {
    auto f = std::make_shared<Frame>();
    f->bytes = std::move(bytes);
    f->queued_us = mono_us();
    f->message = false;
    std::lock_guard<std::mutex> l(mu);
    c.queued_bytes += int64_t(f->bytes.size());
    c.queue.push_back(std::move(f));
  }

  void on_publish(const std::shared_ptr<Client>& c, const std::string& ch, const char* data, size_t size) {
    uint8_t a;
    {
      std::lock_guard<std::mutex> l(mu);
      a = access_locked(ch);
      if (!(a & publish)) {
        ++st.refused;
        ++c->info.refused;
      }
    }
    if (!(a & publish)) {
      if (c->refused_channels.insert(ch).second && c->refused_channels.size() <= 64)
        log("client " + std::to_string(c->id) + " (" + c->peer + ") may not publish on '" + ch + "' (" +
            ((a & receive) ? "read-only" : "not in the allow list") + "); its messages there are dropped");
      return;
    }
    const bool sent = bus->publish_raw(ch, data, size);
    std::lock_guard<std::mutex> l(mu);
    if (sent) {
      ++st.published;
      ++c->info.published;
    } else {
      ++st.publish_failures;
    }
  }

  // Parses what the client sent. Returns "" or why the client must go.
  std::string parse(const std::shared_ptr<Client>& c) {
    std::string& in = c->in;
    size_t pos = 0;
    std::string err;
    for (;;) {
      const size_t avail = in.size() - pos;
      const char* p = in.data() + pos;
      if (!c->greeted) {
        if (avail < 8) break;
        if (get_u32(p) != kMagicClient) {
          err = "sent a bad handshake (not an LCM tcpq client)";
          break;
        }
        c->greeted = true;
        pos += 8;
        std::string hello;
        put_u32(hello, kMagicServer);
        put_u32(hello, kVersion);
        queue_raw(*c, std::move(hello));
        {
          std::lock_guard<std::mutex> l(mu);
          ++st.clients;
          c->ready = true;
        }
        status_due = true;
        continue;
      }
      if (avail < 8) break;
      const uint32_t type = get_u32(p), len = get_u32(p + 4);
      if (type != kPublish && type != kSubscribe && type != kUnsubscribe) {
        err = "sent an unknown message type " + std::to_string(type);
        break;
      }
      if (len > kMaxChannelBytes) {
        err = "sent a channel of " + std::to_string(len) + " bytes (limit " + std::to_string(kMaxChannelBytes) + ")";
        break;
      }
      if (avail < 8 + size_t(len)) break;
      std::string ch(p + 8, len);
      if (type == kPublish) {
        if (avail < 12 + size_t(len)) break;
        const uint32_t dlen = get_u32(p + 8 + len);
        if (int64_t(dlen) > o.max_message_bytes) {
          err = "sent a message of " + std::to_string(dlen) + " bytes on " + ch + " (limit " +
                std::to_string(o.max_message_bytes) + ")";
          break;
        }
        if (avail < 12 + size_t(len) + dlen) break;
        on_publish(c, ch, p + 12 + len, dlen);
        pos += 12 + size_t(len) + dlen;
        continue;
      }
      pos += 8 + size_t(len);
      std::lock_guard<std::mutex> l(mu);
      if (type == kSubscribe) {
        Pattern pat;
        pat.text = ch;
        pat.whole = false;
        try {
          pat.re.emplace("^" + ch + "$", std::regex::ECMAScript);
        } catch (const std::regex_error&) {
          pat.re.reset();  // the client filters again: sending it more is safe
        }
        c->subs.push_back(std::move(pat));
        c->info.subscriptions.push_back(ch);
      } else {
        for (size_t i = 0; i < c->subs.size(); ++i)
          if (c->subs[i].text == ch) {
            c->subs.erase(c->subs.begin() + long(i));
            c->info.subscriptions.erase(c->info.subscriptions.begin() + long(i));
            break;
          }
      }
      c->match_cache.clear();
      status_due = true;  // BUS_CLIENTS lists what each client subscribed to
    }
    in.erase(0, pos);
    return err;
  }

  // Reads what is there. Returns false when the client is gone (closed here).
  bool read_client(const std::shared_ptr<Client>& c) {
    char buf[kReadChunk];
    for (int rounds = 0; rounds < 16; ++rounds) {
      const ssize_t n = ::recv(c->fd, buf, sizeof buf, 0);
      if (n == 0) {
        close_client(c, "disconnected", &RelayStats::disconnected);
        return false;
      }
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        close_client(c, std::string("disconnected: ") + std::strerror(errno), &RelayStats::disconnected);
        return false;
      }
      c->in.append(buf, size_t(n));
      const std::string err = parse(c);
      if (!err.empty()) {
        close_client(c, "dropped: " + err, &RelayStats::dropped_bad);
        return false;
      }
      if (size_t(n) < sizeof buf) break;
    }
    return true;
  }

  // queued_us of the first message (not the handshake answer) not yet
  // written, 0 when none: `sending` first, then `queue`.
  static int64_t oldest_message_locked(const Client& c) {
    for (const auto& f : c.sending)
      if (f->message) return f->queued_us;
    for (const auto& f : c.queue)
      if (f->message) return f->queued_us;
    return 0;
  }

  // The status message (any thread).
  s2c_lcm::bus_clients_t status() const {
    s2c_lcm::bus_clients_t m{};
    m.utime = utime_now();
    m.server = "relay";
    m.listen = peer_name(bound);
    const int64_t now = mono_us();
    std::lock_guard<std::mutex> l(mu);
    m.accepted = st.accepted;
    m.dropped_slow = st.dropped_slow;
    m.dropped_bad = st.dropped_bad;
    for (const auto& c : clients) {
      if (!c->ready) continue;
      s2c_lcm::bus_client_t b{};
      b.id = c->id;
      b.peer = c->peer;
      b.connected_utime = c->info.connected_utime;
      b.channels = c->info.subscriptions;
      b.queue_bytes = c->queued_bytes;
      b.queue_limit = o.queue_bytes;
      b.sent = c->info.sent;
      b.refused = c->info.refused;
      b.lag_ms = c->oldest_us > 0 ? float(double(now - c->oldest_us) / 1000.0) : 0.f;
      m.clients.push_back(std::move(b));
    }
    sync_lengths(m);
    return m;
  }

  void publish_status() {
    const auto m = status();
    const bool ok = bus->publish(channel::kBusClients, m);
    std::lock_guard<std::mutex> l(mu);
    if (ok) ++st.status_published;
  }

  // Writes what it can without blocking. Returns false when the client is gone.
  bool write_client(const std::shared_ptr<Client>& c) {
    {
      std::lock_guard<std::mutex> l(mu);
      while (!c->queue.empty()) {
        c->sending.push_back(std::move(c->queue.front()));
        c->queue.pop_front();
      }
    }
    int64_t written = 0, done = 0, lag = -1;
    while (!c->sending.empty()) {
      iovec iov[64];
      int n = 0;
      for (size_t i = 0; i < c->sending.size() && n < 64; ++i, ++n) {
        const std::string& b = c->sending[i]->bytes;
        const size_t off = i == 0 ? c->offset : 0;
        iov[n].iov_base = const_cast<char*>(b.data() + off);
        iov[n].iov_len = b.size() - off;
      }
      msghdr mh{};
      mh.msg_iov = iov;
      mh.msg_iovlen = size_t(n);
      const ssize_t w = ::sendmsg(c->fd, &mh, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (w < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        close_client(c, std::string("disconnected: ") + std::strerror(errno), &RelayStats::disconnected);
        return false;
      }
      written += w;
      size_t left = size_t(w);
      while (left > 0 && !c->sending.empty()) {
        const size_t rest = c->sending.front()->bytes.size() - c->offset;
        if (left >= rest) {
          left -= rest;
          if (c->sending.front()->message) {
            lag = mono_us() - c->sending.front()->queued_us;
            ++done;
          }
          c->sending.pop_front();
          c->offset = 0;
        } else {
          c->offset += left;
          left = 0;
        }
      }
    }
    if (written > 0) {
      std::lock_guard<std::mutex> l(mu);
      c->oldest_us = oldest_message_locked(*c);
      c->queued_bytes -= written;
      c->info.sent += done;
      st.sent += done;
      if (lag >= 0) {
        c->info.last_lag_us = lag;
        if (lag > c->info.max_lag_us) c->info.max_lag_us = lag;
      }
    }
    return true;
  }

  void run() {
    std::vector<pollfd> fds;
    std::vector<std::shared_ptr<Client>> order;
    int64_t next_status = mono_us();
    while (!stopping.load()) {
      fds.clear();
      order.clear();
      fds.push_back({wake_fd, POLLIN, 0});
      fds.push_back({listen_fd, POLLIN, 0});
      std::vector<std::pair<std::shared_ptr<Client>, std::string>> to_drop;
      {
        std::lock_guard<std::mutex> l(mu);
        for (auto& c : clients) {
          if (!c->drop_reason.empty()) {
            to_drop.emplace_back(c, c->drop_reason);
            continue;
          }
          short ev = POLLIN;
          if (!c->queue.empty() || !c->sending.empty()) ev |= POLLOUT;
          fds.push_back({c->fd, ev, 0});
          order.push_back(c);
        }
      }
      for (auto& [c, why] : to_drop) close_client(c, "dropped: " + why, &RelayStats::dropped_slow);
      const int64_t now = mono_us();
      for (size_t i = 0; i < order.size(); ++i) {
        const auto& c = order[i];
        if (c->greeted || now - c->accepted_us < o.handshake_ms * 1000) continue;
        close_client(c, "dropped: no tcpq handshake within " + std::to_string(o.handshake_ms) + " ms",
                     &RelayStats::dropped_bad);
        fds[i + 2].fd = -1;  // poll() skips it
      }
      if (o.status_ms > 0 && (status_due || now >= next_status)) {
        status_due = false;
        next_status = now + o.status_ms * 1000;
        publish_status();
      }
      const int r = ::poll(fds.data(), nfds_t(fds.size()), 200);
      if (r < 0) {
        if (errno == EINTR) continue;
        log(std::string("poll: ") + std::strerror(errno));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      if (fds[0].revents & POLLIN) {
        uint64_t v;
        [[maybe_unused]] ssize_t n = ::read(wake_fd, &v, sizeof v);
      }
      for (size_t i = 0; i < order.size(); ++i) {
        const auto& c = order[i];
        const short rev = fds[i + 2].revents;
        if (c->fd < 0) continue;
        bool alive = true;
        if (rev & (POLLIN | POLLHUP | POLLERR)) alive = read_client(c);
        // Write whatever is queued now (the poll may have slept through a wake).
        if (alive) {
          bool has;
          {
            std::lock_guard<std::mutex> l(mu);
            has = !c->queue.empty() || !c->sending.empty();
            if (!c->drop_reason.empty()) has = false;
          }
          if (has) write_client(c);
        }
      }
      if (fds[1].revents & POLLIN) accept_all();
    }
  }
};

namespace {

sockaddr_in parse_listen(const RelayOptions& o) {
  const std::string& s = o.listen;
  const std::string expected = "expected HOST:PORT, HOST an IPv4 address or localhost, PORT 0..65535";
  const size_t colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size()) throw_input(o.where_listen, "listen", s, expected);
  std::string host = s.substr(0, colon);
  const std::string port = s.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    throw_input(o.where_listen, "listen", s, expected);
  const long p = std::stol(port);
  if (p > 65535) throw_input(o.where_listen, "listen", s, expected);
  if (host == "localhost") host = "127.0.0.1";
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(uint16_t(p));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) throw_input(o.where_listen, "listen", s, expected);
  return a;
}

}  // namespace

Relay::Relay(Bus& bus, RelayOptions options) : core_(std::make_shared<Core>()), bus_(bus) {
  Core& k = *core_;
  k.bus = &bus;
  k.o = std::move(options);
  if (k.o.queue_bytes < 1024 || k.o.queue_bytes > (int64_t(1) << 34))
    throw_input(k.o.where_queue, "queue-bytes", std::to_string(k.o.queue_bytes), "expected 1024..17179869184 bytes");
  if (k.o.max_message_bytes < 1 || k.o.max_message_bytes > (int64_t(1) << 30))
    throw_input("relay", "max_message_bytes", std::to_string(k.o.max_message_bytes), "expected 1..1073741824");
  if (k.o.handshake_ms < 100 || k.o.handshake_ms > 600000)
    throw_input("relay", "handshake_ms", std::to_string(k.o.handshake_ms), "expected 100..600000");
  if (k.o.status_ms < 0 || k.o.status_ms > 3600000)
    throw_input("relay", "status_ms", std::to_string(k.o.status_ms), "expected 0..3600000");
  if (k.o.allow.empty()) throw_input(k.o.where_allow, "allow", "", "expected at least one channel pattern");
  auto patterns = [](const std::vector<std::string>& list, const std::string& where, const char* field) {
    std::vector<Pattern> out;
    for (const auto& a : list) {
      if (a.empty()) throw_input(where, field, a, "expected a channel pattern (a regular expression)");
      Pattern p;
      p.text = a;
      try {
        p.re.emplace(a, std::regex::ECMAScript);
      } catch (const std::regex_error& e) {
        throw_input(where, field, a, std::string("a regular expression (") + e.what() + ")");
      }
      out.push_back(std::move(p));
    }
    return out;
  };
  k.allow = patterns(k.o.allow, k.o.where_allow, "allow");
  k.read_only = patterns(k.o.read_only, k.o.where_read_only, "read-only");
  sockaddr_in addr = parse_listen(k.o);

  k.listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (k.listen_fd < 0) throw std::runtime_error(std::string("relay: socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(k.listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(k.listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(k.listen_fd, 16) != 0) {
    const int e = errno;
    ::close(k.listen_fd);
    k.listen_fd = -1;
    throw_input(k.o.where_listen, "listen", k.o.listen,
                e == EADDRINUSE ? "a free port (this one is in use)"
                : e == EADDRNOTAVAIL ? "an address of this machine"
                                     : std::string("an address to listen on (") + std::strerror(e) + ")");
  }
  socklen_t len = sizeof k.bound;
  ::getsockname(k.listen_fd, reinterpret_cast<sockaddr*>(&k.bound), &len);
  k.wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (k.wake_fd < 0) {
    ::close(k.listen_fd);
    throw std::runtime_error(std::string("relay: eventfd: ") + std::strerror(errno));
  }
  std::shared_ptr<Core> core = core_;
  sub_id_ = bus.subscribe_raw(".*", [core](const RawMessage& m) { core->on_bus(m); });
  k.io = std::thread([core] { core->run(); });
}

Relay::~Relay() { stop(); }

void Relay::stop() {
  Core& k = *core_;
  if (k.stopping.exchange(true)) return;
  bus_.unsubscribe(sub_id_);
  {
    std::lock_guard<std::mutex> l(k.mu);
    k.wake_locked();
  }
  if (k.io.joinable()) k.io.join();
  std::vector<std::shared_ptr<Core::Client>> left;
  int wake_fd = -1;
  {
    std::lock_guard<std::mutex> l(k.mu);
    left.swap(k.clients);
    k.st.clients = 0;
    std::swap(wake_fd, k.wake_fd);
  }
  if (wake_fd >= 0) ::close(wake_fd);
  for (auto& c : left)
    if (c->fd >= 0) ::close(c->fd), c->fd = -1;
  if (k.listen_fd >= 0) ::close(k.listen_fd), k.listen_fd = -1;
}

uint16_t Relay::port() const { return ntohs(core_->bound.sin_port); }

std::string Relay::address() const { return peer_name(core_->bound); }

s2c_lcm::bus_clients_t Relay::bus_clients() const { return core_->status(); }

RelayStats Relay::stats() const {
  std::lock_guard<std::mutex> l(core_->mu);
  return core_->st;
}

std::vector<RelayClientInfo> Relay::clients() const {
  std::lock_guard<std::mutex> l(core_->mu);
  std::vector<RelayClientInfo> v;
  for (const auto& c : core_->clients) {
    RelayClientInfo i = c->info;
    i.queued_bytes = c->queued_bytes;
    i.lag_us = c->oldest_us > 0 ? mono_us() - c->oldest_us : 0;
    v.push_back(std::move(i));
  }
  return v;
}

}  // namespace s2c::comm
