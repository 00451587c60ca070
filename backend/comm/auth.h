// Operator-command authentication: HMAC-SHA256 (OpenSSL) over the encoded
// operator_cmd_t, key files, and replay protection by (sender, seq).
//
// The bytes covered are the full LCM encoding of the command (8-byte
// fingerprint first) with nhmac = 0 and hmac empty; docs/CONSOLE.md spells
// them out for implementers in other languages.
//
//   auto key = comm::HmacKey::from_file("console.key");   // InputError naming the file
//   comm::sign(cmd, key);                                  // sender side
//   comm::CommandAuthenticator auth(key);                  // console side
//   if (auth.check(cmd) != comm::AuthResult::ok) reject;
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "backend/comm/messages.h"

namespace s2c::comm {

inline constexpr size_t kHmacBytes = 32;    // SHA-256 output
inline constexpr size_t kMinKeyBytes = 16;  // shorter keys are refused

// A secret key (wiped from memory when destroyed).
class HmacKey {
 public:
  // Key file: either hex text (only hex digits, even count, surrounding
  // whitespace and a final newline allowed; `openssl rand -hex 32 > console.key`)
  // or raw bytes (anything else, used as is: `openssl rand 32 > console.key`).
  // At least 16 bytes after decoding. Missing, unreadable or short → InputError
  // naming the file (the key itself is never printed).
  static HmacKey from_file(const std::string& path);
  // `where` names the source in errors.
  static HmacKey from_bytes(const std::string& bytes, const std::string& where = "key");

  HmacKey(const HmacKey& o) : bytes_(o.bytes_) {}
  HmacKey& operator=(const HmacKey& o);
  ~HmacKey();

  const std::string& bytes() const { return bytes_; }
  size_t size() const { return bytes_.size(); }

 private:
  HmacKey() = default;
  std::string bytes_;
};

// HMAC-SHA256 of arbitrary bytes.
std::array<uint8_t, kHmacBytes> hmac_sha256(const HmacKey& key, const void* data, size_t size);

// The exact bytes the HMAC covers: encode(cmd) with nhmac = 0 and hmac = {}.
std::vector<uint8_t> signed_bytes(const s2c_lcm::operator_cmd_t& cmd);

// Sets cmd.hmac (32 bytes) and cmd.nhmac; everything else must be final.
void sign(s2c_lcm::operator_cmd_t& cmd, const HmacKey& key);

// True when cmd carries exactly 32 HMAC bytes equal (constant-time compare)
// to the HMAC of its signed bytes.
bool verify(const s2c_lcm::operator_cmd_t& cmd, const HmacKey& key);

// Replays: per sender, seq must strictly increase. Senders should start seq at
// their current time in microseconds so a restarted UI stays monotonic.
// Commands from an earlier console session are refused by their session_id
// (random per session, so also across stores), and old ones by the freshness
// window, so an entry whose last command is older than the window can go:
// prune() keeps the table bounded whatever number of senders appears.
class ReplayGuard {
 public:
  bool fresh(const std::string& sender, int64_t seq) const;
  // Records seq (sent at `utime`) as the sender's latest; returns false (and
  // records nothing) when it is not fresh.
  bool accept(const std::string& sender, int64_t seq, int64_t utime = 0);
  std::optional<int64_t> last(const std::string& sender) const;
  // Forgets senders whose latest command was sent before `before_utime`.
  void prune(int64_t before_utime);
  size_t size() const { return last_.size(); }

 private:
  struct Entry {
    int64_t seq = 0, utime = 0;
  };
  std::map<std::string, Entry> last_;
};

enum class AuthResult { ok, missing_hmac, bad_hmac, replayed, stale };
const char* to_string(AuthResult r);

// The console's gate for OPERATOR_CMD (the session-id check and the e-stop
// exception are the console's). With a key: the HMAC must verify; then the
// command's utime must be within `window_us` of the console's clock (a
// signed command captured earlier, e.g. from a round log, expires); then the
// seq must be fresh. Without a key: HMACs are ignored, the rest holds. A
// sender's seq advances only when the whole check passes, so forged commands
// cannot burn sequence numbers.
class CommandAuthenticator {
 public:
  static constexpr int64_t kDefaultWindowUs = 30'000'000;
  static constexpr size_t kPruneAbove = 256;  // senders kept before old ones are pruned

  CommandAuthenticator() = default;
  explicit CommandAuthenticator(HmacKey key, int64_t window_us = kDefaultWindowUs)
      : key_(std::move(key)), window_us_(window_us) {}

  bool hmac_required() const { return key_.has_value(); }
  void set_window_us(int64_t w) { window_us_ = w; }
  int64_t window_us() const { return window_us_; }
  // `now_utime`: the console's wall clock (microseconds since the epoch).
  AuthResult check(const s2c_lcm::operator_cmd_t& cmd, int64_t now_utime);
  // The HMAC part alone (no replay bookkeeping), e.g. for an e-stop that is
  // accepted regardless but logged as authenticated or not.
  AuthResult check_hmac(const s2c_lcm::operator_cmd_t& cmd) const;
  const ReplayGuard& replay() const { return replay_; }

 private:
  std::optional<HmacKey> key_;
  int64_t window_us_ = kDefaultWindowUs;
  ReplayGuard replay_;
};

}  // namespace s2c::comm
