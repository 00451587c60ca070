#include "tests/tools/hostile_publisher.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

namespace s2c::test {
namespace {

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

uint64_t splitmix(uint64_t& s) {
  uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Big-endian LCM encoding by hand, so strings can hold any bytes (the
// generated encoders stop at a NUL) and length fields can lie.
struct Enc {
  std::vector<uint8_t> b;
  void u(uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) b.push_back(uint8_t(v >> (8 * i)));
  }
  void i64(int64_t v) { u(uint64_t(v), 8); }
  void i32(int32_t v) { u(uint32_t(v), 4); }
  void i16(int16_t v) { u(uint16_t(v), 2); }
  void i8(int8_t v) { b.push_back(uint8_t(v)); }
  void f32(float f) {
    uint32_t v;
    std::memcpy(&v, &f, 4);
    u(v, 4);
  }
  void str(const std::string& s) {
    i32(int32_t(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
};

struct RawCmd {
  int64_t utime = 0, session = 0, seq = 0;
  std::string sender = "hostile";
  int8_t command = 0;
  std::string role, method;
  int32_t round_id = 0;
  std::string text, override_;
  float human[2] = {0, 0};
  std::vector<uint8_t> hmac;
};

std::vector<uint8_t> encode_cmd(const RawCmd& c) {
  Enc e;
  e.i64(s2c_lcm::operator_cmd_t::getHash());
  e.i64(c.utime);
  e.i64(c.session);
  e.i64(c.seq);
  e.str(c.sender);
  e.i8(c.command);
  e.str(c.role);
  e.str(c.method);
  e.i32(c.round_id);
  e.str(c.text);
  e.str(c.override_);
  e.f32(c.human[0]);
  e.f32(c.human[1]);
  e.i16(int16_t(c.hmac.size()));
  e.b.insert(e.b.end(), c.hmac.begin(), c.hmac.end());
  return e.b;
}

// The MAC over exactly these bytes (nhmac = 0), as a peer holding the key would compute it.
void sign_raw(RawCmd& c, const comm::HmacKey& key) {
  c.hmac.clear();
  auto bytes = encode_cmd(c);
  auto mac = comm::hmac_sha256(key, bytes.data(), bytes.size());
  c.hmac.assign(mac.begin(), mac.end());
}

std::vector<uint8_t> encode_pose(int64_t utime, const std::string& id, const float pos[3], const float q[4],
                                 bool valid) {
  Enc e;
  e.i64(s2c_lcm::tracker_pose_t::getHash());
  e.i64(utime);
  e.str(id);
  for (int k = 0; k < 3; ++k) e.f32(pos[k]);
  for (int k = 0; k < 4; ++k) e.f32(q[k]);
  e.i8(valid ? 1 : 0);
  return e.b;
}

const std::string& evil_string(uint64_t r) {
  static const std::vector<std::string> s = {
      "hostile",
      std::string("op\0erator", 9),                                  // NUL inside
      std::string("\0", 1),                                          // only a NUL
      "\xff\xfe\xc0\xaf not utf-8 \xed\xa0\x80",                     // invalid UTF-8, surrogate
      "\x1b[2J\x1b[H\x1b]0;owned\x07\x1b[31mred\x1b[0m",             // terminal escapes
      "line\r\nconsole: e-stop cleared (forged log line)\n",         // log injection
      std::string(60000, 'A'),                                       // 60 KB
      std::string(20000, '\x1b') + std::string(20000, '\x9b'),       // 40 KB of ESC and CSI
      "attacker",
      "goal",
  };
  // 60 KB and 40 KB strings are rare (bandwidth); the rest equally likely.
  uint64_t k = r % 64;
  if (k == 0) return s[6];
  if (k == 1) return s[7];
  const size_t small[] = {0, 1, 2, 3, 4, 5, 8, 9};
  return s[small[k % 8]];
}

float evil_float(uint64_t r) {
  const float v[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                     -std::numeric_limits<float>::infinity(), 1e30f, -1e30f, 3.4e38f, 1e-45f, 0.f};
  return v[r % 8];
}

const char* const kUnknownChannels[] = {"HOSTILE_FLOOD", "ROBOT_STATE_", "tracker_pose", "X", "OPERATOR_CMD2"};
const char* const kInputChannels[] = {"OPERATOR_CMD", "ROBOT_STATE", "TRACKER_POSE"};

}  // namespace

HostilePublisher::HostilePublisher(HostileOptions o) : o_(std::move(o)), rng_(o_.seed) {
  bus_ = std::make_unique<comm::Bus>(o_.url);
  ears_ = std::make_unique<comm::Bus>(o_.url);
  ears_->subscribe<s2c_lcm::console_status_t>(
      comm::channel::kConsoleStatus,
      [this](const s2c_lcm::console_status_t& m, const comm::MessageInfo&) { session_.store(m.session_id); });
  // Genuine samples (fresh, finite) to mutate and re-date; our own re-dated
  // copies are hours off and never taken.
  ears_->subscribe_raw(comm::channel::kTrackerPose, [this](const comm::RawMessage& m) {
    s2c_lcm::tracker_pose_t p{};
    if (comm::decode(m.data, m.size, p) != comm::DecodeStatus::ok) return;
    if (!p.valid || std::llabs(p.utime - wall_us()) > 1'000'000) return;
    if (p.tracker_id != "robot" && p.tracker_id != "human") return;
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(p.position[k]) || std::fabs(p.position[k]) > 20) return;
    double n = 0;
    for (int k = 0; k < 4; ++k) n += double(p.orientation[k]) * p.orientation[k];
    if (!(std::fabs(n - 1) < 0.01)) return;
    std::lock_guard<std::mutex> l(mu_);
    (p.tracker_id == "robot" ? last_robot_pose_ : last_human_pose_).assign(m.data, m.data + m.size);
  });
  ears_->subscribe_raw(comm::channel::kRobotState, [this](const comm::RawMessage& m) {
    s2c_lcm::robot_state_t s{};
    if (comm::decode(m.data, m.size, s) != comm::DecodeStatus::ok) return;
    if (std::llabs(s.utime - wall_us()) > 1'000'000 || !std::isfinite(s.q[0])) return;
    std::lock_guard<std::mutex> l(mu_);
    last_robot_state_.assign(m.data, m.data + m.size);
  });
  ears_->subscribe_raw(comm::channel::kOperatorCmd, [this](const comm::RawMessage& m) {
    s2c_lcm::operator_cmd_t c{};
    if (comm::decode(m.data, m.size, c) != comm::DecodeStatus::ok) return;
    if (c.sender != o_.genuine_sender) return;
    std::lock_guard<std::mutex> l(mu_);
    if (c.seq <= genuine_max_seq_) return;  // our own replay
    genuine_max_seq_ = c.seq;
    genuine_cmds_.emplace_back(m.data, m.data + m.size);
    if (genuine_cmds_.size() > 64) genuine_cmds_.erase(genuine_cmds_.begin());
  });
}

HostilePublisher::~HostilePublisher() { stop(); }

void HostilePublisher::start() {
  if (thread_.joinable()) return;
  ears_->start_receive_thread();
  stop_ = false;
  running_ = true;
  thread_ = std::thread([this] { loop(); });
}

void HostilePublisher::stop() {
  stop_ = true;
  join();
}

void HostilePublisher::join() {
  if (thread_.joinable()) thread_.join();
  if (ears_ && ears_->receiving()) ears_->stop_receive_thread();
}

std::map<std::string, int64_t> HostilePublisher::counts() const {
  std::lock_guard<std::mutex> l(mu_);
  return counts_;
}

void HostilePublisher::note(const char* kind, size_t size) {
  {
    std::lock_guard<std::mutex> l(mu_);
    ++counts_[kind];
  }
  ++total_;
  bytes_ += int64_t(size);
}

void HostilePublisher::loop() {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto period = std::chrono::duration<double>(1.0 / o_.rate_hz);
  int64_t n = 0;
  while (!stop_.load() && n < o_.max_messages) {
    const auto due = t0 + std::chrono::duration_cast<Clock::duration>(period * double(n));
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    elapsed_s_.store(t);
    if (t >= o_.duration_s) break;
    if (Clock::now() < due) std::this_thread::sleep_until(due);
    try {
      send_one(splitmix(rng_));
    } catch (const std::exception&) {  // a message our own encoder refused: count it, go on
      note("encode_refused", 0);
    }
    ++n;
  }
  elapsed_s_.store(std::chrono::duration<double>(Clock::now() - t0).count());
  running_ = false;
}

void HostilePublisher::send_one(uint64_t r) {
  const int64_t now = wall_us();
  const int64_t session = session_.load();
  auto rnd = [&]() { return splitmix(rng_); };
  auto pub = [&](const char* kind, const std::string& ch, const std::vector<uint8_t>& b) {
    bus_->publish_raw(ch, b.data(), b.size());
    note(kind, b.size());
  };
  // A plausible command with evil strings; the caller picks the forgery.
  auto forged = [&](int8_t command) {
    RawCmd c;
    c.utime = now;
    c.session = session;
    c.seq = now + int64_t(rnd() % 1000);
    c.sender = evil_string(rnd());
    c.command = command;
    c.role = evil_string(rnd());
    c.method = evil_string(rnd());
    c.round_id = int32_t(rnd() % 4);
    c.text = evil_string(rnd());
    c.override_ = (rnd() % 2) ? evil_string(rnd()) : std::string("robot");
    c.human[0] = (rnd() % 2) ? evil_float(rnd()) : 1.f;
    c.human[1] = evil_float(rnd());
    return c;
  };
  // Commands a forger would send; never ESTOP (the test e-stops) and never a
  // valid RESET_ESTOP.
  const int8_t kinds[] = {s2c_lcm::operator_cmd_t::ARM,        s2c_lcm::operator_cmd_t::START,
                          s2c_lcm::operator_cmd_t::ABORT,      s2c_lcm::operator_cmd_t::ANNOTATE,
                          s2c_lcm::operator_cmd_t::EXPORT,     s2c_lcm::operator_cmd_t::RESET_ESTOP,
                          s2c_lcm::operator_cmd_t::HUMAN_INPUT, s2c_lcm::operator_cmd_t::JOB,
                          int8_t(99),                          int8_t(-1)};
  const bool window = estop_window_.load();
  uint64_t k = r % 1000;
  if (window && k < 150) {  // forged resets while e-stopped (an e-stop, forged or not, is obeyed)
    RawCmd c = forged(s2c_lcm::operator_cmd_t::RESET_ESTOP);
    switch (rnd() % 4) {
      case 0: c.session = session + 1; break;            // wrong session
      case 1: c.hmac.assign(32, uint8_t(rnd())); break;  // bad HMAC
      case 2:                                            // no HMAC (wrong session without a key)
        if (!o_.key) c.session = session + 2;
        break;
      case 3:  // MACed, with a NUL in the sender (without a key: wrong session)
        c.sender = std::string("re\0set", 6);
        if (o_.key) sign_raw(c, *o_.key);
        else c.session = session + 3;
        break;
    }
    pub("forged_reset_estop", comm::channel::kOperatorCmd, encode_cmd(c));
    return;
  }
  k = rnd() % 1000;
  if (k < 120) {  // garbage
    std::vector<uint8_t> b(rnd() % 200);
    for (auto& x : b) x = uint8_t(rnd());
    pub("garbage", kInputChannels[rnd() % 3], b);
  } else if (k < 220) {  // a valid encoding cut short
    RawCmd c = forged(kinds[rnd() % 10]);
    c.sender = "trunc";
    c.role = c.method = c.text = "x";
    auto b = encode_cmd(c);
    b.resize(rnd() % b.size());
    pub("truncated", kInputChannels[rnd() % 3], b);
  } else if (k < 300) {  // another type's fingerprint, or a flipped one
    std::vector<uint8_t> b;
    std::string ch;
    if (rnd() % 2) {
      s2c_lcm::robot_state_t s{};
      s.utime = now;
      s.quaternion[0] = 1;
      b = comm::encode(s);
      ch = (rnd() % 2) ? comm::channel::kTrackerPose : comm::channel::kOperatorCmd;
    } else {
      RawCmd c = forged(s2c_lcm::operator_cmd_t::ARM);
      c.sender = "fp";
      b = encode_cmd(c);
      b[rnd() % 8] ^= uint8_t(1 + rnd() % 255);
      ch = comm::channel::kOperatorCmd;
    }
    pub("wrong_fingerprint", ch, b);
  } else if (k < 380) {  // length fields that lie
    RawCmd c = forged(s2c_lcm::operator_cmd_t::ANNOTATE);
    c.sender = "len";
    auto b = encode_cmd(c);
    const int32_t lies[] = {0x7fffffff, int32_t(0x80000000), -1, 0, 1 << 24};
    const int32_t lie = lies[rnd() % 5];
    if (rnd() % 2) {  // the sender's length prefix (after 8 + 24 bytes)
      for (int i = 0; i < 4; ++i) b[32 + size_t(i)] = uint8_t(uint32_t(lie) >> (8 * (3 - i)));
    } else {  // nhmac: 2 bytes before the (empty) hmac at the end
      b[b.size() - 2] = uint8_t(uint32_t(lie) >> 8);
      b[b.size() - 1] = uint8_t(lie);
    }
    pub("absurd_length", comm::channel::kOperatorCmd, b);
  } else if (k < 620) {  // forged commands
    RawCmd c = forged(kinds[rnd() % 10]);
    switch (rnd() % 5) {
      case 0: c.session = session ^ int64_t(1 + rnd() % 1000); break;  // wrong session
      case 1: c.session = 0; break;
      case 2: break;                                                     // right session, no HMAC
      case 3: c.hmac.assign(32, 0); break;                               // bad HMAC
      case 4:
        c.hmac.resize(size_t(rnd() % 64));                                // wrong-length HMAC
        for (auto& x : c.hmac) x = uint8_t(rnd());
        break;
    }
    pub("forged_cmd", comm::channel::kOperatorCmd, encode_cmd(c));
  } else if (k < 660) {  // a genuine signed command again, byte for byte
    std::vector<uint8_t> b;
    {
      std::lock_guard<std::mutex> l(mu_);
      if (!genuine_cmds_.empty()) b = genuine_cmds_[rnd() % genuine_cmds_.size()];
    }
    if (b.empty()) return;
    pub("replayed_cmd", comm::channel::kOperatorCmd, b);
  } else if (k < 690) {  // correctly MACed, yet to be refused
    if (!o_.key) return;
    RawCmd c;
    c.session = session;
    if (rnd() % 2) {  // an hour old with a fresh seq: signed commands expire
      c.utime = now - 3'600'000'000;
      c.sender = "hostile-stale";
      c.seq = stale_seq_ = std::max(stale_seq_ + 1, now);
      c.command = s2c_lcm::operator_cmd_t::ANNOTATE;  // harmless when wrongly accepted, and visible
      c.text = kStaleText;
      sign_raw(c, *o_.key);
      pub("stale_signed", comm::channel::kOperatorCmd, encode_cmd(c));
    } else {  // a NUL byte in a string: refused, never misread
      c.utime = now;
      c.seq = now;
      c.sender = std::string("live-op\0x", 9);
      c.command = (rnd() % 2) ? s2c_lcm::operator_cmd_t::ABORT : s2c_lcm::operator_cmd_t::ANNOTATE;
      c.text = std::string("nul\0abort", 9);
      sign_raw(c, *o_.key);
      pub("signed_nul", comm::channel::kOperatorCmd, encode_cmd(c));
    }
  } else if (k < 790) {  // robot states out of range
    std::vector<uint8_t> raw;
    {
      std::lock_guard<std::mutex> l(mu_);
      raw = last_robot_state_;
    }
    s2c_lcm::robot_state_t s{};
    if (raw.empty() || comm::decode(raw.data(), raw.size(), s) != comm::DecodeStatus::ok) {
      s = {};
      s.quaternion[0] = 1;
    }
    s.utime = now;
    switch (rnd() % 8) {
      case 0: s.q[rnd() % 12] = std::numeric_limits<float>::quiet_NaN(); break;
      case 1: s.dq[rnd() % 12] = 1e30f; break;
      case 2: s.quaternion[0] = 2; s.quaternion[1] = s.quaternion[2] = s.quaternion[3] = 0; break;
      case 3: for (auto& x : s.quaternion) x = 0; break;
      case 4: s.mode = int8_t(7 + rnd() % 100); break;
      case 5: s.gyroscope[rnd() % 3] = evil_float(rnd() % 6); break;
      case 6: s.accelerometer[rnd() % 3] = std::numeric_limits<float>::infinity(); break;
      case 7: s.q[rnd() % 12] = 1e4f; break;
    }
    pub("bad_robot_state", comm::channel::kRobotState, comm::encode(s));
  } else if (k < 850) {  // a genuine pose again, dated in the future or the past
    std::vector<uint8_t> raw;
    {
      std::lock_guard<std::mutex> l(mu_);
      raw = (rnd() % 2) ? last_robot_pose_ : last_human_pose_;
    }
    s2c_lcm::tracker_pose_t p{};
    if (raw.empty() || comm::decode(raw.data(), raw.size(), p) != comm::DecodeStatus::ok) return;
    const bool future = rnd() % 2;
    const int64_t shifts[] = {3'600'000'000, 10'000'000, 500'000};
    p.utime += (future ? 1 : -1) * shifts[rnd() % 3];
    pub(future ? "tracker_future" : "tracker_past", comm::channel::kTrackerPose, comm::encode(p));
  } else if (k < 950) {  // tracker poses out of range
    float pos[3] = {0.5f, 0.2f, 0.3f}, q[4] = {1, 0, 0, 0};
    std::string id = (rnd() % 2) ? "robot" : "human";
    bool valid = true;
    switch (rnd() % 7) {
      case 0: pos[rnd() % 3] = std::numeric_limits<float>::quiet_NaN(); break;
      case 1: pos[rnd() % 3] = 1e6f; break;
      case 2: q[0] = 0; break;
      case 3: q[0] = q[1] = q[2] = q[3] = std::numeric_limits<float>::infinity(); break;
      case 4: id = "intruder"; break;
      case 5: id = std::string("robot\0", 6); break;
      case 6: id = evil_string(rnd()); pos[0] = evil_float(rnd()); valid = rnd() % 2; break;
    }
    pub("bad_tracker", comm::channel::kTrackerPose, encode_pose(now, id, pos, q, valid));
  } else {  // big messages on channels nobody subscribes to
    std::vector<uint8_t> b(1000 + rnd() % 59000);
    for (size_t i = 0; i < b.size(); i += 8) b[i] = uint8_t(rnd());
    pub("unknown_channel", kUnknownChannels[rnd() % 5], b);
  }
}

}  // namespace s2c::test
