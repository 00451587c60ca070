#include "backend/trial/sqlite.h"

#include "backend/base/error.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace s2c::trial::sql {

void fail(sqlite3* db, const std::string& path, const std::string& what) {
  std::string msg = path + ": " + what;
  if (db) msg += std::string(" (") + sqlite3_errmsg(db) + ")";
  // The store's own writes satisfy its CHECK constraints; a file whose schema
  // refuses them is damaged or not an s2c store: bad input naming the file.
  if (db && sqlite3_extended_errcode(db) == SQLITE_CONSTRAINT_CHECK)
    throw InputError(msg + ": the file's schema refuses a valid row (a damaged or foreign trial store)");
  throw Error(msg, db ? sqlite3_errcode(db) & 0xff : SQLITE_ERROR);
}

Stmt::Stmt(sqlite3* db, const std::string& path, const char* sql) : db_(db), path_(path) {
  if (sqlite3_prepare_v2(db, sql, -1, &st_, nullptr) != SQLITE_OK)
    fail(db, path, std::string("cannot prepare '") + sql + "'");
}

Stmt::~Stmt() { sqlite3_finalize(st_); }

Stmt& Stmt::bind(int i, int64_t v) {
  if (sqlite3_bind_int64(st_, i, v) != SQLITE_OK) fail(db_, path_, "bind failed");
  return *this;
}

Stmt& Stmt::bind(int i, double v) {
  if (std::isnan(v)) return bind_null(i);
  if (sqlite3_bind_double(st_, i, v) != SQLITE_OK) fail(db_, path_, "bind failed");
  return *this;
}

Stmt& Stmt::bind(int i, const std::string& v) {
  if (sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK)
    fail(db_, path_, "bind failed");
  return *this;
}

Stmt& Stmt::bind_null(int i) {
  if (sqlite3_bind_null(st_, i) != SQLITE_OK) fail(db_, path_, "bind failed");
  return *this;
}

bool Stmt::step() {
  int rc = sqlite3_step(st_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, path_, std::string("statement failed: ") + sqlite3_sql(st_));
}

void Stmt::run() {
  while (step()) {
  }
}

void Stmt::reset() {
  sqlite3_reset(st_);
  sqlite3_clear_bindings(st_);
}

bool Stmt::is_null(int col) const { return sqlite3_column_type(st_, col) == SQLITE_NULL; }
int64_t Stmt::i64(int col) const { return sqlite3_column_int64(st_, col); }
double Stmt::f64(int col) const {
  return is_null(col) ? std::numeric_limits<double>::quiet_NaN() : sqlite3_column_double(st_, col);
}
std::string Stmt::text(int col) const {
  const unsigned char* p = sqlite3_column_text(st_, col);
  if (!p) return {};
  return std::string(reinterpret_cast<const char*>(p), static_cast<size_t>(sqlite3_column_bytes(st_, col)));
}
std::optional<int64_t> Stmt::opt_i64(int col) const {
  if (is_null(col)) return std::nullopt;
  return i64(col);
}
std::optional<double> Stmt::opt_f64(int col) const {
  if (is_null(col)) return std::nullopt;
  return sqlite3_column_double(st_, col);
}

void exec(sqlite3* db, const std::string& path, const char* sql) {
  char* err = nullptr;
  int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = path + ": '" + sql + "' failed (" + (err ? err : "?") + ")";
    sqlite3_free(err);
    throw Error(msg, rc & 0xff);
  }
}

}  // namespace s2c::trial::sql
