#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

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

// Issue 12 item 10: hostile config files.
namespace {
// The InputError message, "" when none; other exceptions fail the test.
std::string strict_error_of(const std::string& text) {
  Outer o;
  try {
    config::load_text(text, "x.yaml", o);
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "'" << text << "': " << e.what() << " instead of an InputError";
    return "?";
  }
  return "";
}
}  // namespace

TEST(ConfigHostile, DuplicateKeysAreErrors) {
  // yaml-cpp keeps the first of two equal keys and ignores the second.
  std::string e = strict_error_of("steps: 5\nflag: true\nsteps: 7\n");
  EXPECT_NE(e.find("x.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("'steps'"), std::string::npos) << e;
  EXPECT_NE(e.find("twice"), std::string::npos) << e;
  e = strict_error_of("inner:\n  count: 1\n  count: 2\n");
  EXPECT_NE(e.find("inner.count"), std::string::npos) << e;
  e = strict_error_of("inner:\n  count: 1\ninner:\n  mode: b\n");
  EXPECT_NE(e.find("'inner'"), std::string::npos) << e;
  // Flow mappings too, and keys that differ only in quoting are the same key.
  e = strict_error_of("inner: {count: 1, count: 2}\n");
  EXPECT_NE(e.find("inner.count"), std::string::npos) << e;
  e = strict_error_of("flag: true\n\"flag\": false\n");
  EXPECT_NE(e.find("'flag'"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(ConfigHostile, EmptyDocumentsAreErrors) {
  for (const char* text : {"", "\n\n", "# only a comment\n", "~\n", "null\n", "---\n"}) {
    const std::string e = strict_error_of(text);
    EXPECT_NE(e.find("x.yaml"), std::string::npos) << "'" << text << "': " << e;
    EXPECT_NE(e.find("empty"), std::string::npos) << "'" << text << "': " << e;
  }
  // An explicit empty mapping still means "all defaults".
  EXPECT_EQ(strict_error_of("{}\n"), "");
}

TEST(ConfigHostile, NonScalarKeysAndValuesNameTheKey) {
  struct Case {
    const char* text;
    const char* key;
  };
  for (const Case& c : {Case{"flag: {a: 1}\n", "flag"}, Case{"flag: [true]\n", "flag"},
                        Case{"steps: [1, 2]\n", "steps"}, Case{"inner:\n  mode: {b: 1}\n", "inner.mode"},
                        Case{"widths: [[1], 2]\n", "widths"}, Case{"widths: [{a: 1}]\n", "widths"},
                        Case{"widths: {a: 1}\n", "widths"}, Case{"inner: [1, 2]\n", "inner"},
                        Case{"{a: 1}: 2\n", "mapping"}, Case{"[1, 2]: 3\n", "mapping"},
                        Case{"? [flag]\n: true\n", "mapping"}, Case{"inner:\n  ? {x: 1}\n  : 2\n", "inner"},
                        Case{"flag: &a [1]\nsteps: *a\n", "flag"}}) {
    const std::string e = strict_error_of(c.text);
    EXPECT_NE(e.find("x.yaml"), std::string::npos) << c.text << ": " << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << c.text << ": " << e;
    EXPECT_EQ(e.find("bad conversion"), std::string::npos) << c.text << ": " << e;
  }
}

TEST(ConfigHostile, DirectoriesAndEmptyFilesAreInputErrors) {
  const std::string dir = ::testing::TempDir() + "/s2c_cfg_dir_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  Outer o;
  try {
    config::load_file(dir, o);
    ADD_FAILURE() << "a directory loaded as defaults";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
  const std::string empty = dir + "/empty.yaml";
  { std::ofstream(empty) << ""; }
  try {
    config::load_file(empty, o);
    ADD_FAILURE() << "an empty file loaded as defaults";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(empty), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(ConfigHostile, DeepNestingIsAnInputError) {
  // Past the walker's depth bound (a mapping 40 levels deep).
  std::string deep;
  for (int i = 0; i < 40; ++i) deep += std::string(size_t(2 * i), ' ') + "k" + std::to_string(i) + ":\n";
  std::string e = strict_error_of(deep);
  EXPECT_NE(e.find("nested more than"), std::string::npos) << e;
  // Far past anything sensible: the parser's own guard (no stack overflow).
  e = strict_error_of("flag: " + std::string(100000, '[') + "\n");
  EXPECT_NE(e.find("x.yaml"), std::string::npos) << e;
  e = strict_error_of(std::string(100000, '{') + "\n");
  EXPECT_NE(e.find("x.yaml"), std::string::npos) << e;
}

TEST(ConfigHostile, StringsWithNulOrControlCharactersAreRefused) {
  // Found by fuzz_config: a NUL byte set through an override loaded, but
  // to_yaml could not write it back (the round trip changed the config).
  struct S {
    std::string name = "x";
    void visit(config::Visitor& v) { v.value("name", name, {}, "free text"); }
  } st;
  for (const std::string& set : {std::string("name=a\0b", 8), std::string("name=[\0", 7)}) {
    try {
      config::apply_overrides({set}, st);
      EXPECT_EQ(st.name.find('\0'), std::string::npos) << "a NUL byte accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("name"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\0'), std::string::npos);
    }
  }
  for (const std::string& bad : {std::string("name: \"a\\nb\"\n"), std::string("name: \"\\e[2J\"\n"),
                                 std::string("name: \"a\\x7fb\"\n"), std::string("name: \"\xff\xfe\"\n")}) {
    try {
      config::load_text(bad, "x.yaml", st);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("name"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  // Ordinary text (UTF-8, tabs, spaces, punctuation) still round-trips.
  config::load_text("name: \"caf\xc3\xa9 \\t ok: #1\"\n", "x.yaml", st);
  EXPECT_EQ(st.name, "caf\xc3\xa9 \t ok: #1");
  S back;
  config::load_text(config::to_yaml(st), "y.yaml", back);
  EXPECT_EQ(back.name, st.name);
}
