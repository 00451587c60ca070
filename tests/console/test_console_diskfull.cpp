// `s2c console --twin` with its store, round logs and exports on a small
// tmpfs that fills up (label `lcm`, inside tests/tools/lcm-netns, as root: the
// test unshares a private mount namespace and mounts the tmpfs itself, so
// nothing is mounted on the host; no namespace -> the test fails, it never
// skips). Rounds run (--auto) until the filesystem is full; then control must
// go on: TRIAL_STATE and ROBOT_CMD at 50 Hz, an e-stop still latches and stops
// the robot, the console reports the failure (status flag, bounded stderr),
// SIGTERM exits 0, `PRAGMA integrity_check` is ok and every round announced
// FINISHED before the disk filled is in the store as finished.
#include <gtest/gtest.h>
#include <sched.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "backend/trial/store.h"
#include "tests/console/live_rig.h"
#include "tests/tools/netns.h"

using namespace s2c;
using namespace s2c::test::live;
using s2c_lcm::operator_cmd_t;
using s2c_lcm::robot_cmd_t;
using s2c_lcm::round_event_t;

namespace {

const char* kUrl = test::kUdpmUrl;
constexpr const char* kTmpfsSize = "size=4m";
constexpr int64_t kLeaveFreeBytes = 384 * 1024;  // after the first round: what the rounds then fill
constexpr double kFillWithinS = 25;              // rounds alone get this long; then a filler takes the rest
constexpr int kMaxStderrLines = 120;  // a few lines per round and rate-limited failure reports

// The console's I/O failure report in CONSOLE_STATUS (io_errors: failed
// store or log writes this session; io_error: the latest). Written as a
// detector so the test still builds against a console_status_t without it.
template <class S>
std::optional<bool> io_failure_flag(const S& s) {
  if constexpr (requires { s.io_errors; }) return s.io_errors != 0;
  else return std::nullopt;
}

int64_t free_bytes(const fs::path& p) {
  struct statvfs v {};
  if (::statvfs(p.c_str(), &v) != 0) return -1;
  return int64_t(v.f_bavail) * int64_t(v.f_frsize);
}

// Appends to `path` until at most `leave` bytes are free (0: until ENOSPC).
void fill(const fs::path& dir, const fs::path& path, int64_t leave) {
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (!f) return;
  std::vector<char> chunk(4096, 'F');
  while (free_bytes(dir) > leave) {
    if (std::fwrite(chunk.data(), 1, chunk.size(), f) != chunk.size()) break;
    if (std::fflush(f) != 0) break;
  }
  std::fclose(f);
}

std::string integrity_check(const std::string& db) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::string e = h ? sqlite3_errmsg(h) : "open failed";
    sqlite3_close(h);
    return "open: " + e;
  }
  std::string out;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(h, "PRAGMA integrity_check", -1, &st, nullptr) == SQLITE_OK) {
    while (sqlite3_step(st) == SQLITE_ROW) {
      const unsigned char* t = sqlite3_column_text(st, 0);
      out += (out.empty() ? "" : "; ") + std::string(t ? reinterpret_cast<const char*>(t) : "");
    }
  } else {
    out = std::string("prepare: ") + sqlite3_errmsg(h);
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

}  // namespace

TEST(ConsoleDiskFull, StoreAndLogsOnAFullFilesystemControlGoesOn) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  auto dir = temp_dir("s2c_diskfull_");
  const fs::path small = dir / "small";
  fs::create_directories(small);
  // A private mount namespace (nothing propagates to the host), then the tmpfs.
  ASSERT_EQ(::unshare(CLONE_NEWNS), 0) << "cannot create a mount namespace (needs root): " << std::strerror(errno);
  ASSERT_EQ(::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr), 0)
      << "cannot make mounts private: " << std::strerror(errno);
  ASSERT_EQ(::mount("tmpfs", small.c_str(), "tmpfs", 0, kTmpfsSize), 0)
      << "cannot mount a tmpfs on " << small << ": " << std::strerror(errno);
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{small};

  const std::string store = (small / "trials.db").string();
  std::vector<std::string> args = {"console", "--twin", "--lcm", kUrl, "--store", store, "--auto", "attacker:goal",
                                   "--set", "console.robot=planar", "--set", "game.variant=asymmetric",
                                   "--set", "game.episode_s=1.5", "--set", "console.countdown_s=0.1",
                                   "--set", "console.finished_hold_s=0.1", "--set", "twin.human_strategy=intercept"};
  Child con(args, (dir / "console").string());  // its own output off the small filesystem
  Observer ui(kUrl);
  ASSERT_TRUE(wait_until([&] { return ui.session() != 0; }, 30)) << con.err();
  const int64_t session = ui.session();

  // One round on an empty filesystem, then leave only a little room.
  ASSERT_TRUE(wait_until([&] { return ui.event_after(round_event_t::FINISHED, 0).has_value(); }, 30))
      << printable(con.err());
  fill(small, small / "filler", kLeaveFreeBytes);
  const int64_t t_fill = mono_us();
  bool by_rounds = wait_until([&] { return free_bytes(small) < 16 * 1024; }, kFillWithinS);
  if (!by_rounds) fill(small, small / "filler2", 0);  // the rounds stopped writing: take the rest
  const int64_t t_full = mono_us();
  std::printf("diskfull: full after %.1f s of rounds (%s), %lld bytes free\n", (t_full - t_fill) * 1e-6,
              by_rounds ? "filled by the rounds" : "topped up by a filler", (long long)free_bytes(small));
  ASSERT_TRUE(con.alive()) << "the console died when the disk filled:\n" << printable(con.err());

  // Control goes on with a full disk: ticks and commands at the control rate.
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));
  const int64_t w0 = t_full + 500'000, w1 = t_full + 3'500'000;
  const double state_hz = Observer::rate(ui.states(), w0, w1);
  const double cmd_hz = Observer::rate(ui.cmds(), w0, w1);
  EXPECT_GT(state_hz, 45.0) << "TRIAL_STATE slowed down on a full disk";
  EXPECT_GT(cmd_hz, 45.0) << "ROBOT_CMD slowed down on a full disk";

  // An e-stop still latches (during a round if one runs) and stops the robot.
  wait_until([&] {
    auto s = ui.states();
    return !s.empty() && s.back().m.phase == s2c_lcm::trial_state_t::PHASE_RUNNING;
  }, 4);
  s2c_lcm::operator_cmd_t es{};
  es.utime = es.seq = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  es.session_id = session;
  es.sender = "diskfull-test";
  es.command = operator_cmd_t::ESTOP;
  const int64_t t_e = mono_us();
  ui.bus().publish(comm::channel::kOperatorCmd, es);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  const int64_t t_end = mono_us();
  {
    int stops = 0, others = 0;
    for (const auto& c : ui.cmds())
      if (c.t > t_e + 60'000) (c.m.mode == robot_cmd_t::MODE_STOP ? stops : others) += 1;
    EXPECT_EQ(others, 0) << "ROBOT_CMDs other than MODE_STOP after the e-stop on a full disk (" << stops << " stops)";
    EXPECT_GE(stops, 80);
    bool status_estop = false;
    for (const auto& s : ui.statuses()) status_estop |= s.t > t_e && s.m.state == std::string("estop");
    EXPECT_TRUE(status_estop) << "CONSOLE_STATUS never said estop";
    EXPECT_TRUE(ui.event_after(round_event_t::ESTOP, t_e).has_value()) << "no ESTOP ROUND_EVENT";
    double late_speed = 0;
    int late = 0;
    for (const auto& s : ui.states())
      if (s.t > t_e + 1'500'000 && s.t < t_end) {
        late_speed = std::max(late_speed, s.m.robot_speed);
        ++late;
      }
    EXPECT_GT(late, 10);
    EXPECT_LT(late_speed, 0.1) << "the robot still moves after the e-stop";
  }

  // The console says that it cannot write.
  {
    auto st = ui.last_status();
    ASSERT_TRUE(st);
    auto flag = io_failure_flag(*st);
    if (!flag) {
      ADD_FAILURE() << "console_status_t has no I/O failure flag (see io_failure_flag in this test)";
    } else {
      EXPECT_TRUE(*flag) << "CONSOLE_STATUS does not report the full disk";
    }
  }

  const int rc = con.stop(SIGTERM);
  const std::string err = con.err();
  EXPECT_EQ(rc, 0) << printable(err);
  EXPECT_LE(count_lines(err), kMaxStderrLines) << "stderr is not rate-limited on a full disk:\n" << printable(err);
  EXPECT_TRUE(err.find("full") != std::string::npos || err.find("space") != std::string::npos)
      << "stderr never said the disk is full:\n" << printable(err);

  // The store is intact, before and after room is made again.
  EXPECT_EQ(integrity_check(store), "ok");
  fs::remove(small / "filler");
  fs::remove(small / "filler2");
  EXPECT_EQ(integrity_check(store), "ok");

  // Every round announced FINISHED before the disk filled is stored as finished.
  trial::TrialStore s(store, trial::StoreMode::tool);
  int checked = 0;
  for (const auto& e : ui.events()) {
    if (e.m.kind != round_event_t::FINISHED || e.t >= t_full || e.m.session_id != session) continue;
    ++checked;
    auto row = s.round(e.m.round_id);
    ASSERT_TRUE(row) << "finished round " << e.m.round_id << " is not in the store";
    EXPECT_EQ(row->state, trial::RoundState::finished) << "round " << e.m.round_id;
    EXPECT_EQ(row->winner, e.m.winner) << "round " << e.m.round_id;
    EXPECT_EQ(row->cause, e.m.cause) << "round " << e.m.round_id;
  }
  EXPECT_GE(checked, 1);
  int finished_total = 0;
  for (const auto& e : ui.events()) finished_total += e.m.kind == round_event_t::FINISHED;
  std::printf("diskfull: %d rounds finished before full, %d in all; TRIAL_STATE %.1f Hz, ROBOT_CMD %.1f Hz on the "
              "full disk; %d stderr lines\n",
              checked, finished_total, state_hz, cmd_hz, count_lines(err));
}
