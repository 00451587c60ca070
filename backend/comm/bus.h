// The LCM bus: one lcm::LCM behind a small typed interface.
//
//   comm::Bus bus("memq://");                       // unit tests: in-process
//   bus.subscribe<s2c_lcm::robot_state_t>(comm::channel::kRobotState,
//       [&](const s2c_lcm::robot_state_t& m, const comm::MessageInfo& info) { ... });
//   bus.publish(comm::channel::kTrialState, state);
//   bus.handle(10);  // or bus.start_receive_thread();
//   auto health = bus.link_health();               // -> console_status_t.links
//
// Decoding is ours, from the raw buffer: a buffer that does not decode
// (truncated, garbage, absurd lengths) or that carries another type's
// fingerprint is counted per channel in link_health() and never reaches the
// handler. A handler may return bool: false counts the message as rejected
// (wrong session, bad HMAC, out of range) and it does not refresh the
// channel's age or rate, so the watchdog only ever sees accepted data.
//
// URLs: memq:// (in-process; a Bus only hears itself, so share one Bus between
// in-process parts), file://PATH?mode=r|w (LCM's own log provider), and
// udpm://239.255.76.67:7667?ttl=0 — on development machines only inside
// tests/tools/lcm-netns (see docs/CONSOLE.md).
// An empty URL is refused: LCM would silently pick the multicast default.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "backend/comm/link_health.h"
#include "backend/comm/messages.h"

namespace s2c::comm {

struct MessageInfo {
  const std::string& channel;  // the channel it arrived on
  int64_t recv_utime;          // LCM receive time, microseconds since the epoch
  size_t size;                 // encoded bytes
  bool text_ok = true;         // false: a string holds NUL or invalid UTF-8 (TextPolicy::flag only)
};

// What a typed subscription does with a message whose strings are not text
// (DecodeStatus::bad_text): reject it like a malformed one (the default), or
// deliver it with MessageInfo::text_ok = false for a receiver that must still
// act on its other fields (the console's e-stop).
enum class TextPolicy { reject, flag };

struct RawMessage {
  const std::string& channel;
  const uint8_t* data;
  size_t size;
  int64_t recv_utime;
};

class Bus {
 public:
  using SubscriptionId = int64_t;

  // Throws InputError naming the URL when it is empty, of an unknown scheme,
  // or LCM cannot open it.
  explicit Bus(const std::string& url);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  const std::string& url() const { return url_; }

  // Encodes (fixing length fields from the vectors) and publishes. Never
  // throws: returns false when the message cannot be encoded (a string with
  // a NUL byte, a vector too long) or LCM could not send; failures are
  // counted in publish_failures() and the latest reason kept.
  template <class T>
  bool publish(const std::string& channel, const T& msg) noexcept {
    std::vector<uint8_t> buf;
    try {
      buf = encode(msg);
    } catch (const std::exception& e) {
      note_publish_failure(channel, e.what());
      return false;
    }
    return publish_raw(channel, buf.data(), buf.size());
  }
  bool publish_raw(const std::string& channel, const void* data, size_t size) noexcept;
  int64_t publish_failures() const { return publish_failures_.load(); }
  std::string last_publish_failure() const;

  // Typed subscription. `channel` is an LCM channel pattern (a regular
  // expression anchored at both ends; plain names match themselves). The
  // handler is `void(const T&, const MessageInfo&)` or `bool(...)`: returning
  // false counts the message as rejected. Handlers run on the thread calling
  // handle()/drain() or on the receive thread; they must not unsubscribe.
  template <class T, class F>
  SubscriptionId subscribe(const std::string& channel, F handler, TextPolicy text = TextPolicy::reject);

  // Every message on matching channels, undecoded and uncounted (for logging).
  SubscriptionId subscribe_raw(const std::string& channel,
                               std::function<void(const RawMessage&)> handler);
  // Stops delivery to that handler (its callable is kept alive until the Bus
  // is destroyed, so a dispatch in flight on the receive thread stays valid).
  void unsubscribe(SubscriptionId id);

  // Waits up to timeout_ms (0: do not wait) for one message and dispatches it.
  // Returns 1 when a message was handled, 0 on timeout. Throws
  // std::runtime_error on an LCM failure, and rethrows the first exception a
  // handler threw during this call.
  int handle(int timeout_ms);
  // Dispatches every message already waiting (at most max_messages); returns the count.
  int drain(int max_messages = 100000);

  // A background thread that calls handle() until stopped (or the Bus is
  // destroyed). Handler exceptions there are counted, not propagated.
  void start_receive_thread();
  void stop_receive_thread();
  bool receiving() const { return thread_.joinable(); }
  int64_t handler_errors() const { return handler_errors_.load(); }
  std::string last_handler_error() const;

  // Per-channel health for every typed subscription (and any channel seen).
  std::vector<s2c_lcm::link_health_t> link_health() const {
    return links_.snapshot(monotonic_us());
  }
  ChannelStats channel_stats(const std::string& channel) const { return links_.stats(channel); }
  const LinkMonitor& links() const { return links_; }

  // Steady-clock microseconds (the time base of link health).
  static int64_t monotonic_us();

 private:
  struct Sub {
    Bus* bus = nullptr;
    lcm::Subscription* lcm_sub = nullptr;
    std::function<void(const lcm::ReceiveBuffer*, const std::string&)> fn;
  };
  static void trampoline(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Sub* sub);
  SubscriptionId add(const std::string& channel,
                     std::function<void(const lcm::ReceiveBuffer*, const std::string&)> fn);
  // handleTimeout, waiting again when a signal interrupts the wait (EINTR).
  int wait_and_handle(int timeout_ms);
  void note_handler_error(std::exception_ptr e);
  void note_publish_failure(const std::string& channel, const char* why) noexcept;
  std::exception_ptr take_handler_error();

  std::string url_;
  mutable std::mutex mu_;  // guards subs_, pending_error_, last_error_
  std::map<SubscriptionId, std::unique_ptr<Sub>> subs_;
  std::vector<std::unique_ptr<Sub>> retired_;
  SubscriptionId next_id_ = 1;
  std::exception_ptr pending_error_;
  std::string last_error_, last_publish_failure_;
  std::atomic<int64_t> handler_errors_{0};
  std::atomic<int64_t> publish_failures_{0};
  LinkMonitor links_;
  std::unique_ptr<lcm::LCM> lcm_;  // after subs_: destroyed first, so no callback outlives its Sub
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

template <class T, class F>
Bus::SubscriptionId Bus::subscribe(const std::string& channel, F handler, TextPolicy text) {
  using R = std::invoke_result_t<F&, const T&, const MessageInfo&>;
  static_assert(std::is_void_v<R> || std::is_same_v<R, bool>,
                "Bus::subscribe handler must return void or bool");
  links_.watch(channel);
  return add(channel, [this, text, h = std::move(handler)](const lcm::ReceiveBuffer* rbuf,
                                                           const std::string& ch) mutable {
    T msg{};
    DecodeStatus st = decode(rbuf->data, rbuf->data_size, msg);
    const bool flagged = st == DecodeStatus::bad_text && text == TextPolicy::flag;
    if (st != DecodeStatus::ok && !flagged) {
      links_.record(ch, st == DecodeStatus::wrong_type ? Reject::wrong_type : Reject::malformed,
                    monotonic_us());
      return;
    }
    MessageInfo info{ch, rbuf->recv_utime, rbuf->data_size, !flagged};
    bool accepted = true;
    try {
      if constexpr (std::is_void_v<R>) {
        h(msg, info);
      } else {
        accepted = h(msg, info);
      }
    } catch (...) {
      links_.record(ch, Reject::by_handler, monotonic_us());
      throw;
    }
    links_.record(ch, accepted ? Reject::none : Reject::by_handler, monotonic_us());
  });
}

}  // namespace s2c::comm
