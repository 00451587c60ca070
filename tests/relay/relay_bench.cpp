// relay_bench: throughput and added latency of comm::Relay per client on
// loopback (docs/BENCHMARKS.md, "relay"). A memq:// bus in this process, the
// relay on 127.0.0.1, K liblcm tcpq:// clients subscribed to one channel, each
// handled on its own thread. Two phases per configuration:
//   latency: messages published at a paced rate; per message, the time from
//            publish to the handler of a local memq:// subscriber (the
//            baseline) and to each remote client's handler;
//   throughput: as fast as the clients take them, publishing M messages
//            and waiting until every client has them all (the publisher
//            waits when the slowest client is more than a window behind, so
//            no client is dropped): messages/s and MB/s per client.
//
//   relay_bench [--clients 1,4] [--sizes 200,4000,65536] [--rate 200] [--count 2000]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "backend/comm/bus.h"
#include "backend/comm/relay.h"

using namespace s2c;

namespace {

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::vector<long> parse_list(const char* s) {
  std::vector<long> v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::stol(item));
  return v;
}

struct Client {
  lcm::LCM lcm;
  std::atomic<int64_t> got{0};
  std::vector<int64_t> lat;  // by sequence number
  std::atomic<bool> stop{false};
  std::thread thread;
  explicit Client(const std::string& url, size_t n) : lcm(url), lat(n, -1) {
    lcm.subscribeFunction<Client*>("BENCH", &Client::on, this);
    thread = std::thread([this] {
      while (!stop && lcm.getFileno() >= 0) lcm.handleTimeout(20);
    });
  }
  ~Client() {
    stop = true;
    thread.join();
  }
  static void on(const lcm::ReceiveBuffer* rb, const std::string&, Client* self) {
    int64_t seq, t0;
    std::memcpy(&seq, rb->data, 8);
    std::memcpy(&t0, static_cast<const char*>(rb->data) + 8, 8);
    if (seq >= 0 && size_t(seq) < self->lat.size()) self->lat[size_t(seq)] = now_us() - t0;
    self->got++;
  }
};

double pct(std::vector<int64_t> v, double p) {
  v.erase(std::remove(v.begin(), v.end(), -1), v.end());
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return double(v[std::min(v.size() - 1, size_t(p * double(v.size())))]) / 1000.0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> clients = {1, 4}, sizes = {200, 4000, 65536};
  long rate = 200, count = 2000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--clients") clients = parse_list(argv[i + 1]);
    else if (a == "--sizes") sizes = parse_list(argv[i + 1]);
    else if (a == "--rate") rate = std::stol(argv[i + 1]);
    else if (a == "--count") count = std::stol(argv[i + 1]);
    else {
      std::fprintf(stderr, "relay_bench: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::printf("| clients | size B | local p50 / p99 ms | relay p50 / p99 ms | added p50 ms | max ms | "
              "throughput msg/s per client | MB/s per client |\n|---|---|---|---|---|---|---|---|\n");
  for (long k : clients) {
    for (long size : sizes) {
      comm::Bus bus("memq://");
      std::vector<int64_t> local(size_t(count), -1);
      bus.subscribe_raw("BENCH", [&](const comm::RawMessage& m) {
        int64_t seq, t0;
        std::memcpy(&seq, m.data, 8);
        std::memcpy(&t0, m.data + 8, 8);
        if (seq >= 0 && seq < count) local[size_t(seq)] = now_us() - t0;
      });
      comm::RelayOptions o;
      o.listen = "127.0.0.1:0";
      o.allow = {".*"};
      o.queue_bytes = int64_t(64) << 20;
      o.log = [](const std::string& l) { std::fprintf(stderr, "relay: %s\n", l.c_str()); };
      comm::Relay relay(bus, o);
      bus.start_receive_thread();
      const std::string url = "tcpq://127.0.0.1:" + std::to_string(relay.port());
      std::vector<std::unique_ptr<Client>> cs;
      for (long i = 0; i < k; ++i) cs.push_back(std::make_unique<Client>(url, size_t(count)));
      while (true) {  // every client subscribed
        size_t subs = 0;
        for (const auto& c : relay.clients()) subs += c.subscriptions.size();
        if (subs >= size_t(k)) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      std::string msg(size_t(std::max<long>(size, 16)), 'x');
      // Latency: paced.
      const int64_t period = 1000000 / rate;
      int64_t next = now_us();
      for (long i = 0; i < count; ++i) {
        const int64_t seq = i, t0 = now_us();
        std::memcpy(msg.data(), &seq, 8);
        std::memcpy(msg.data() + 8, &t0, 8);
        bus.publish_raw("BENCH", msg.data(), msg.size());
        next += period;
        std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::microseconds(next)));
      }
      auto all_got = [&](int64_t n) {
        for (auto& c : cs)
          if (c->got.load() < n) return false;
        return true;
      };
      const int64_t wait_end = now_us() + 10000000;
      while (!all_got(count) && now_us() < wait_end) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      std::vector<int64_t> remote;
      for (auto& c : cs) remote.insert(remote.end(), c->lat.begin(), c->lat.end());
      const double l50 = pct(local, 0.5), l99 = pct(local, 0.99), r50 = pct(remote, 0.5), r99 = pct(remote, 0.99),
                   rmax = pct(remote, 1.0);
      // Throughput: flat out, at most `window` messages ahead of the slowest client.
      for (auto& c : cs) c->got = 0;
      const int64_t window = std::max<int64_t>(8, (int64_t(8) << 20) / std::max<long>(size, 1));
      const long n = count * 4;
      const int64_t t_start = now_us();
      for (long i = 0; i < n; ++i) {
        const int64_t seq = -1;
        std::memcpy(msg.data(), &seq, 8);
        for (;;) {
          int64_t slow = INT64_MAX;
          for (auto& c : cs) slow = std::min(slow, c->got.load());
          if (i - slow < window) break;
          std::this_thread::yield();
        }
        bus.publish_raw("BENCH", msg.data(), msg.size());
      }
      const int64_t wait_end2 = now_us() + 30000000;
      while (!all_got(n) && now_us() < wait_end2) std::this_thread::sleep_for(std::chrono::microseconds(200));
      const double secs = double(now_us() - t_start) * 1e-6;
      const auto st = relay.stats();
      std::printf("| %ld | %ld | %.3f / %.3f | %.3f / %.3f | %.3f | %.1f | %.0f | %.1f |%s\n", k, size, l50, l99, r50,
                  r99, r50 - l50, rmax, double(n) / secs, double(n) * double(msg.size()) / secs / 1e6,
                  st.dropped_slow ? " (a client was dropped)" : "");
      std::fflush(stdout);
      cs.clear();
      bus.stop_receive_thread();
    }
  }
  return 0;
}
