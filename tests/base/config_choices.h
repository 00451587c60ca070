// The choices a config struct accepts for one string key (its visit() list),
// for tests that check that the lists a recipe touches agree.
#pragma once

#include <string>
#include <vector>

#include "backend/base/config.h"

namespace s2c::test {

// The choices of the first string (or string-list) key named `key` that
// t.visit() lists at its top level; empty when there is none.
template <class T>
std::vector<std::string> config_choices(T& t, const std::string& key) {
  struct Collect final : config::Visitor {
    std::string key;
    std::vector<std::string> found;
    int depth = 0;
    bool done = false;
    void take(const char* k, const std::vector<std::string>& c) {
      if (depth == 0 && !done && key == k) found = c, done = true;
    }
    void value(const char*, double&, double, double, const char*) override {}
    void value(const char*, int&, int, int, const char*) override {}
    void value(const char*, int64_t&, int64_t, int64_t, const char*) override {}
    void value(const char*, bool&, const char*) override {}
    void value(const char* k, std::string&, const std::vector<std::string>& c, const char*) override { take(k, c); }
    void value(const char*, std::vector<int>&, int, int, const char*) override {}
    void value(const char*, std::vector<double>&, double, double, const char*) override {}
    void value(const char* k, std::vector<std::string>&, const std::vector<std::string>& c, const char*) override {
      take(k, c);
    }
    void begin(const char*, const char*) override { ++depth; }
    void end() override { --depth; }
  } v;
  v.key = key;
  t.visit(v);
  return v.found;
}

}  // namespace s2c::test
