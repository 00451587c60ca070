// Thin RAII helpers over the SQLite C API for the trial store: a connection,
// prepared statements with typed binds and columns, and errors that name the
// database file. Internal to backend/trial.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace s2c::trial::sql {

// A failed SQLite call, with SQLite's primary result code at the failure
// (a later ROLLBACK resets the connection's own).
class Error : public std::runtime_error {
 public:
  Error(const std::string& what, int code) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }  // SQLITE_CONSTRAINT, SQLITE_FULL, ...

 private:
  int code_;
};

// Throws Error: what, the file and SQLite's own message.
[[noreturn]] void fail(sqlite3* db, const std::string& path, const std::string& what);

class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& path, const char* sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  // Binds are 1-based, like SQLite's.
  Stmt& bind(int i, int64_t v);
  Stmt& bind(int i, int v) { return bind(i, static_cast<int64_t>(v)); }
  Stmt& bind(int i, double v);  // NaN binds NULL
  Stmt& bind(int i, const std::string& v);
  Stmt& bind(int i, const char* v) { return bind(i, std::string(v)); }
  Stmt& bind(int i, bool v) { return bind(i, static_cast<int64_t>(v ? 1 : 0)); }
  Stmt& bind_null(int i);
  template <class T>
  Stmt& bind(int i, const std::optional<T>& v) {
    return v ? bind(i, *v) : bind_null(i);
  }

  // true while a row is available; false when done. Throws on error.
  bool step();
  // step() that must finish without rows.
  void run();
  void reset();

  bool is_null(int col) const;
  int64_t i64(int col) const;
  double f64(int col) const;  // NULL reads as NaN
  std::string text(int col) const;
  std::optional<int64_t> opt_i64(int col) const;
  std::optional<double> opt_f64(int col) const;

 private:
  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* st_ = nullptr;
};

// Runs one or more statements without results.
void exec(sqlite3* db, const std::string& path, const char* sql);

}  // namespace s2c::trial::sql
