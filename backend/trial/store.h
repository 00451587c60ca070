// The trial store: every session, round, annotation and event of the hardware
// (or twin) trials in one SQLite file, so nothing an operator ran is lost.
//
//   trial::TrialStore store("trials.db");                 // console: create/open, recover
//   auto s = store.create_session({.started_us = now, .robot = "go2", .game = "asymmetric"});
//   auto r = store.create_round({.session = s, .method = "s2c", .role = "attacker",
//                                .game = "asymmetric", .armed_us = now});
//   store.set_countdown(r, now); store.start_round(r, now);
//   store.finish_round(r, outcome);   // or store.abort_round(r, now, "watchdog: robot stale");
//
// Guarantees: WAL journal, foreign keys on, synchronous=FULL, every change in
// one transaction (a state change and its event commit together), schema
// versioned by PRAGMA user_version with a migration list. Opening runs an
// integrity check; a round left armed/countdown/running by a crash is marked
// aborted ("console interrupted"). Only one console may hold a store: it
// keeps an flock on PATH.lock, which the kernel releases when the process
// dies, so a later open knows whether a live console owns the running round.
//
// Bad files (missing for a tool, not SQLite, another application's database,
// a newer schema, a failed integrity check, a store held by another console)
// are InputErrors naming the file. Not thread-safe: one TrialStore per thread.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace s2c::trial {

inline constexpr int kSchemaVersion = 1;
inline constexpr int64_t kApplicationId = 0x53324354;  // "S2CT"
inline constexpr const char* kInterruptedReason = "console interrupted";

enum class RoundState { armed, countdown, running, finished, aborted };
const char* to_string(RoundState s);
// Throws InputError naming `where` for an unknown name.
RoundState parse_round_state(const std::string& s, const std::string& where = "state");
bool is_live(RoundState s);  // armed, countdown or running

struct SessionInfo {
  int64_t id = 0;           // assigned by create_session: random, never reused
  int64_t started_us = 0;   // microseconds since the epoch
  std::string config;       // the console config (YAML text or path)
  std::string robot;        // robot model, e.g. "go2"
  std::string game;         // "symmetric" | "asymmetric"
  bool twin = false;        // simulated twin instead of hardware
  std::string notes;
};

struct NewRound {
  int64_t session = 0;
  std::string method;       // task policy method, e.g. "s2c"
  std::string role;         // robot role: attacker | defender | player0 | player1
  std::string game;         // symmetric | asymmetric
  int64_t armed_us = 0;
  std::string log_path;     // the round's LCM log (may be set later)
};

struct RoundOutcome {
  int64_t finished_us = 0;
  std::string winner;       // robot | human | draw
  std::string cause;        // touchdown | contact | fell | out_of_bounds | time_out | draw
  std::string fault;        // robot | human | "" (who violated safety, if anyone)
  bool robot_safe = true;   // no safety violation by the robot in the round
  double duration_s = 0;
  std::optional<double> hps;  // human peak speed (m/s); nullopt when not measurable
  std::optional<double> hpa;  // human peak acceleration (m/s^2)
  int interventions = 0;      // filter interventions in the round
  std::string log_path;       // "" keeps the one given at arming
};

struct RoundRecord {
  int64_t id = 0;
  int64_t session = 0;
  std::string method, role, game;
  RoundState state = RoundState::armed;
  int64_t armed_us = 0;
  std::optional<int64_t> started_us, finished_us;
  std::string winner, cause, fault;  // "" until finished (the original outcome; overrides live in annotations)
  std::optional<bool> robot_safe;
  std::optional<double> duration_s, hps, hpa;
  int interventions = 0;
  std::string log_path;
  std::string aborted_reason;
};

struct Annotation {
  int64_t id = 0;
  int64_t round = 0;
  int64_t time_us = 0;
  std::string text;
  std::string outcome_override;  // "" | robot | human | draw | void
};

struct EventRecord {
  int64_t id = 0;
  int64_t session = 0;               // 0 when not tied to a session
  std::optional<int64_t> round;      // nullopt for session-level events
  int64_t time_us = 0;
  std::string kind;                  // armed, countdown, started, finished, aborted, annotated, recovered, ...
  std::string payload;               // JSON text ("{}" when empty)
};

struct RoundFilter {
  std::optional<int64_t> session;
  std::string method;  // "" any
  std::string role;    // "" any
  std::optional<RoundState> state;
};

enum class StoreMode {
  // The console: creates the file when missing, takes the owner lock (an
  // InputError when another console holds it), migrates and recovers.
  console,
  // `s2c trials`: the file must exist and already be a store. Recovers (and
  // migrates) only when no console holds the lock; never creates.
  tool,
};

class TrialStore {
 public:
  explicit TrialStore(const std::string& path, StoreMode mode = StoreMode::console);
  ~TrialStore();
  TrialStore(const TrialStore&) = delete;
  TrialStore& operator=(const TrialStore&) = delete;

  const std::string& path() const { return path_; }
  // Rounds this open marked aborted because a crash had left them live.
  const std::vector<int64_t>& recovered_rounds() const { return recovered_; }
  // Whether this store holds the console lock.
  bool owns_lock() const { return lock_fd_ >= 0; }

  // Caps the database file at about `bytes` (SQLite's max_page_count): a
  // write past it fails with "database or disk is full", as on a full disk.
  // For tests of what happens then, and for a store on a small partition.
  void limit_size(int64_t bytes);

  int64_t create_session(const SessionInfo& s);
  std::optional<SessionInfo> session(int64_t id) const;
  std::vector<SessionInfo> sessions() const;

  // Rounds move armed → [countdown →] running → finished, or to aborted from
  // any live state. A move from the wrong state is a std::logic_error; bad
  // field values (role, game, winner, ...) are InputErrors. Each move writes
  // its event in the same transaction.
  int64_t create_round(const NewRound& r);
  void set_countdown(int64_t round, int64_t time_us);
  void start_round(int64_t round, int64_t time_us);
  void finish_round(int64_t round, const RoundOutcome& o);
  void abort_round(int64_t round, int64_t time_us, const std::string& reason);
  void set_log_path(int64_t round, const std::string& log_path);

  std::optional<RoundRecord> round(int64_t id) const;
  std::vector<RoundRecord> rounds(const RoundFilter& f = {}) const;
  // The highest round id (0 when there is none).
  int64_t last_round_id() const;

  // An annotation: a note and/or an outcome override (the round's own
  // outcome is never changed; reports apply the latest override). InputError
  // for an unknown round, a bad override, or neither text nor override.
  int64_t annotate(int64_t round, int64_t time_us, const std::string& text,
                   const std::string& outcome_override = "");
  std::vector<Annotation> annotations(int64_t round) const;

  // `payload` must be JSON (std::invalid_argument otherwise); "" means "{}".
  int64_t add_event(int64_t session, std::optional<int64_t> round, int64_t time_us,
                    const std::string& kind, const std::string& payload = "{}");
  std::vector<EventRecord> events(std::optional<int64_t> round) const;  // nullopt: all
  std::vector<EventRecord> session_events(int64_t session) const;

  // Runs `fn` in one transaction (BEGIN IMMEDIATE ... COMMIT; ROLLBACK when it
  // throws). Nested calls join the outer transaction.
  void transaction(const std::function<void()>& fn);

 private:
  void open_checked(StoreMode mode);
  bool try_lock();
  void unlock();
  void check_integrity();
  void create_or_migrate(int from_version);
  void recover();
  RoundRecord require_round(int64_t id) const;
  void move(int64_t round, std::initializer_list<RoundState> from, const char* what);

  std::string path_;
  sqlite3* db_ = nullptr;
  int lock_fd_ = -1;
  int tx_depth_ = 0;
  std::vector<int64_t> recovered_;
};

// Valid values (used by the store and by `s2c trials annotate`).
bool valid_role(const std::string& s);
bool valid_game(const std::string& s);
bool valid_winner(const std::string& s);      // robot | human | draw
bool valid_override(const std::string& s);    // "" | robot | human | draw | void

}  // namespace s2c::trial
