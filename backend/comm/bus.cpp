#include "backend/comm/bus.h"

#include <cerrno>
#include <chrono>
#include <stdexcept>

#include "backend/base/error.h"

namespace s2c::comm {

namespace {
const char* kUrlExpected =
    "expected memq://, udpm://GROUP:PORT?ttl=0 (inside lcm-netns only), tcpq://HOST:PORT (an s2c lcm relay) "
    "or file://PATH";

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
}  // namespace

std::string channel_type(const std::string& ch) {
  if (ch == channel::kTrialState) return "trial_state_t";
  if (ch == channel::kRoundEvent) return "round_event_t";
  if (ch == channel::kConsoleStatus) return "console_status_t";
  if (ch == channel::kOperatorCmd) return "operator_cmd_t";
  if (ch == channel::kRobotState) return "robot_state_t";
  if (ch == channel::kRobotCmd) return "robot_cmd_t";
  if (ch == channel::kTrackerPose) return "tracker_pose_t";
  if (ch == channel::kBusClients) return "bus_clients_t";
  return "";
}

int64_t fingerprint_of(const void* data, size_t size) {
  if (size < 8) return 0;
  const auto* b = static_cast<const uint8_t*>(data);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | b[i];
  return static_cast<int64_t>(v);
}

int64_t Bus::monotonic_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Bus::Bus(const std::string& url) : url_(url) {
  if (url.empty()) throw_input("lcm", "url", url, kUrlExpected);
  const bool tcpq = starts_with(url, "tcpq://");
  if (!(starts_with(url, "memq://") || starts_with(url, "udpm://") || starts_with(url, "file://") || tcpq))
    throw_input("lcm", "url", url, kUrlExpected);
  lcm_ = std::make_unique<lcm::LCM>(url);
  if (!lcm_->good()) throw_input("lcm", "url", url, "LCM cannot open it");
  // liblcm 1.3.1's tcpq client returns a usable-looking LCM when the connect
  // fails (no socket behind it): refuse it here (backend/comm/relay.h).
  if (tcpq && lcm_->getFileno() < 0)
    throw_input("lcm", "url", url, "an s2c lcm relay listening there (nothing answered)");
}

Bus::~Bus() {
  stop_receive_thread();
  lcm_.reset();
}

bool Bus::publish_raw(const std::string& channel, const void* data, size_t size) noexcept {
  if (size > static_cast<size_t>(LCM_MAX_MESSAGE_SIZE)) {
    note_publish_failure(channel, "message too large for LCM");
    return false;
  }
  if (lcm_->publish(channel, data, static_cast<unsigned int>(size)) != 0) {
    note_publish_failure(channel, "LCM could not send it");
    return false;
  }
  return true;
}

void Bus::note_publish_failure(const std::string& channel, const char* why) noexcept {
  publish_failures_++;
  try {
    std::lock_guard<std::mutex> lock(mu_);
    last_publish_failure_ = channel + ": " + why;
  } catch (...) {  // out of memory for the text: the count is enough
  }
}

std::string Bus::last_publish_failure() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_publish_failure_;
}

void Bus::trampoline(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Sub* sub) {
  // Never let an exception unwind through LCM's C code.
  try {
    sub->fn(rbuf, channel);
  } catch (...) {
    sub->bus->note_handler_error(std::current_exception());
  }
}

Bus::SubscriptionId Bus::add(const std::string& channel,
                             std::function<void(const lcm::ReceiveBuffer*, const std::string&)> fn) {
  auto sub = std::make_unique<Sub>();
  sub->bus = this;
  sub->fn = std::move(fn);
  Sub* raw = sub.get();
  std::lock_guard<std::mutex> lock(mu_);
  // Subscribe under the lock so a concurrent unsubscribe cannot see a half-made entry.
  // LCM anchors a pattern as ^PATTERN$, which leaves the inner alternatives
  // of "A|B" unanchored ("A2" would match): group it so all of it is.
  raw->lcm_sub = lcm_->subscribeFunction<Sub*>("(" + channel + ")", &Bus::trampoline, raw);
  if (raw->lcm_sub == nullptr) throw std::runtime_error("LCM subscribe failed for channel " + channel);
  // Input channels can burst (trackers at several hundred Hz); keep more than LCM's 30.
  raw->lcm_sub->setQueueCapacity(1000);
  SubscriptionId id = next_id_++;
  subs_.emplace(id, std::move(sub));
  return id;
}

Bus::SubscriptionId Bus::subscribe_raw(const std::string& channel,
                                       std::function<void(const RawMessage&)> handler) {
  return add(channel, [h = std::move(handler)](const lcm::ReceiveBuffer* rbuf,
                                               const std::string& ch) {
    RawMessage m{ch, static_cast<const uint8_t*>(rbuf->data), rbuf->data_size, rbuf->recv_utime};
    h(m);
  });
}

void Bus::unsubscribe(SubscriptionId id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = subs_.find(id);
  if (it == subs_.end()) return;
  lcm_->unsubscribe(it->second->lcm_sub);
  // Kept until the Bus dies: a dispatch already under way may still hold it.
  retired_.push_back(std::move(it->second));
  subs_.erase(it);
}

void Bus::note_handler_error(std::exception_ptr e) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!pending_error_) pending_error_ = e;
}

std::exception_ptr Bus::take_handler_error() {
  std::lock_guard<std::mutex> lock(mu_);
  std::exception_ptr e = pending_error_;
  pending_error_ = nullptr;
  return e;
}

int Bus::wait_and_handle(int timeout_ms) {
  // LCM waits in select(), which a signal delivered to this thread cuts short
  // with EINTR (a timer signal, SIGINT or SIGTERM caught by a handler): no
  // message was handled and the transport is fine, so wait again for what is
  // left of the timeout (a zero timeout polls once more).
  const int64_t deadline = monotonic_us() + int64_t(timeout_ms) * 1000;
  // A tcpq:// connection the relay closed (liblcm 1.3.1 leaves no socket, and
  // its handleTimeout would FD_SET(-1)): a broken transport, not a wait.
  if (lcm_->getFileno() < 0) return -1;
  for (int tries = 0;; ++tries) {
    errno = 0;
    const int r = lcm_->handleTimeout(timeout_ms);
    if (r >= 0 || errno != EINTR) return r;
    if (tries >= 100) return 0;  // a signal storm: report a timeout, not a failure
    const int64_t left_us = deadline - monotonic_us();
    timeout_ms = left_us > 0 ? int((left_us + 999) / 1000) : 0;
  }
}

int Bus::handle(int timeout_ms) {
  const int r = wait_and_handle(timeout_ms < 0 ? 0 : timeout_ms);
  if (std::exception_ptr e = take_handler_error()) std::rethrow_exception(e);
  if (r < 0) throw std::runtime_error("LCM handle failed on " + url_);
  return r > 0 ? 1 : 0;
}

int Bus::drain(int max_messages) {
  int n = 0;
  while (n < max_messages && handle(0) > 0) ++n;
  return n;
}

void Bus::start_receive_thread() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] {
    while (!stop_.load()) {
      int r = wait_and_handle(50);
      if (std::exception_ptr e = take_handler_error()) {
        handler_errors_++;
        std::string what = "unknown exception";
        try {
          std::rethrow_exception(e);
        } catch (const std::exception& x) {
          what = x.what();
        } catch (...) {
        }
        std::lock_guard<std::mutex> lock(mu_);
        last_error_ = what;
      }
      if (r < 0) {
        // A broken transport: do not spin; the health ages tell the console.
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  });
}

void Bus::stop_receive_thread() {
  if (!thread_.joinable()) return;
  stop_ = true;
  thread_.join();
}

std::string Bus::last_handler_error() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_error_;
}

}  // namespace s2c::comm
