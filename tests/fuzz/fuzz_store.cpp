// The trial store's open path (backend/trial/store.h): the input (after a
// mode byte) is written as a store file, opened as the console does
// (StoreMode::console: lock, migrate, recover) or as `s2c trials` does
// (StoreMode::tool), and everything in it is read back; the console mode
// then also writes a session and a round into it.
// s2c::InputError is the documented rejection for a bad file; anything else
// is a finding.
#include <filesystem>
#include <string>

#include "backend/base/error.h"
#include "backend/trial/store.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;
namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const std::string dir = fuzz::scratch_dir() + "/store";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = dir + "/trials.db";
  fuzz::write_bytes(path, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  const bool console = data[0] % 2 == 0;
  try {
    trial::TrialStore store(path, console ? trial::StoreMode::console : trial::StoreMode::tool);
    (void)store.recovered_rounds();
    for (const auto& s : store.sessions()) {
      (void)store.session(s.id);
      (void)store.session_events(s.id);
    }
    for (const auto& r : store.rounds()) {
      (void)store.round(r.id);
      (void)store.annotations(r.id);
      (void)store.events(r.id);
    }
    (void)store.events(std::nullopt);
    (void)store.last_round_id();
    if (console) {
      trial::SessionInfo si;
      si.started_us = 1;
      si.robot = "planar";
      si.game = "asymmetric";
      int64_t s = store.create_session(si);
      trial::NewRound nr;
      nr.session = s;
      nr.method = "m";
      nr.role = "attacker";
      nr.game = "asymmetric";
      nr.armed_us = 2;
      int64_t r = store.create_round(nr);
      store.annotate(r, 3, "note", "draw");
      store.abort_round(r, 4, "fuzz");
    }
  } catch (const InputError&) {
  }
  return 0;
}
