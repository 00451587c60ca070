// The config loader (backend/base/config.h): the input is YAML text loaded
// into the whole schema (app::Config, every section). A config that loads
// must survive to_yaml -> load_text with the same content hash (the
// documented round trip). Every line of the form "=key.path=value" at the
// input's end is also applied as an override (the --set path).
// s2c::InputError is the documented rejection; anything else is a finding.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/config.h"
#include "backend/base/config.h"
#include "backend/base/error.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  for (size_t nl; (nl = text.rfind("\n=")) != std::string::npos;) {
    overrides.insert(overrides.begin(), text.substr(nl + 2));
    text.resize(nl);
  }
  app::Config cfg;
  try {
    config::load_text(text, "fuzz.yaml", cfg);
    config::apply_overrides(overrides, cfg);
  } catch (const InputError&) {
    return 0;
  }
  const std::string yaml = config::to_yaml(cfg, "fuzz");
  app::Config back;
  try {
    config::load_text(yaml, "fuzz-roundtrip.yaml", back);
  } catch (const InputError& e) {
    std::fprintf(stderr, "fuzz_config: to_yaml output does not load back: %s\n", e.what());
    std::abort();
  }
  if (config::hash(back) != config::hash(cfg)) {
    std::fprintf(stderr, "fuzz_config: round trip changed the config\n--- to_yaml:\n%s\n", yaml.c_str());
    std::abort();
  }
  return 0;
}
