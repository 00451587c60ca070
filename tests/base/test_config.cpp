#include <gtest/gtest.h>

#include "backend/base/config.h"
#include "backend/base/error.h"

using namespace s2c;

namespace {
struct Inner {
  double length = 5.2;
  int count = 3;
  std::string mode = "a";
  void visit(config::Visitor& v) {
    v.value("length", length, 1.0, 10.0, "a length (m)");
    v.value("count", count, 0, 100, "a count");
    v.value("mode", mode, {"a", "b"}, "a mode");
  }
};
struct Outer {
  bool flag = false;
  std::vector<int> widths{64, 64};
  int64_t steps = 1000;
  Inner inner;
  void visit(config::Visitor& v) {
    v.value("flag", flag, "a flag");
    v.value("widths", widths, 1, 4096, "layer widths");
    v.value("steps", steps, int64_t(1), int64_t(1e12), "steps");
    config::section(v, "inner", inner, "the inner section");
  }
};

std::string error_of(const std::string& text) {
  Outer o;
  try {
    config::load_text(text, "x.yaml", o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, LoadsValuesAndKeepsDefaults) {
  Outer o;
  config::load_text("flag: true\ninner:\n  length: 2.5\nwidths: [8, 16, 32]\nsteps: 1e6\n", "x.yaml", o);
  EXPECT_TRUE(o.flag);
  EXPECT_DOUBLE_EQ(o.inner.length, 2.5);
  EXPECT_EQ(o.inner.count, 3);
  EXPECT_EQ(o.widths, (std::vector<int>{8, 16, 32}));
  EXPECT_EQ(o.steps, 1000000);
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  std::string e = error_of("inner:\n  lenght: 2\n");
  EXPECT_NE(e.find("x.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("inner.lenght"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
}

TEST(Config, OutOfRangeAndMalformedValues) {
  EXPECT_NE(error_of("inner: {length: 20}").find("inner.length = '20': out of range"), std::string::npos);
  EXPECT_NE(error_of("inner: {count: 2.5}").find("inner.count = '2.5'"), std::string::npos);
  EXPECT_NE(error_of("inner: {mode: c}").find("expected one of: a | b"), std::string::npos);
  EXPECT_NE(error_of("flag: maybe").find("flag = 'maybe'"), std::string::npos);
  EXPECT_NE(error_of("inner: 3").find("must be a mapping"), std::string::npos);
  EXPECT_NE(error_of("flag: [true\n").find("YAML syntax error"), std::string::npos);
  EXPECT_NE(error_of("inner: {length: nan}").find("inner.length"), std::string::npos);
}

TEST(Config, OverridesAndRoundTrip) {
  Outer o;
  config::apply_overrides({"inner.count=7", "widths=[1,2]", "inner.mode=b"}, o);
  EXPECT_EQ(o.inner.count, 7);
  EXPECT_EQ(o.widths, (std::vector<int>{1, 2}));
  EXPECT_THROW(config::apply_overrides({"inner.nope=1"}, o), InputError);
  EXPECT_THROW(config::apply_overrides({"novalue"}, o), InputError);
  std::string y = config::to_yaml(o, "title");
  Outer back;
  config::load_text(y, "roundtrip", back);
  EXPECT_EQ(config::to_yaml(back), config::to_yaml(o));
  EXPECT_EQ(config::hash(back), config::hash(o));
  back.inner.length = 3.0;
  EXPECT_NE(config::hash(back), config::hash(o));
}

TEST(Config, KeysListsDottedPaths) {
  Outer o;
  auto k = config::keys(o);
  ASSERT_EQ(k.size(), 6u);
  EXPECT_EQ(k[3], "inner.length");
}
