// Operator-command HMAC: known vector, accept/reject, replay protection, key files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "backend/base/error.h"
#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::comm;
using namespace s2c::comm::testing;

namespace {

std::string hex(const uint8_t* p, size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

// The console's clock in these tests: the sample command's own send time.
constexpr int64_t kNow = 1717171719000000;

HmacKey key_a() { return HmacKey::from_bytes("0123456789abcdef-console-key-A"); }
HmacKey key_b() { return HmacKey::from_bytes("0123456789abcdef-console-key-B"); }

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("s2c_auth_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

void write(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

}  // namespace

TEST(Hmac, Rfc4231TestCase1) {
  auto key = HmacKey::from_bytes(std::string(20, '\x0b'));
  std::string data = "Hi There";
  auto mac = hmac_sha256(key, data.data(), data.size());
  EXPECT_EQ(hex(mac.data(), mac.size()),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
}

TEST(Hmac, CoversTheEncodingWithAnEmptyHmacField) {
  auto cmd = sample_operator_cmd();
  sign(cmd, key_a());
  ASSERT_EQ(cmd.nhmac, 32);
  ASSERT_EQ(cmd.hmac.size(), 32u);
  // The documented bytes: the LCM encoding (fingerprint first) with nhmac = 0.
  auto unsigned_cmd = cmd;
  unsigned_cmd.hmac.clear();
  unsigned_cmd.nhmac = 0;
  auto bytes = encode(unsigned_cmd);
  EXPECT_EQ(signed_bytes(cmd), bytes);
  auto mac = hmac_sha256(key_a(), bytes.data(), bytes.size());
  EXPECT_TRUE(std::equal(mac.begin(), mac.end(), cmd.hmac.begin()));
}

TEST(Hmac, AcceptsSignedRejectsWrongKeyTamperedAndMissing) {
  auto cmd = sample_operator_cmd();
  sign(cmd, key_a());
  EXPECT_TRUE(verify(cmd, key_a()));
  EXPECT_FALSE(verify(cmd, key_b()));

  auto tampered = [&](auto change) {
    auto c = cmd;
    change(c);
    return verify(c, key_a());
  };
  EXPECT_FALSE(tampered([](auto& c) { c.seq += 1; }));
  EXPECT_FALSE(tampered([](auto& c) { c.session_id = 43; }));
  EXPECT_FALSE(tampered([](auto& c) { c.command = s2c_lcm::operator_cmd_t::START; }));
  EXPECT_FALSE(tampered([](auto& c) { c.text = "human slipped!"; }));
  EXPECT_FALSE(tampered([](auto& c) { c.outcome_override = "robot"; }));
  EXPECT_FALSE(tampered([](auto& c) { c.human_cmd[0] = 0.51f; }));
  EXPECT_FALSE(tampered([](auto& c) { c.sender = "someone-else"; }));
  EXPECT_FALSE(tampered([](auto& c) { c.hmac[31] ^= 1; }));
  EXPECT_FALSE(tampered([](auto& c) {
    c.hmac.pop_back();
    c.nhmac = 31;
  }));

  CommandAuthenticator auth(key_a());
  EXPECT_TRUE(auth.hmac_required());
  auto missing = sample_operator_cmd();
  EXPECT_EQ(auth.check(missing, kNow), AuthResult::missing_hmac);
  auto wrong = sample_operator_cmd();
  sign(wrong, key_b());
  EXPECT_EQ(auth.check(wrong, kNow), AuthResult::bad_hmac);
  EXPECT_EQ(auth.check(cmd, kNow), AuthResult::ok);
}

TEST(Hmac, ReplayedAndOlderSequenceNumbersAreRejected) {
  CommandAuthenticator auth(key_a());
  auto c1 = sample_operator_cmd();
  c1.seq = 100;
  sign(c1, key_a());
  EXPECT_EQ(auth.check(c1, kNow), AuthResult::ok);
  EXPECT_EQ(auth.check(c1, kNow), AuthResult::replayed);  // the very same bytes again

  auto older = sample_operator_cmd();
  older.seq = 99;
  sign(older, key_a());
  EXPECT_EQ(auth.check(older, kNow), AuthResult::replayed);

  // Another sender has its own sequence.
  auto other = sample_operator_cmd();
  other.sender = "ctl@laptop";
  other.seq = 5;
  sign(other, key_a());
  EXPECT_EQ(auth.check(other, kNow), AuthResult::ok);

  // A forged command must not burn sequence numbers.
  auto forged = sample_operator_cmd();
  forged.seq = 1000;
  sign(forged, key_b());
  EXPECT_EQ(auth.check(forged, kNow), AuthResult::bad_hmac);
  auto next = sample_operator_cmd();
  next.seq = 101;
  sign(next, key_a());
  EXPECT_EQ(auth.check(next, kNow), AuthResult::ok);
  EXPECT_EQ(auth.replay().last("ui@operator"), 101);
}

TEST(Hmac, WithoutAKeyOnlyReplaysAreRejected) {
  CommandAuthenticator auth;
  EXPECT_FALSE(auth.hmac_required());
  auto c = sample_operator_cmd();
  EXPECT_EQ(auth.check(c, kNow), AuthResult::ok);
  EXPECT_EQ(auth.check(c, kNow), AuthResult::replayed);
}

TEST(Hmac, SignedCommandsExpireOutsideTheFreshnessWindow) {
  CommandAuthenticator auth(key_a(), 30'000'000);
  auto hour_old = sample_operator_cmd();
  hour_old.utime = kNow - 3600'000'000LL;
  hour_old.seq = 1;
  sign(hour_old, key_a());
  EXPECT_EQ(auth.check(hour_old, kNow), AuthResult::stale);
  auto future = sample_operator_cmd();
  future.utime = kNow + 31'000'000LL;
  future.seq = 2;
  sign(future, key_a());
  EXPECT_EQ(auth.check(future, kNow), AuthResult::stale);
  // Extreme values do not overflow into acceptance.
  auto extreme = sample_operator_cmd();
  extreme.utime = std::numeric_limits<int64_t>::min();
  extreme.seq = 3;
  sign(extreme, key_a());
  EXPECT_EQ(auth.check(extreme, kNow), AuthResult::stale);
  auto recent = sample_operator_cmd();
  recent.utime = kNow - 29'000'000LL;
  recent.seq = 4;
  sign(recent, key_a());
  EXPECT_EQ(auth.check(recent, kNow), AuthResult::ok);
  // An expired command does not burn the sender's sequence either.
  EXPECT_EQ(auth.replay().last(recent.sender), 4);
}

TEST(Hmac, ReplayTableStaysBoundedWithManySenders) {
  CommandAuthenticator auth;  // keyless: anyone can invent senders
  int64_t now = kNow;
  for (int i = 0; i < 5000; ++i) {
    auto c = sample_operator_cmd();
    c.sender = "flood-" + std::to_string(i);
    c.utime = now;
    c.seq = 1;
    ASSERT_EQ(auth.check(c, now), AuthResult::ok);
    now += 100'000;  // 10 senders a second: the window holds ~300 of them
  }
  EXPECT_LE(auth.replay().size(), CommandAuthenticator::kPruneAbove + 301);
  // A sender still inside the window keeps its replay protection.
  auto again = sample_operator_cmd();
  again.sender = "flood-4999";
  again.utime = now - 100'000;
  again.seq = 1;
  EXPECT_EQ(auth.check(again, now), AuthResult::replayed);
}

TEST(Hmac, SignedCommandSurvivesTheBus) {
  Bus bus("memq://");
  CommandAuthenticator auth(key_a());
  std::vector<AuthResult> results;
  bus.subscribe<s2c_lcm::operator_cmd_t>(channel::kOperatorCmd,
                                         [&](const s2c_lcm::operator_cmd_t& m, const MessageInfo&) {
                                           results.push_back(auth.check(m, kNow));
                                           return results.back() == AuthResult::ok;
                                         });
  auto cmd = sample_operator_cmd();
  sign(cmd, key_a());
  bus.publish(channel::kOperatorCmd, cmd);
  bus.publish(channel::kOperatorCmd, cmd);  // replay
  bus.drain();
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0], AuthResult::ok);
  EXPECT_EQ(results[1], AuthResult::replayed);
  EXPECT_EQ(bus.channel_stats(channel::kOperatorCmd).rejected_handler, 1);
}

TEST(KeyFile, HexAndRawFormats) {
  auto d = temp_dir("formats");
  std::string hex64 = "00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF";
  write(d / "hex.key", hex64 + "\n");
  auto k = HmacKey::from_file((d / "hex.key").string());
  ASSERT_EQ(k.size(), 32u);
  EXPECT_EQ(static_cast<uint8_t>(k.bytes()[1]), 0x11);
  EXPECT_EQ(static_cast<uint8_t>(k.bytes()[31]), 0xff);

  std::string raw = std::string("\x01\xfe\x00\x7f", 4) + "not hex at all, raw";
  write(d / "raw.key", raw);
  auto r = HmacKey::from_file((d / "raw.key").string());
  EXPECT_EQ(r.bytes(), raw);

  // Both forms give working keys that disagree with each other.
  auto cmd = sample_operator_cmd();
  sign(cmd, k);
  EXPECT_TRUE(verify(cmd, k));
  EXPECT_FALSE(verify(cmd, r));
  std::filesystem::remove_all(d);
}

TEST(KeyFile, ShortOrMissingKeysAreInputErrorsNamingTheFile) {
  auto d = temp_dir("bad");
  std::string short_hex = "0011223344556677";  // 8 bytes
  write(d / "short.key", short_hex + "\n");
  try {
    HmacKey::from_file((d / "short.key").string());
    ADD_FAILURE() << "accepted a short key";
  } catch (const InputError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find((d / "short.key").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("8 bytes"), std::string::npos) << msg;
    EXPECT_NE(msg.find("16"), std::string::npos) << msg;
    EXPECT_EQ(msg.find(short_hex), std::string::npos) << "the key leaked into: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
  }
  write(d / "empty.key", "");
  EXPECT_THROW(HmacKey::from_file((d / "empty.key").string()), InputError);
  try {
    HmacKey::from_file((d / "nope.key").string());
    ADD_FAILURE() << "accepted a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.key"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(d);
}
