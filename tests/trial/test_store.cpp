// Trial store: schema, CRUD, transitions, annotations, crash recovery
// (closed without finishing, and SIGKILL mid-transaction), locking, bad files.
#include <gtest/gtest.h>

#include <set>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/trial/store.h"
#include "tests/trial/trial_fixtures.h"

using namespace s2c;
using namespace s2c::trial;
using namespace s2c::trial::testing;

namespace {

// One value from a raw SQLite query (independent of the store's code).
std::string raw_query(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  std::string out = "<error>";
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(st, 0);
    out = t ? reinterpret_cast<const char*>(t) : "";
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

void raw_exec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close(db);
}

std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

std::vector<std::string> kinds(const std::vector<EventRecord>& ev) {
  std::vector<std::string> k;
  for (const auto& e : ev) k.push_back(e.kind);
  return k;
}

}  // namespace

TEST(Store, NewStoreIsVersionedWalWithForeignKeys) {
  auto d = temp_dir();
  std::string path = (d / "sub" / "trials.db").string();
  {
    TrialStore s(path);
    EXPECT_TRUE(s.owns_lock());
    EXPECT_TRUE(s.recovered_rounds().empty());
    // Foreign keys are enforced on the store's connection: an event of a
    // missing session is refused by the schema itself.
    EXPECT_THROW(s.transaction([&] { s.add_event(999, std::nullopt, 1, "x"); }), std::runtime_error);
  }
  EXPECT_EQ(raw_query(path, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw_query(path, "PRAGMA user_version"), std::to_string(kSchemaVersion));
  EXPECT_EQ(raw_query(path, "PRAGMA application_id"), std::to_string(kApplicationId));
  EXPECT_EQ(raw_query(path, "SELECT count(*) FROM sqlite_master WHERE type = 'table'"), "4");
}

TEST(Store, SessionsRoundsAndTheirEvents) {
  auto d = temp_dir();
  TrialStore s((d / "trials.db").string());
  int64_t sid = add_session(s);
  auto si = s.session(sid);
  ASSERT_TRUE(si);
  EXPECT_EQ(si->robot, "go2");
  EXPECT_TRUE(si->twin);
  EXPECT_EQ(si->config, "control_hz: 50\n");
  EXPECT_FALSE(s.session(sid + 1));

  int64_t r1 = add_round(s, sid, {});
  Finished def;
  def.method = "et";
  def.role = "defender";
  def.cause = "time_out";
  def.hps = std::nullopt;
  int64_t r2 = add_round(s, sid, def);
  EXPECT_EQ(s.last_round_id(), r2);

  auto a = s.round(r1);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->state, RoundState::finished);
  EXPECT_EQ(a->method, "s2c");
  EXPECT_EQ(a->role, "attacker");
  EXPECT_EQ(a->winner, "robot");
  EXPECT_EQ(a->cause, "touchdown");
  EXPECT_EQ(a->robot_safe, true);
  ASSERT_TRUE(a->started_us && a->finished_us);
  EXPECT_EQ(*a->started_us - a->armed_us, 4'000'000);
  EXPECT_DOUBLE_EQ(*a->hps, 2.0);
  EXPECT_EQ(a->interventions, 3);
  EXPECT_EQ(a->log_path, "logs/round_" + std::to_string(r1) + ".lcmlog");
  EXPECT_FALSE(s.round(r2)->hps.has_value());

  EXPECT_EQ(s.rounds().size(), 2u);
  RoundFilter by_method;
  by_method.method = "et";
  ASSERT_EQ(s.rounds(by_method).size(), 1u);
  EXPECT_EQ(s.rounds(by_method)[0].id, r2);
  RoundFilter by_role;
  by_role.role = "attacker";
  EXPECT_EQ(s.rounds(by_role).size(), 1u);
  RoundFilter other_session;
  other_session.session = sid + 1;
  EXPECT_TRUE(s.rounds(other_session).empty());
  RoundFilter running;
  running.state = RoundState::running;
  EXPECT_TRUE(s.rounds(running).empty());

  EXPECT_EQ(kinds(s.events(r1)), (std::vector<std::string>{"armed", "countdown", "started", "finished"}));
  auto fin = nlohmann::json::parse(s.events(r1).back().payload);
  EXPECT_EQ(fin["winner"], "robot");
  EXPECT_EQ(fin["cause"], "touchdown");
  EXPECT_TRUE(nlohmann::json::parse(s.events(r2).back().payload)["hps"].is_null());
  EXPECT_EQ(kinds(s.session_events(sid)).front(), "session_started");
}

TEST(Store, WrongTransitionsAreLogicErrorsAndChangeNothing) {
  auto d = temp_dir();
  TrialStore s((d / "trials.db").string());
  int64_t sid = add_session(s);
  NewRound nr{sid, "s2c", "attacker", "asymmetric", 1, ""};
  int64_t r = s.create_round(nr);
  RoundOutcome o;
  o.winner = "robot";
  o.cause = "touchdown";
  EXPECT_THROW(s.finish_round(r, o), std::logic_error);  // armed, never started
  s.start_round(r, 2);
  EXPECT_THROW(s.set_countdown(r, 3), std::logic_error);
  s.finish_round(r, o);
  EXPECT_THROW(s.start_round(r, 4), std::logic_error);
  EXPECT_THROW(s.abort_round(r, 5, "late"), std::logic_error);
  EXPECT_THROW(s.finish_round(r, o), std::logic_error);
  EXPECT_EQ(s.round(r)->state, RoundState::finished);
  EXPECT_EQ(kinds(s.events(r)), (std::vector<std::string>{"armed", "started", "finished"}));
}

TEST(Store, BadValuesAreOneLineInputErrorsAndSaveNothing) {
  auto d = temp_dir();
  TrialStore s((d / "trials.db").string());
  int64_t sid = add_session(s);
  auto msg = input_error([&] { s.create_round({sid, "s2c", "goalie", "asymmetric", 1, ""}); });
  EXPECT_NE(msg.find("role = 'goalie'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("trials.db"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  EXPECT_NE(input_error([&] { s.create_round({sid, "s2c", "attacker", "chess", 1, ""}); }),
            "<no InputError>");
  EXPECT_NE(input_error([&] { s.create_round({sid, "", "attacker", "asymmetric", 1, ""}); }),
            "<no InputError>");
  EXPECT_NE(input_error([&] { s.create_round({sid + 5, "s2c", "attacker", "asymmetric", 1, ""}); })
                .find("no such session"),
            std::string::npos);
  EXPECT_EQ(s.last_round_id(), 0);

  int64_t r = s.create_round({sid, "s2c", "attacker", "asymmetric", 1, ""});
  s.start_round(r, 2);
  RoundOutcome o;
  o.winner = "robots";
  o.cause = "touchdown";
  msg = input_error([&] { s.finish_round(r, o); });
  EXPECT_NE(msg.find("winner = 'robots'"), std::string::npos) << msg;
  o.winner = "robot";
  o.hps = -1.0;
  EXPECT_NE(input_error([&] { s.finish_round(r, o); }), "<no InputError>");
  EXPECT_EQ(s.round(r)->state, RoundState::running);
}

TEST(Store, AbortKeepsTheReasonAndDuration) {
  auto d = temp_dir();
  TrialStore s((d / "trials.db").string());
  int64_t sid = add_session(s);
  int64_t r = s.create_round({sid, "s2c", "defender", "asymmetric", 1'000'000, ""});
  s.start_round(r, 2'000'000);
  s.abort_round(r, 3'500'000, "watchdog: ROBOT_STATE stale 140 ms");
  auto rec = s.round(r);
  EXPECT_EQ(rec->state, RoundState::aborted);
  EXPECT_EQ(rec->aborted_reason, "watchdog: ROBOT_STATE stale 140 ms");
  EXPECT_DOUBLE_EQ(*rec->duration_s, 1.5);
  EXPECT_EQ(rec->winner, "");
  int64_t armed_only = s.create_round({sid, "s2c", "defender", "asymmetric", 4'000'000, ""});
  s.abort_round(armed_only, 4'100'000, "operator abort");
  EXPECT_FALSE(s.round(armed_only)->duration_s.has_value());
}

TEST(Store, AnnotationsNeverChangeTheStoredOutcome) {
  auto d = temp_dir();
  TrialStore s((d / "trials.db").string());
  int64_t sid = add_session(s);
  int64_t r = add_round(s, sid, {});
  s.annotate(r, 10, "human stepped out first, referee missed it");
  s.annotate(r, 20, "", "human");
  EXPECT_EQ(s.round(r)->winner, "robot");
  auto a = s.annotations(r);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].outcome_override, "");
  EXPECT_EQ(a[1].outcome_override, "human");
  EXPECT_EQ(kinds(s.events(r)).back(), "annotated");

  EXPECT_NE(input_error([&] { s.annotate(r, 30, "x", "robot-ish"); }).find("outcome = 'robot-ish'"),
            std::string::npos);
  EXPECT_NE(input_error([&] { s.annotate(r + 100, 30, "x"); }).find("no such round"), std::string::npos);
  EXPECT_NE(input_error([&] { s.annotate(r, 30, ""); }), "<no InputError>");
  EXPECT_EQ(s.annotations(r).size(), 2u);
}

TEST(Store, EventsAndTransactions) {
  auto d = temp_dir();
  TrialStore s((d / "trials.db").string());
  int64_t sid = add_session(s);
  s.add_event(sid, std::nullopt, 5, "estop", R"({"by": "ui"})");
  EXPECT_THROW(s.add_event(sid, std::nullopt, 5, "estop", "{not json"), std::invalid_argument);
  size_t n = s.session_events(sid).size();
  // A transaction that throws leaves nothing behind.
  EXPECT_THROW(s.transaction([&] {
    s.add_event(sid, std::nullopt, 6, "a");
    s.add_event(sid, std::nullopt, 7, "b");
    throw std::runtime_error("boom");
  }),
               std::runtime_error);
  EXPECT_EQ(s.session_events(sid).size(), n);
  s.transaction([&] {
    s.add_event(sid, std::nullopt, 6, "a");
    s.add_event(sid, std::nullopt, 7, "b");
  });
  EXPECT_EQ(s.session_events(sid).size(), n + 2);
}

TEST(Store, RoundLeftRunningIsAbortedOnReopen) {
  auto d = temp_dir();
  std::string path = (d / "trials.db").string();
  int64_t done = 0, live = 0, armed = 0;
  {
    TrialStore s(path);
    int64_t sid = add_session(s);
    done = add_round(s, sid, {});
    live = s.create_round({sid, "s2c", "attacker", "asymmetric", 1, ""});
    s.start_round(live, 2);
    armed = s.create_round({sid, "et", "defender", "asymmetric", 3, ""});
  }  // closed without finishing: what a crash leaves
  {
    TrialStore s(path);
    EXPECT_EQ(s.recovered_rounds(), (std::vector<int64_t>{live, armed}));
    EXPECT_EQ(s.round(live)->state, RoundState::aborted);
    EXPECT_EQ(s.round(live)->aborted_reason, kInterruptedReason);
    EXPECT_EQ(s.round(armed)->state, RoundState::aborted);
    EXPECT_EQ(kinds(s.events(live)).back(), "recovered");
    auto finished = s.round(done);
    EXPECT_EQ(finished->state, RoundState::finished);
    EXPECT_EQ(finished->winner, "robot");
    EXPECT_EQ(kinds(s.events(done)).size(), 4u);
  }
  TrialStore again(path);  // recovery happens once
  EXPECT_TRUE(again.recovered_rounds().empty());
  EXPECT_EQ(kinds(again.events(live)).size(), 3u);  // armed, started, recovered
}

TEST(Store, ConsoleKilledMidTransactionReopensClean) {
  auto d = temp_dir();
  std::string path = (d / "trials.db").string();
  int64_t done = 0, session = 0;
  {
    TrialStore s(path);
    session = add_session(s);
    done = add_round(s, session, {});
  }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The child is a console: it starts a round, then dies in the middle of
    // a transaction that rewrites the finished round and adds many events.
    close(fds[0]);
    try {
      TrialStore s(path);
      int64_t r = s.create_round({session, "s2c", "attacker", "asymmetric", 10, ""});
      s.start_round(r, 11);
      s.transaction([&] {
        for (int i = 0; i < 500; ++i) s.add_event(session, r, 12 + i, "tick");
        s.annotate(done, 99, "", "void");
        char ok = 'k';
        if (write(fds[1], &ok, 1) != 1) _exit(3);
        for (;;) pause();  // killed here, inside the transaction
      });
    } catch (...) {
      _exit(4);
    }
    _exit(5);
  }
  close(fds[1]);
  char c = 0;
  ASSERT_EQ(read(fds[0], &c, 1), 1) << "child died before its transaction";
  close(fds[0]);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  TrialStore s(path);  // the child's lock died with it
  ASSERT_EQ(s.recovered_rounds().size(), 1u);
  int64_t r = s.recovered_rounds()[0];
  EXPECT_EQ(s.round(r)->state, RoundState::aborted);
  EXPECT_EQ(s.round(r)->aborted_reason, kInterruptedReason);
  EXPECT_EQ(kinds(s.events(r)), (std::vector<std::string>{"armed", "started", "recovered"}));
  EXPECT_TRUE(s.annotations(done).empty());  // rolled back
  EXPECT_EQ(s.round(done)->state, RoundState::finished);
  EXPECT_EQ(s.round(done)->winner, "robot");
  EXPECT_EQ(raw_query(path, "PRAGMA integrity_check"), "ok");
}

TEST(Store, OneConsoleAtATimeButToolsMayLook) {
  auto d = temp_dir();
  std::string path = (d / "trials.db").string();
  TrialStore console(path);
  int64_t sid = add_session(console);
  int64_t r = console.create_round({sid, "s2c", "attacker", "asymmetric", 1, ""});
  console.start_round(r, 2);

  auto msg = input_error([&] { TrialStore second(path); });
  EXPECT_NE(msg.find("in use by another console"), std::string::npos) << msg;

  {
    TrialStore tool(path, StoreMode::tool);
    EXPECT_FALSE(tool.owns_lock());
    EXPECT_TRUE(tool.recovered_rounds().empty());  // the live round is not touched
    EXPECT_EQ(tool.round(r)->state, RoundState::running);
    tool.annotate(r, 3, "noted from another terminal");
  }
  EXPECT_EQ(console.annotations(r).size(), 1u);
  RoundOutcome o;
  o.winner = "human";
  o.cause = "contact";
  o.fault = "robot";
  o.robot_safe = false;
  console.finish_round(r, o);
  EXPECT_EQ(console.round(r)->state, RoundState::finished);
}

TEST(Store, ToolRecoversWhenNoConsoleIsAlive) {
  auto d = temp_dir();
  std::string path = (d / "trials.db").string();
  int64_t r = 0;
  {
    TrialStore s(path);
    r = s.create_round({add_session(s), "s2c", "attacker", "asymmetric", 1, ""});
  }
  {
    TrialStore tool(path, StoreMode::tool);
    EXPECT_EQ(tool.recovered_rounds(), std::vector<int64_t>{r});
    EXPECT_FALSE(tool.owns_lock());  // released at once
  }
  TrialStore console(path);  // not blocked by the tool
  EXPECT_TRUE(console.recovered_rounds().empty());
}

TEST(Store, BadFilesAreInputErrorsAndStayUntouched) {
  auto d = temp_dir();
  // Tools never create a store.
  std::string missing = (d / "missing.db").string();
  EXPECT_NE(input_error([&] { TrialStore t(missing, StoreMode::tool); }).find("missing.db"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(missing));

  std::string text = (d / "notes.db").string();
  { std::ofstream(text) << "these are my notes, not a database\n"; }
  auto msg = input_error([&] { TrialStore t(text); });
  EXPECT_NE(msg.find("notes.db"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not an SQLite database"), std::string::npos) << msg;
  EXPECT_EQ(read_file(text), "these are my notes, not a database\n");

  std::string other = (d / "other.db").string();
  raw_exec(other, "CREATE TABLE inventory (item TEXT); INSERT INTO inventory VALUES ('bolt');");
  msg = input_error([&] { TrialStore t(other); });
  EXPECT_NE(msg.find("not an s2c trial store"), std::string::npos) << msg;
  EXPECT_EQ(raw_query(other, "SELECT item FROM inventory"), "bolt");

  std::string newer = (d / "newer.db").string();
  { TrialStore s(newer); }
  raw_exec(newer, "PRAGMA user_version = 99");
  msg = input_error([&] { TrialStore t(newer); });
  EXPECT_NE(msg.find("schema version = '99'"), std::string::npos) << msg;
  EXPECT_NE(input_error([&] { TrialStore t(newer, StoreMode::tool); }), "<no InputError>");

  std::string empty = (d / "empty.db").string();
  { std::ofstream e(empty); }
  EXPECT_NE(input_error([&] { TrialStore t(empty, StoreMode::tool); }).find("empty database"),
            std::string::npos);
}

TEST(Store, SessionIdsAreRandomAndUniqueAcrossStores) {
  auto d = temp_dir();
  TrialStore a((d / "a.db").string()), b((d / "b.db").string());
  std::set<int64_t> ids;
  std::vector<int64_t> in_a;
  for (int i = 0; i < 20; ++i) {
    SessionInfo si;
    si.started_us = 1'700'000'000'000'000 + i;
    si.robot = "planar";
    si.game = "asymmetric";
    in_a.push_back(a.create_session(si));
    ids.insert(in_a.back());
    ids.insert(add_session(b));
  }
  EXPECT_EQ(ids.size(), 40u);  // no two alike, in one store or across two
  for (int64_t id : ids) {
    EXPECT_GT(id, 0);
    EXPECT_LT(id, int64_t(1) << 53);  // exact in JSON exports
  }
  EXPECT_GT(*ids.rbegin(), 1000) << "row numbers, not random ids";
  // Sessions list in the order they were started, not by id.
  auto listed = a.sessions();
  ASSERT_EQ(listed.size(), 20u);
  for (size_t i = 0; i < listed.size(); ++i) EXPECT_EQ(listed[i].id, in_a[i]);
}
