#include "backend/trial/store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <utility>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/trial/sqlite.h"

namespace s2c::trial {

namespace {

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Schema migrations: entry i brings user_version from i to i + 1. Append new
// versions at the end; never edit a released one.
const char* const kMigrations[] = {
    // 0 -> 1: the first schema.
    R"sql(
CREATE TABLE sessions (
  id          INTEGER PRIMARY KEY,
  started_us  INTEGER NOT NULL,
  config      TEXT NOT NULL DEFAULT '',
  robot       TEXT NOT NULL DEFAULT '',
  game        TEXT NOT NULL DEFAULT '',
  twin        INTEGER NOT NULL DEFAULT 0 CHECK (twin IN (0, 1)),
  notes       TEXT NOT NULL DEFAULT ''
);
CREATE TABLE rounds (
  id             INTEGER PRIMARY KEY,
  session        INTEGER NOT NULL REFERENCES sessions(id),
  method         TEXT NOT NULL,
  role           TEXT NOT NULL CHECK (role IN ('attacker', 'defender', 'player0', 'player1')),
  game           TEXT NOT NULL CHECK (game IN ('symmetric', 'asymmetric')),
  state          TEXT NOT NULL CHECK (state IN ('armed', 'countdown', 'running', 'finished', 'aborted')),
  armed_us       INTEGER NOT NULL,
  started_us     INTEGER,
  finished_us    INTEGER,
  winner         TEXT NOT NULL DEFAULT '' CHECK (winner IN ('', 'robot', 'human', 'draw')),
  cause          TEXT NOT NULL DEFAULT '',
  fault          TEXT NOT NULL DEFAULT '' CHECK (fault IN ('', 'robot', 'human')),
  robot_safe     INTEGER CHECK (robot_safe IN (0, 1)),
  duration_s     REAL,
  hps            REAL,
  hpa            REAL,
  interventions  INTEGER NOT NULL DEFAULT 0,
  log_path       TEXT NOT NULL DEFAULT '',
  aborted_reason TEXT NOT NULL DEFAULT '',
  CHECK (state <> 'finished' OR winner <> '')
);
CREATE INDEX rounds_session ON rounds(session);
CREATE INDEX rounds_state ON rounds(state);
CREATE TABLE annotations (
  id               INTEGER PRIMARY KEY,
  round            INTEGER NOT NULL REFERENCES rounds(id),
  time_us          INTEGER NOT NULL,
  text             TEXT NOT NULL DEFAULT '',
  outcome_override TEXT NOT NULL DEFAULT ''
                   CHECK (outcome_override IN ('', 'robot', 'human', 'draw', 'void'))
);
CREATE INDEX annotations_round ON annotations(round);
CREATE TABLE events (
  id       INTEGER PRIMARY KEY,
  session  INTEGER REFERENCES sessions(id),
  round    INTEGER REFERENCES rounds(id),
  time_us  INTEGER NOT NULL,
  kind     TEXT NOT NULL,
  payload  TEXT NOT NULL DEFAULT '{}'
);
CREATE INDEX events_round ON events(round);
CREATE INDEX events_session ON events(session);
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion, "one migration per schema version");

bool in(const std::string& s, std::initializer_list<const char*> set) {
  for (const char* v : set)
    if (s == v) return true;
  return false;
}

// Method names and similar labels: 1..64 printable characters.
void check_label(const std::string& where, const char* field, const std::string& v) {
  bool ok = !v.empty() && v.size() <= 64;
  for (unsigned char c : v)
    if (c < 0x20 || c == 0x7f) ok = false;
  if (!ok) throw_input(where, field, v, "expected 1 to 64 printable characters");
}

const char* kRoundColumns =
    "id, session, method, role, game, state, armed_us, started_us, finished_us, winner, cause, "
    "fault, robot_safe, duration_s, hps, hpa, interventions, log_path, aborted_reason";

RoundRecord read_round(const sql::Stmt& q, const std::string& path) {
  RoundRecord r;
  r.id = q.i64(0);
  r.session = q.i64(1);
  r.method = q.text(2);
  r.role = q.text(3);
  r.game = q.text(4);
  r.state = parse_round_state(q.text(5), path + ": rounds.state");
  r.armed_us = q.i64(6);
  r.started_us = q.opt_i64(7);
  r.finished_us = q.opt_i64(8);
  r.winner = q.text(9);
  r.cause = q.text(10);
  r.fault = q.text(11);
  if (!q.is_null(12)) r.robot_safe = q.i64(12) != 0;
  r.duration_s = q.opt_f64(13);
  r.hps = q.opt_f64(14);
  r.hpa = q.opt_f64(15);
  r.interventions = static_cast<int>(q.i64(16));
  r.log_path = q.text(17);
  r.aborted_reason = q.text(18);
  return r;
}

EventRecord read_event(const sql::Stmt& q) {
  EventRecord e;
  e.id = q.i64(0);
  e.session = q.is_null(1) ? 0 : q.i64(1);
  e.round = q.opt_i64(2);
  e.time_us = q.i64(3);
  e.kind = q.text(4);
  e.payload = q.text(5);
  return e;
}

}  // namespace

const char* to_string(RoundState s) {
  switch (s) {
    case RoundState::armed: return "armed";
    case RoundState::countdown: return "countdown";
    case RoundState::running: return "running";
    case RoundState::finished: return "finished";
    case RoundState::aborted: return "aborted";
  }
  return "?";
}

RoundState parse_round_state(const std::string& s, const std::string& where) {
  for (RoundState st : {RoundState::armed, RoundState::countdown, RoundState::running,
                        RoundState::finished, RoundState::aborted})
    if (s == to_string(st)) return st;
  throw_input(where, "state", s, "expected armed|countdown|running|finished|aborted");
}

bool is_live(RoundState s) {
  return s == RoundState::armed || s == RoundState::countdown || s == RoundState::running;
}

bool valid_role(const std::string& s) { return in(s, {"attacker", "defender", "player0", "player1"}); }
bool valid_game(const std::string& s) { return in(s, {"symmetric", "asymmetric"}); }
bool valid_winner(const std::string& s) { return in(s, {"robot", "human", "draw"}); }
bool valid_override(const std::string& s) { return in(s, {"", "robot", "human", "draw", "void"}); }

// ---- open ----------------------------------------------------------------

TrialStore::TrialStore(const std::string& path, StoreMode mode) : path_(path) {
  auto close = [this] {
    if (db_) sqlite3_close(db_);
    db_ = nullptr;
    unlock();
  };
  try {
    open_checked(mode);
  } catch (const InputError&) {
    close();
    throw;
  } catch (const std::runtime_error& e) {
    // A file whose header passed but whose schema or pages are damaged fails
    // a statement of the open path (integrity or foreign-key check, WAL
    // switch, migration, recovery): a bad file, not a runtime failure. I/O
    // and resource errors (disk full, no memory, locked) stay runtime errors.
    // The code where it failed (a rollback since has reset the connection's).
    const auto* sq = dynamic_cast<const sql::Error*>(&e);
    const int code = sq ? sq->code() : db_ ? (sqlite3_errcode(db_) & 0xff) : SQLITE_OK;
    close();
    if (code == SQLITE_ERROR || code == SQLITE_CORRUPT || code == SQLITE_NOTADB || code == SQLITE_MISMATCH ||
        code == SQLITE_CONSTRAINT || code == SQLITE_FORMAT || code == SQLITE_RANGE)
      throw_input(path_, "store", e.what(), "a readable s2c trial store (the database is damaged)");
    throw;
  } catch (...) {
    close();
    throw;
  }
}

TrialStore::~TrialStore() {
  if (db_) sqlite3_close(db_);
  unlock();
}

bool TrialStore::try_lock() {
  std::string lock_path = path_ + ".lock";
  int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return false;
  }
  std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    ssize_t n = ::pwrite(fd, pid.data(), pid.size(), 0);
    (void)n;  // the pid is only a hint for error messages
  }
  lock_fd_ = fd;
  return true;
}

void TrialStore::unlock() {
  if (lock_fd_ >= 0) {
    ::close(lock_fd_);  // releases the flock
    lock_fd_ = -1;
  }
}

void TrialStore::open_checked(StoreMode mode) {
  const bool console = mode == StoreMode::console;
  if (!console && !file_exists(path_))
    throw_input(path_, "store", path_, "no such trial store (the console creates it)");
  if (console) {
    std::filesystem::path p(path_);
    if (p.has_parent_path()) make_dirs(p.parent_path().string());
  }
  int flags = SQLITE_OPEN_READWRITE | (console ? SQLITE_OPEN_CREATE : 0);
  if (sqlite3_open_v2(path_.c_str(), &db_, flags, nullptr) != SQLITE_OK)
    throw_input(path_, "store", path_,
                std::string("cannot open (") + (db_ ? sqlite3_errmsg(db_) : "out of memory") + ")");
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, 5000);

  // Probe before anything writes: a file that is not a database stays untouched.
  {
    int rc = sqlite3_exec(db_, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr);
    if ((rc & 0xff) == SQLITE_NOTADB)
      throw_input(path_, "store", path_, "not an SQLite database");
    if ((rc & 0xff) == SQLITE_CORRUPT)
      throw_input(path_, "store", path_, "the database is corrupt");
    if (rc != SQLITE_OK)
      throw_input(path_, "store", path_, std::string("cannot read (") + sqlite3_errmsg(db_) + ")");
  }

  bool locked = try_lock();
  if (console && !locked) {
    std::string pid;
    try {
      pid = read_file(path_ + ".lock");
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    } catch (const InputError&) {
    }
    throw_input(path_, "store", path_,
                "in use by another console" + (pid.empty() ? std::string() : " (pid " + pid + ")") +
                    "; stop it or use another --store");
  }

  int64_t app_id = 0, version = 0, tables = 0;
  {
    sql::Stmt q(db_, path_, "PRAGMA application_id");
    if (q.step()) app_id = q.i64(0);
  }
  {
    sql::Stmt q(db_, path_, "PRAGMA user_version");
    if (q.step()) version = q.i64(0);
  }
  {
    sql::Stmt q(db_, path_, "SELECT count(*) FROM sqlite_master");
    if (q.step()) tables = q.i64(0);
  }
  const bool fresh = app_id == 0 && version == 0 && tables == 0;
  if (fresh && !console)
    throw_input(path_, "store", path_, "empty database, not yet an s2c trial store");
  if (!fresh && app_id != kApplicationId)
    throw_input(path_, "application_id", std::to_string(app_id),
                "not an s2c trial store (expected " + std::to_string(kApplicationId) + ")");
  if (version > kSchemaVersion)
    throw_input(path_, "schema version", std::to_string(version),
                "written by a newer s2c (this one reads up to " + std::to_string(kSchemaVersion) + ")");
  if (!fresh && version < 1)
    throw_input(path_, "schema version", std::to_string(version), "not an s2c trial store");

  {
    sql::Stmt q(db_, path_, "PRAGMA journal_mode=WAL");
    std::string jm = q.step() ? q.text(0) : "";
    if (jm != "wal") throw std::runtime_error(path_ + ": cannot switch to WAL journal (got '" + jm + "')");
  }
  sql::exec(db_, path_, "PRAGMA foreign_keys=ON; PRAGMA synchronous=FULL;");

  if (version < kSchemaVersion) {
    if (!locked)
      throw_input(path_, "schema version", std::to_string(version),
                  "needs an upgrade to " + std::to_string(kSchemaVersion) +
                      "; stop the console using it first");
    create_or_migrate(static_cast<int>(version));
  }

  check_integrity();
  if (locked) recover();
  if (!console) unlock();  // tools never keep a console from starting
}

void TrialStore::create_or_migrate(int from_version) {
  transaction([&] {
    for (int v = from_version; v < kSchemaVersion; ++v) sql::exec(db_, path_, kMigrations[v]);
    sql::exec(db_, path_, ("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str());
    sql::exec(db_, path_, ("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  });
}

void TrialStore::check_integrity() {
  {
    sql::Stmt q(db_, path_, "PRAGMA integrity_check");
    std::string first = q.step() ? q.text(0) : "no result";
    if (first != "ok") throw_input(path_, "integrity check", first, "the database is damaged");
  }
  {
    sql::Stmt q(db_, path_, "PRAGMA foreign_key_check");
    if (q.step())
      throw_input(path_, "foreign key check", q.text(0) + " row " + std::to_string(q.i64(1)),
                  "a row points at a missing parent");
  }
  // Every column the store reads must exist (a damaged or foreign schema
  // would otherwise fail later, in the middle of a session).
  const std::pair<const char*, std::string> tables[] = {
      {"sessions", "id, started_us, config, robot, game, twin, notes"},
      {"rounds", kRoundColumns},
      {"annotations", "id, round, time_us, text, outcome_override"},
      {"events", "id, session, round, time_us, kind, payload"}};
  for (const auto& [table, columns] : tables) {
    const std::string q = "SELECT " + columns + " FROM " + table + " LIMIT 0";
    sqlite3_stmt* st = nullptr;
    const int rc = sqlite3_prepare_v2(db_, q.c_str(), -1, &st, nullptr);
    const std::string err = rc == SQLITE_OK ? "" : sqlite3_errmsg(db_);
    sqlite3_finalize(st);
    if (rc != SQLITE_OK)
      throw_input(path_, "schema", std::string(table) + " (" + err + ")", "the tables of an s2c trial store");
  }
}

void TrialStore::recover() {
  int64_t t = now_us();
  transaction([&] {
    sql::Stmt q(db_, path_,
                "SELECT id, session, state FROM rounds "
                "WHERE state IN ('armed', 'countdown', 'running') ORDER BY id");
    std::vector<std::tuple<int64_t, int64_t, std::string>> live;
    while (q.step()) live.emplace_back(q.i64(0), q.i64(1), q.text(2));
    for (auto& [id, session, state] : live) {
      sql::Stmt u(db_, path_,
                  "UPDATE rounds SET state = 'aborted', aborted_reason = ? WHERE id = ?");
      u.bind(1, kInterruptedReason).bind(2, id).run();
      nlohmann::json p = {{"previous_state", state}, {"reason", kInterruptedReason}};
      add_event(session, id, t, "recovered", p.dump());
      recovered_.push_back(id);
    }
  });
}

// ---- transactions ----------------------------------------------------------

void TrialStore::transaction(const std::function<void()>& fn) {
  if (tx_depth_ > 0) {
    ++tx_depth_;
    try {
      fn();
    } catch (...) {
      --tx_depth_;
      throw;
    }
    --tx_depth_;
    return;
  }
  sql::exec(db_, path_, "BEGIN IMMEDIATE");
  tx_depth_ = 1;
  try {
    fn();
    sql::exec(db_, path_, "COMMIT");
    tx_depth_ = 0;
  } catch (...) {
    tx_depth_ = 0;
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

// ---- sessions --------------------------------------------------------------

void TrialStore::limit_size(int64_t bytes) {
  sql::Stmt ps(db_, path_, "PRAGMA page_size");
  int64_t page = ps.step() ? ps.i64(0) : 4096;
  const std::string q = "PRAGMA max_page_count = " + std::to_string(std::max<int64_t>(1, bytes / page));
  sql::exec(db_, path_, q.c_str());
}

namespace {
int64_t random_session_id() {
  static std::random_device rd;  // the kernel's CSPRNG on Linux
  uint64_t v = (uint64_t(rd()) << 32) ^ uint64_t(rd());
  v &= (uint64_t(1) << 53) - 1;
  return int64_t(v == 0 ? 1 : v);
}
}  // namespace

int64_t TrialStore::create_session(const SessionInfo& s) {
  if (!s.game.empty() && !valid_game(s.game))
    throw_input(path_, "session.game", s.game, "expected symmetric|asymmetric");
  int64_t id = 0;
  transaction([&] {
    // A random id (53 bits: exact in JSON), not the next row number: commands
    // are bound to their session by it, so one captured in another session or
    // another store never matches (docs/RELIABILITY.md).
    for (int attempt = 0;; ++attempt) {
      id = random_session_id();
      sql::Stmt exists(db_, path_, "SELECT 1 FROM sessions WHERE id = ?");
      exists.bind(1, id);
      if (!exists.step()) break;
      if (attempt > 100) throw std::runtime_error(path_ + ": no free session id");
    }
    sql::Stmt q(db_, path_,
                "INSERT INTO sessions (id, started_us, config, robot, game, twin, notes) "
                "VALUES (?, ?, ?, ?, ?, ?, ?)");
    q.bind(1, id).bind(2, s.started_us).bind(3, s.config).bind(4, s.robot).bind(5, s.game)
        .bind(6, s.twin).bind(7, s.notes)
        .run();
    nlohmann::json p = {{"robot", s.robot}, {"game", s.game}, {"twin", s.twin}};
    add_event(id, std::nullopt, s.started_us, "session_started", p.dump());
  });
  return id;
}

std::optional<SessionInfo> TrialStore::session(int64_t id) const {
  sql::Stmt q(db_, path_,
              "SELECT id, started_us, config, robot, game, twin, notes FROM sessions WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  SessionInfo s;
  s.id = q.i64(0);
  s.started_us = q.i64(1);
  s.config = q.text(2);
  s.robot = q.text(3);
  s.game = q.text(4);
  s.twin = q.i64(5) != 0;
  s.notes = q.text(6);
  return s;
}

std::vector<SessionInfo> TrialStore::sessions() const {
  std::vector<SessionInfo> out;
  sql::Stmt q(db_, path_, "SELECT id FROM sessions ORDER BY started_us");
  while (q.step()) out.push_back(*session(q.i64(0)));
  return out;
}

// ---- rounds ------------------------------------------------------------------

int64_t TrialStore::create_round(const NewRound& r) {
  std::string where = path_ + ": new round";
  check_label(where, "method", r.method);
  if (!valid_role(r.role)) throw_input(where, "role", r.role, "expected attacker|defender|player0|player1");
  if (!valid_game(r.game)) throw_input(where, "game", r.game, "expected symmetric|asymmetric");
  if (!session(r.session)) throw_input(where, "session", std::to_string(r.session), "no such session");
  int64_t id = 0;
  transaction([&] {
    sql::Stmt q(db_, path_,
                "INSERT INTO rounds (session, method, role, game, state, armed_us, log_path) "
                "VALUES (?, ?, ?, ?, 'armed', ?, ?)");
    q.bind(1, r.session).bind(2, r.method).bind(3, r.role).bind(4, r.game).bind(5, r.armed_us)
        .bind(6, r.log_path)
        .run();
    id = sqlite3_last_insert_rowid(db_);
    nlohmann::json p = {{"method", r.method}, {"role", r.role}, {"game", r.game}};
    add_event(r.session, id, r.armed_us, "armed", p.dump());
  });
  return id;
}

RoundRecord TrialStore::require_round(int64_t id) const {
  auto r = round(id);
  if (!r) throw_input(path_, "round", std::to_string(id), "no such round");
  return *r;
}

void TrialStore::move(int64_t round, std::initializer_list<RoundState> from, const char* what) {
  RoundRecord r = require_round(round);
  for (RoundState s : from)
    if (r.state == s) return;
  throw std::logic_error(path_ + ": round " + std::to_string(round) + " is " + to_string(r.state) +
                         "; cannot " + what + " it");
}

void TrialStore::set_countdown(int64_t round, int64_t time_us) {
  transaction([&] {
    move(round, {RoundState::armed}, "count down");
    sql::Stmt q(db_, path_, "UPDATE rounds SET state = 'countdown' WHERE id = ?");
    q.bind(1, round).run();
    add_event(require_round(round).session, round, time_us, "countdown");
  });
}

void TrialStore::start_round(int64_t round, int64_t time_us) {
  transaction([&] {
    move(round, {RoundState::armed, RoundState::countdown}, "start");
    sql::Stmt q(db_, path_, "UPDATE rounds SET state = 'running', started_us = ? WHERE id = ?");
    q.bind(1, time_us).bind(2, round).run();
    add_event(require_round(round).session, round, time_us, "started");
  });
}

void TrialStore::finish_round(int64_t round, const RoundOutcome& o) {
  std::string where = path_ + ": round " + std::to_string(round);
  if (!valid_winner(o.winner)) throw_input(where, "winner", o.winner, "expected robot|human|draw");
  check_label(where, "cause", o.cause);
  if (!in(o.fault, {"", "robot", "human"})) throw_input(where, "fault", o.fault, "expected robot|human or empty");
  if (!std::isfinite(o.duration_s) || o.duration_s < 0)
    throw_input(where, "duration_s", std::to_string(o.duration_s), "expected a finite value >= 0");
  for (auto [name, v] : {std::pair{"hps", o.hps}, std::pair{"hpa", o.hpa}})
    if (v && (!std::isfinite(*v) || *v < 0))
      throw_input(where, name, std::to_string(*v), "expected a finite value >= 0 or none");
  if (o.interventions < 0)
    throw_input(where, "interventions", std::to_string(o.interventions), "expected >= 0");
  transaction([&] {
    move(round, {RoundState::running}, "finish");
    sql::Stmt q(db_, path_,
                "UPDATE rounds SET state = 'finished', finished_us = ?, winner = ?, cause = ?, "
                "fault = ?, robot_safe = ?, duration_s = ?, hps = ?, hpa = ?, interventions = ?, "
                "log_path = CASE WHEN ? = '' THEN log_path ELSE ? END WHERE id = ?");
    q.bind(1, o.finished_us).bind(2, o.winner).bind(3, o.cause).bind(4, o.fault)
        .bind(5, o.robot_safe).bind(6, o.duration_s).bind(7, o.hps).bind(8, o.hpa)
        .bind(9, o.interventions).bind(10, o.log_path).bind(11, o.log_path).bind(12, round)
        .run();
    nlohmann::json p = {{"winner", o.winner},         {"cause", o.cause},
                        {"fault", o.fault},           {"robot_safe", o.robot_safe},
                        {"duration_s", o.duration_s}, {"interventions", o.interventions}};
    p["hps"] = o.hps ? nlohmann::json(*o.hps) : nlohmann::json(nullptr);
    p["hpa"] = o.hpa ? nlohmann::json(*o.hpa) : nlohmann::json(nullptr);
    add_event(require_round(round).session, round, o.finished_us, "finished", p.dump());
  });
}

void TrialStore::abort_round(int64_t round, int64_t time_us, const std::string& reason) {
  transaction([&] {
    move(round, {RoundState::armed, RoundState::countdown, RoundState::running}, "abort");
    sql::Stmt q(db_, path_,
                "UPDATE rounds SET state = 'aborted', finished_us = ?, aborted_reason = ?, "
                "duration_s = CASE WHEN started_us IS NULL THEN NULL ELSE (? - started_us) / 1e6 END "
                "WHERE id = ?");
    q.bind(1, time_us).bind(2, reason).bind(3, time_us).bind(4, round).run();
    nlohmann::json p = {{"reason", reason}};
    add_event(require_round(round).session, round, time_us, "aborted", p.dump());
  });
}

void TrialStore::set_log_path(int64_t round, const std::string& log_path) {
  transaction([&] {
    require_round(round);
    sql::Stmt q(db_, path_, "UPDATE rounds SET log_path = ? WHERE id = ?");
    q.bind(1, log_path).bind(2, round).run();
  });
}

std::optional<RoundRecord> TrialStore::round(int64_t id) const {
  std::string s = std::string("SELECT ") + kRoundColumns + " FROM rounds WHERE id = ?";
  sql::Stmt q(db_, path_, s.c_str());
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  return read_round(q, path_);
}

std::vector<RoundRecord> TrialStore::rounds(const RoundFilter& f) const {
  std::string s = std::string("SELECT ") + kRoundColumns +
                  " FROM rounds WHERE (?1 IS NULL OR session = ?1) AND (?2 = '' OR method = ?2)"
                  " AND (?3 = '' OR role = ?3) AND (?4 = '' OR state = ?4) ORDER BY id";
  sql::Stmt q(db_, path_, s.c_str());
  q.bind(1, f.session).bind(2, f.method).bind(3, f.role)
      .bind(4, f.state ? std::string(to_string(*f.state)) : std::string());
  std::vector<RoundRecord> out;
  while (q.step()) out.push_back(read_round(q, path_));
  return out;
}

int64_t TrialStore::last_round_id() const {
  sql::Stmt q(db_, path_, "SELECT coalesce(max(id), 0) FROM rounds");
  return q.step() ? q.i64(0) : 0;
}

// ---- annotations and events ---------------------------------------------------

int64_t TrialStore::annotate(int64_t round, int64_t time_us, const std::string& text,
                             const std::string& outcome_override) {
  if (!valid_override(outcome_override))
    throw_input(path_ + ": round " + std::to_string(round), "outcome", outcome_override,
                "expected robot|human|draw|void");
  if (text.empty() && outcome_override.empty())
    throw_input(path_ + ": round " + std::to_string(round), "text", text,
                "an annotation needs a text or an outcome override");
  int64_t id = 0;
  transaction([&] {
    RoundRecord r = require_round(round);
    sql::Stmt q(db_, path_,
                "INSERT INTO annotations (round, time_us, text, outcome_override) VALUES (?, ?, ?, ?)");
    q.bind(1, round).bind(2, time_us).bind(3, text).bind(4, outcome_override).run();
    id = sqlite3_last_insert_rowid(db_);
    nlohmann::json p = {{"annotation", id}, {"text", text}, {"outcome_override", outcome_override}};
    add_event(r.session, round, time_us, "annotated", p.dump());
  });
  return id;
}

std::vector<Annotation> TrialStore::annotations(int64_t round) const {
  sql::Stmt q(db_, path_,
              "SELECT id, round, time_us, text, outcome_override FROM annotations "
              "WHERE round = ? ORDER BY id");
  q.bind(1, round);
  std::vector<Annotation> out;
  while (q.step()) out.push_back({q.i64(0), q.i64(1), q.i64(2), q.text(3), q.text(4)});
  return out;
}

int64_t TrialStore::add_event(int64_t session, std::optional<int64_t> round, int64_t time_us,
                              const std::string& kind, const std::string& payload) {
  std::string body = payload.empty() ? "{}" : payload;
  if (!nlohmann::json::accept(body))
    throw std::invalid_argument(path_ + ": event '" + kind + "': payload is not JSON");
  if (kind.empty()) throw std::invalid_argument(path_ + ": event kind is empty");
  int64_t id = 0;
  transaction([&] {
    sql::Stmt q(db_, path_,
                "INSERT INTO events (session, round, time_us, kind, payload) VALUES (?, ?, ?, ?, ?)");
    if (session > 0)
      q.bind(1, session);
    else
      q.bind_null(1);
    q.bind(2, round).bind(3, time_us).bind(4, kind).bind(5, body).run();
    id = sqlite3_last_insert_rowid(db_);
  });
  return id;
}

std::vector<EventRecord> TrialStore::events(std::optional<int64_t> round) const {
  sql::Stmt q(db_, path_,
              "SELECT id, session, round, time_us, kind, payload FROM events "
              "WHERE (?1 IS NULL OR round = ?1) ORDER BY id");
  q.bind(1, round);
  std::vector<EventRecord> out;
  while (q.step()) out.push_back(read_event(q));
  return out;
}

std::vector<EventRecord> TrialStore::session_events(int64_t session) const {
  sql::Stmt q(db_, path_,
              "SELECT id, session, round, time_us, kind, payload FROM events "
              "WHERE session = ? ORDER BY id");
  q.bind(1, session);
  std::vector<EventRecord> out;
  while (q.step()) out.push_back(read_event(q));
  return out;
}

}  // namespace s2c::trial
