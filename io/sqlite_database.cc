#include "io/sqlite_database.h"

#include <sqlite3.h>

#include "pipeline/model/error.h"

namespace vantage {
namespace {

[[noreturn]] void Fail(sqlite3* db, const std::string& path,
                       const std::string& context) {
  throw SqliteError(
      path, db != nullptr ? sqlite3_errmsg(db) : "out of memory", context,
      db != nullptr ? sqlite3_extended_errcode(db) : SQLITE_NOMEM);
}

}  // namespace

bool SqliteError::busy() const {
  const int primary = code_ & 0xff;
  return primary == SQLITE_BUSY || primary == SQLITE_LOCKED;
}

SqliteStatement::SqliteStatement(sqlite3* db, const std::string& path,
                                 const char* sql)
    : db_(db), path_(path) {
  if (sqlite3_prepare_v2(db_, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
    Fail(db_, path_, std::string("preparing \"") + sql + "\"");
  }
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(stmt_); }

SqliteStatement::SqliteStatement(SqliteStatement&& other) noexcept
    : db_(other.db_), stmt_(other.stmt_), path_(std::move(other.path_)) {
  other.stmt_ = nullptr;
}

void SqliteStatement::Check(int code, const char* what) const {
  if (code != SQLITE_OK) {
    Fail(db_, path_, std::string(what) + " in \"" + sqlite3_sql(stmt_) + "\"");
  }
}

SqliteStatement& SqliteStatement::BindInt(int index, int64_t value) {
  Check(sqlite3_bind_int64(stmt_, index, value), "bind");
  return *this;
}

SqliteStatement& SqliteStatement::BindDouble(int index, double value) {
  Check(sqlite3_bind_double(stmt_, index, value), "bind");
  return *this;
}

SqliteStatement& SqliteStatement::BindText(int index, std::string_view text) {
  Check(sqlite3_bind_text64(stmt_, index, text.data(), text.size(),
                            SQLITE_TRANSIENT, SQLITE_UTF8),
        "bind");
  return *this;
}

SqliteStatement& SqliteStatement::BindBlob(int index, std::string_view bytes) {
  // A null pointer would bind NULL; an empty blob must stay a blob.
  static const char kEmpty = 0;
  Check(
      sqlite3_bind_blob64(stmt_, index, bytes.empty() ? &kEmpty : bytes.data(),
                          bytes.size(), SQLITE_TRANSIENT),
      "bind");
  return *this;
}

bool SqliteStatement::Step() {
  const int code = sqlite3_step(stmt_);
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  // sqlite3_errmsg describes the step's failure only before the reset.
  const std::string message = sqlite3_errmsg(db_);
  sqlite3_reset(stmt_);
  throw SqliteError(path_, message,
                    std::string("running \"") + sqlite3_sql(stmt_) + "\"",
                    code);
}

void SqliteStatement::Run() {
  while (Step()) {
  }
  Reset();
}

void SqliteStatement::Reset() { sqlite3_reset(stmt_); }

int64_t SqliteStatement::ColumnInt(int column) const {
  return sqlite3_column_int64(stmt_, column);
}

double SqliteStatement::ColumnDouble(int column) const {
  return sqlite3_column_double(stmt_, column);
}

std::string SqliteStatement::ColumnText(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  return text == nullptr ? std::string()
                         : std::string(reinterpret_cast<const char*>(text),
                                       static_cast<size_t>(size));
}

std::string_view SqliteStatement::ColumnBlob(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  return data == nullptr ? std::string_view()
                         : std::string_view(static_cast<const char*>(data),
                                            static_cast<size_t>(size));
}

bool SqliteStatement::ColumnIsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

SqliteDatabase::SqliteDatabase(const std::string& path, bool create)
    : path_(path) {
  const int flags =
      SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) |
      SQLITE_OPEN_NOMUTEX;  // one connection per thread: ours are private
  const int code = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (code != SQLITE_OK) {
    const std::string message =
        db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw SqliteError(path, message, "opening the database", code);
  }
  sqlite3_extended_result_codes(db_, 1);
  // Another process (a second vantage on the same workspace, a test
  // polling it) may hold the lock for one transaction; wait for it.
  sqlite3_busy_timeout(db_, 10000);
}

SqliteDatabase::~SqliteDatabase() { sqlite3_close(db_); }

void SqliteDatabase::Execute(const char* sql) {
  char* error = nullptr;
  const int code = sqlite3_exec(db_, sql, nullptr, nullptr, &error);
  if (code != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    throw SqliteError(path_, message, std::string("running \"") + sql + "\"",
                      code);
  }
}

SqliteStatement SqliteDatabase::Prepare(const char* sql) {
  return SqliteStatement(db_, path_, sql);
}

std::string SqliteDatabase::QueryText(const char* sql) {
  SqliteStatement statement = Prepare(sql);
  return statement.Step() ? statement.ColumnText(0) : std::string();
}

SqliteTransaction::SqliteTransaction(SqliteDatabase* db) : db_(db) {
  db_->Execute("BEGIN IMMEDIATE");
}

SqliteTransaction::~SqliteTransaction() {
  if (done_) return;
  try {
    db_->Execute("ROLLBACK");
  } catch (const SqliteError&) {
    // SQLite may already have rolled back (e.g. after SQLITE_FULL); there
    // is nothing left to undo and a destructor must not throw.
  }
}

void SqliteTransaction::Commit() {
  db_->Execute("COMMIT");
  done_ = true;
}

}  // namespace vantage
