// Peer text: UTF-8/NUL validation, terminal-safe printing, the line throttle.
#include <gtest/gtest.h>

#include "backend/base/text.h"

using namespace s2c;

TEST(Text, ValidTextAcceptsUtf8AndRefusesNulAndMalformedSequences) {
  EXPECT_TRUE(valid_text(""));
  EXPECT_TRUE(valid_text("ui:alice@lab-pc:4242"));
  EXPECT_TRUE(valid_text("Zürich – 東京 🤖"));
  EXPECT_FALSE(valid_text(std::string("op\0x", 4)));  // embedded NUL
  EXPECT_FALSE(valid_text("\xC3"));                    // truncated 2-byte sequence
  EXPECT_FALSE(valid_text("\xC0\xAF"));                // overlong '/'
  EXPECT_FALSE(valid_text("\xE0\x80\xAF"));            // overlong 3-byte
  EXPECT_FALSE(valid_text("\xED\xA0\x80"));            // UTF-16 surrogate
  EXPECT_FALSE(valid_text("\xF4\x90\x80\x80"));        // above U+10FFFF
  EXPECT_FALSE(valid_text("\xFF"));
  EXPECT_FALSE(valid_text("abc\x80"));                  // lone continuation byte
}

TEST(Text, PrintableEscapesControlsAndBadBytesAndCutsLongText) {
  EXPECT_EQ(printable("plain text"), "plain text");
  EXPECT_EQ(printable("\x1b[2J\x1b]0;owned\x07"), "\\x1B[2J\\x1B]0;owned\\x07");
  EXPECT_EQ(printable("a\nb\rc\x7f"), "a\\x0Ab\\x0Dc\\x7F");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("caf\xC3\xA9"), "caf\xC3\xA9");            // valid UTF-8 kept
  EXPECT_EQ(printable("\xC2\x9B" "31m"), "\\xC2\\x9B31m");       // C1 CSI escaped
  EXPECT_EQ(printable("bad\xFF"), "bad\\xFF");
  EXPECT_EQ(printable("back\\slash"), "back\\\\slash");            // unambiguous
  std::string big(60000, 'x');
  std::string p = printable(big, 80);
  EXPECT_EQ(p, std::string(80, 'x') + "...(60000 bytes)");
  // A multi-byte character cut by the limit is escaped, not split.
  EXPECT_EQ(printable("ab\xC3\xA9", 3), "ab\\xC3...(4 bytes)");
  // Whatever goes in, nothing below 0x20 (or DEL) comes out.
  std::string all;
  for (int c = 0; c < 256; ++c) all.push_back(char(c));
  for (char c : printable(all, 1000)) {
    EXPECT_GE(static_cast<unsigned char>(c), 0x20);
    EXPECT_NE(c, '\x7f');
  }
}

TEST(Text, LineThrottleAllowsNPerPeriodAndCountsTheRest) {
  LineThrottle t(3, 1'000'000);
  int allowed = 0;
  for (int i = 0; i < 100; ++i) allowed += t.allow(1000 + i);
  EXPECT_EQ(allowed, 3);
  EXPECT_EQ(t.take_suppressed(), 97);
  EXPECT_EQ(t.take_suppressed(), 0);
  EXPECT_TRUE(t.allow(1'001'000));  // a new period
  EXPECT_EQ(t.suppressed_total(), 97);
}
