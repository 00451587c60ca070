#include "backend/comm/auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cctype>
#include <limits>
#include <stdexcept>

#include "backend/base/error.h"
#include "backend/base/fileio.h"

namespace s2c::comm {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Hex text → bytes when the trimmed text is nothing but an even number of hex
// digits; nullopt otherwise (the file is then raw bytes).
std::optional<std::string> decode_hex(const std::string& text) {
  size_t b = 0, e = text.size();
  while (b < e && is_space(text[b])) ++b;
  while (e > b && is_space(text[e - 1])) --e;
  if (b == e || (e - b) % 2 != 0) return std::nullopt;
  std::string out;
  out.reserve((e - b) / 2);
  for (size_t i = b; i < e; i += 2) {
    int hi = hex_value(text[i]), lo = hex_value(text[i + 1]);
    if (hi < 0 || lo < 0) {
      OPENSSL_cleanse(out.data(), out.size());
      return std::nullopt;
    }
    out.push_back(static_cast<char>(hi * 16 + lo));
  }
  return out;
}

}  // namespace

HmacKey HmacKey::from_bytes(const std::string& bytes, const std::string& where) {
  if (bytes.size() < kMinKeyBytes)
    throw_input(where, "key length", std::to_string(bytes.size()) + " bytes",
                "expected at least " + std::to_string(kMinKeyBytes) +
                    " bytes (e.g. openssl rand -hex 32 > console.key)");
  HmacKey k;
  k.bytes_ = bytes;
  return k;
}

HmacKey HmacKey::from_file(const std::string& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const InputError&) {
    throw_input(path, "key file", path, "cannot read it (does it exist?)");
  }
  std::optional<std::string> hex = decode_hex(text);
  const std::string& raw = hex ? *hex : text;
  try {
    HmacKey k = from_bytes(raw, path);
    OPENSSL_cleanse(text.data(), text.size());
    if (hex) OPENSSL_cleanse(hex->data(), hex->size());
    return k;
  } catch (...) {
    OPENSSL_cleanse(text.data(), text.size());
    if (hex) OPENSSL_cleanse(hex->data(), hex->size());
    throw;
  }
}

HmacKey& HmacKey::operator=(const HmacKey& o) {
  if (this != &o) {
    OPENSSL_cleanse(bytes_.data(), bytes_.size());
    bytes_ = o.bytes_;
  }
  return *this;
}

HmacKey::~HmacKey() { OPENSSL_cleanse(bytes_.data(), bytes_.size()); }

std::array<uint8_t, kHmacBytes> hmac_sha256(const HmacKey& key, const void* data, size_t size) {
  std::array<uint8_t, kHmacBytes> out{};
  unsigned int len = 0;
  if (key.size() > static_cast<size_t>(std::numeric_limits<int>::max()) ||
      HMAC(EVP_sha256(), key.bytes().data(), static_cast<int>(key.size()),
           static_cast<const unsigned char*>(data), size, out.data(), &len) == nullptr ||
      len != kHmacBytes)
    throw std::runtime_error("HMAC-SHA256 failed (OpenSSL)");
  return out;
}

std::vector<uint8_t> signed_bytes(const s2c_lcm::operator_cmd_t& cmd) {
  s2c_lcm::operator_cmd_t c = cmd;
  c.hmac.clear();
  c.nhmac = 0;
  return encode(c);
}

void sign(s2c_lcm::operator_cmd_t& cmd, const HmacKey& key) {
  auto bytes = signed_bytes(cmd);
  auto mac = hmac_sha256(key, bytes.data(), bytes.size());
  cmd.hmac.assign(mac.begin(), mac.end());
  cmd.nhmac = static_cast<int16_t>(kHmacBytes);
}

bool verify(const s2c_lcm::operator_cmd_t& cmd, const HmacKey& key) {
  if (cmd.hmac.size() != kHmacBytes || cmd.nhmac != static_cast<int16_t>(kHmacBytes)) return false;
  auto bytes = signed_bytes(cmd);
  auto mac = hmac_sha256(key, bytes.data(), bytes.size());
  return CRYPTO_memcmp(mac.data(), cmd.hmac.data(), kHmacBytes) == 0;
}

bool ReplayGuard::fresh(const std::string& sender, int64_t seq) const {
  auto it = last_.find(sender);
  return it == last_.end() || seq > it->second.seq;
}

bool ReplayGuard::accept(const std::string& sender, int64_t seq, int64_t utime) {
  if (!fresh(sender, seq)) return false;
  last_[sender] = Entry{seq, utime};
  return true;
}

std::optional<int64_t> ReplayGuard::last(const std::string& sender) const {
  auto it = last_.find(sender);
  if (it == last_.end()) return std::nullopt;
  return it->second.seq;
}

void ReplayGuard::prune(int64_t before_utime) {
  for (auto it = last_.begin(); it != last_.end();) {
    if (it->second.utime < before_utime) it = last_.erase(it);
    else ++it;
  }
}

const char* to_string(AuthResult r) {
  switch (r) {
    case AuthResult::ok: return "ok";
    case AuthResult::missing_hmac: return "missing hmac";
    case AuthResult::bad_hmac: return "bad hmac";
    case AuthResult::replayed: return "replayed seq";
    case AuthResult::stale: return "utime outside the freshness window";
  }
  return "?";
}

AuthResult CommandAuthenticator::check_hmac(const s2c_lcm::operator_cmd_t& cmd) const {
  if (!key_) return AuthResult::ok;
  if (cmd.hmac.empty() || cmd.nhmac == 0) return AuthResult::missing_hmac;
  return verify(cmd, *key_) ? AuthResult::ok : AuthResult::bad_hmac;
}

AuthResult CommandAuthenticator::check(const s2c_lcm::operator_cmd_t& cmd, int64_t now_utime) {
  AuthResult r = check_hmac(cmd);
  if (r != AuthResult::ok) return r;
  // Overflow-safe |utime - now| > window.
  if (cmd.utime < now_utime - window_us_ || cmd.utime > now_utime + window_us_) return AuthResult::stale;
  if (replay_.size() >= kPruneAbove) replay_.prune(now_utime - window_us_);
  return replay_.accept(cmd.sender, cmd.seq, cmd.utime) ? AuthResult::ok : AuthResult::replayed;
}

}  // namespace s2c::comm
