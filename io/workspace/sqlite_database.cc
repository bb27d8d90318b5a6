#include "io/workspace/sqlite_database.h"

#include <sqlite3.h>

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

bool IsCorruption(int code) {
  const int primary = code & 0xff;
  // A short read is a file that ends before its header says it does.
  return primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB ||
         code == SQLITE_IOERR_SHORT_READ;
}

// Why SQLite opened `path` read-only: the OS error of writing to it
// (EROFS, EACCES), or 0 when the file is writable and it was the file's
// own header that asked for it (a write version this SQLite does not
// know: a damaged or future file; found by fuzzing).
int ReadOnlyCause(const std::string& path) {
  return access(path.c_str(), W_OK) == 0 ? 0 : errno;
}

// The result codes by which SQLite says the system refused, not the data.
bool IsSystemFailure(int code) {
  if (IsCorruption(code)) return false;
  switch (code & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_NOLFS:
      return true;
    default:
      return false;
  }
}

// The OS error behind SQLite's last failure. SQLite records it only for
// some calls (sqlite3_system_errno is 0 after a failed write of the WAL,
// for one), so the thread's errno, cleared before the call, stands in: a
// failed statement ends at the system call that failed.
int SystemErrno(sqlite3* db) {
  const int recorded = sqlite3_system_errno(db);
  return recorded != 0 ? recorded : errno;
}

// "No space left on device": the OS error behind the failure when SQLite
// kept one, else the one its code stands for, else SQLite's own words.
std::string OsError(int os, int code, const std::string& sqlite_message) {
  if (os != 0) return std::strerror(os);
  switch (code & 0xff) {
    case SQLITE_FULL:
      return std::strerror(ENOSPC);
    case SQLITE_READONLY:
      return std::strerror(EROFS);
    default:
      return sqlite_message;
  }
}

// `os` is sqlite3_system_errno, read before anything else runs on the
// connection (a reset or a rollback replaces it).
[[noreturn]] void Throw(int os, const std::string& path,
                        const std::string& message, const std::string& context,
                        int code) {
  if ((code & 0xff) == SQLITE_READONLY) {
    os = ReadOnlyCause(path);
    if (os == 0) {
      throw SqliteError(path, message + ", though the file is writable",
                        context, SQLITE_CORRUPT);
    }
  }
  if (IsSystemFailure(code)) {
    const bool opening = (code & 0xff) == SQLITE_CANTOPEN;
    throw IoError(path + (opening ? ": cannot open: " : ": cannot write: ") +
                  OsError(os, code, message) + " (SQLite: " + message + ")");
  }
  throw SqliteError(path, message, context, code);
}

[[noreturn]] void Fail(sqlite3* db, const std::string& path,
                       const std::string& context) {
  Throw(db != nullptr ? SystemErrno(db) : 0, path,
        db != nullptr ? sqlite3_errmsg(db) : "out of memory", context,
        db != nullptr ? sqlite3_extended_errcode(db) : SQLITE_NOMEM);
}

}  // namespace

SqliteError::SqliteError(const std::string& path,
                         const std::string& sqlite_message,
                         const std::string& context, int code)
    // A damaged file is the user's to replace; the statement that ran into
    // it means nothing to them.
    : InputError(IsCorruption(code)
                     ? path + ": damaged database file (SQLite: " +
                           sqlite_message + ")"
                     : path + ": " + sqlite_message +
                           (context.empty() ? "" : " (" + context + ")")),
      sqlite_message_(sqlite_message),
      code_(code) {}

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
  errno = 0;  // see SystemErrno
  const int code = sqlite3_step(stmt_);
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  // sqlite3_errmsg describes the step's failure only before the reset.
  const std::string message = sqlite3_errmsg(db_);
  const int extended = sqlite3_extended_errcode(db_);
  const int os = SystemErrno(db_);
  sqlite3_reset(stmt_);
  Throw(os, path_, message,
        std::string("running \"") + sqlite3_sql(stmt_) + "\"", extended);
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

namespace {

// `path` as an SQLite file: URI (RFC 3986: the characters with a meaning
// in a URI are percent-encoded).
std::string FileUri(const std::string& path) {
  std::string uri = "file:";
  for (unsigned char c : path) {
    if (std::isalnum(c) || std::strchr("/-._~", c) != nullptr) {
      uri += static_cast<char>(c);
    } else {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", c);
      uri += escaped;
    }
  }
  return uri;
}

}  // namespace

SqliteDatabase::SqliteDatabase(const std::string& path, bool create)
    : path_(path) {
  // One connection per thread: ours are private (NOMUTEX).
  Open(path, SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) |
                 SQLITE_OPEN_NOMUTEX);
}

SqliteDatabase::SqliteDatabase(const std::string& path, ReadOnlySnapshot)
    : path_(path) {
  Open(FileUri(path) + "?immutable=1",
       SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX);
}

void SqliteDatabase::Open(const std::string& name, int flags) {
  const std::string& path = path_;
  const int code = sqlite3_open_v2(name.c_str(), &db_, flags, nullptr);
  if (code != SQLITE_OK) {
    const std::string message =
        db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    const int os = db_ != nullptr ? sqlite3_system_errno(db_) : 0;
    sqlite3_close(db_);
    db_ = nullptr;
    if (IsSystemFailure(code)) {
      throw IoError(
          path + ": cannot open: " + (os != 0 ? std::strerror(os) : message));
    }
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
  errno = 0;  // see SystemErrno
  const int code = sqlite3_exec(db_, sql, nullptr, nullptr, &error);
  if (code != SQLITE_OK) {
    const int os = SystemErrno(db_);
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    Throw(os, path_, message, std::string("running \"") + sql + "\"",
          sqlite3_extended_errcode(db_));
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
  } catch (const std::exception&) {
    // SQLite may already have rolled back (e.g. after SQLITE_FULL); there
    // is nothing left to undo and a destructor must not throw.
  }
}

void SqliteTransaction::Commit() {
  db_->Execute("COMMIT");
  done_ = true;
}

}  // namespace vantage
