// A thin RAII wrapper of the SQLite C API: a connection, prepared statements
// and transactions. A SQLite failure is thrown as one of two errors, by its
// result code: the system's (a full disk, a read-only or unreadable file,
// an I/O error) as an IoError naming the file and the OS error, everything
// else (a corrupt or foreign file, a constraint) as a SqliteError, an
// InputError naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "pipeline/base/error.h"

struct sqlite3;
struct sqlite3_stmt;

namespace vantage {

// What SQLite said, kept apart from the message so that callers can reword
// it (e.g. "not a Vantage workspace: file is not a database").
class SqliteError : public InputError {
 public:
  SqliteError(const std::string& path, const std::string& sqlite_message,
              const std::string& context, int code);
  const std::string& sqlite_message() const { return sqlite_message_; }
  // Another connection held the lock past the busy timeout: the file is
  // fine, it is in use.
  bool busy() const;

 private:
  std::string sqlite_message_;
  int code_;  // SQLite's (extended) result code
};

class SqliteStatement {
 public:
  SqliteStatement(sqlite3* db, const std::string& path, const char* sql);
  ~SqliteStatement();
  SqliteStatement(SqliteStatement&& other) noexcept;
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;
  SqliteStatement& operator=(SqliteStatement&&) = delete;

  // Parameters are numbered from 1 as in SQL; each returns *this to chain.
  SqliteStatement& BindInt(int index, int64_t value);
  SqliteStatement& BindDouble(int index, double value);
  SqliteStatement& BindText(int index, std::string_view text);
  SqliteStatement& BindBlob(int index, std::string_view bytes);

  // True when a row is available, false when the statement is done.
  bool Step();
  // Runs a statement that returns no rows, then resets it for reuse.
  void Run();
  void Reset();  // ready to step again; bindings are kept

  // Columns are numbered from 0.
  int64_t ColumnInt(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  // Valid until the next Step/Reset.
  std::string_view ColumnBlob(int column) const;
  bool ColumnIsNull(int column) const;

 private:
  void Check(int code, const char* what) const;

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
};

class SqliteDatabase {
 public:
  // Opens (creating it if `create`) the database file. Throws InputError
  // "PATH: ..." if it cannot be opened; whether it is a database at all is
  // only known at the first query (SQLite opens files lazily).
  SqliteDatabase(const std::string& path, bool create);
  // Read-only and immutable (SQLite's `immutable=1`): no lock, no journal,
  // no -shm file, so any number of processes on any number of machines
  // (NFS included) can read it at once, as long as nobody writes it.
  struct ReadOnlySnapshot {};
  SqliteDatabase(const std::string& path, ReadOnlySnapshot);
  ~SqliteDatabase();
  SqliteDatabase(const SqliteDatabase&) = delete;
  SqliteDatabase& operator=(const SqliteDatabase&) = delete;

  const std::string& path() const { return path_; }
  // One or more statements without results (schema, pragmas).
  void Execute(const char* sql);
  SqliteStatement Prepare(const char* sql);
  // A one-row, one-column query (e.g. "PRAGMA journal_mode=WAL").
  std::string QueryText(const char* sql);

 private:
  void Open(const std::string& name, int flags);

  sqlite3* db_ = nullptr;
  std::string path_;
};

// BEGIN IMMEDIATE on construction (take the write lock up front, so a
// concurrent writer waits here, not halfway through); rolled back unless
// Commit() is called.
class SqliteTransaction {
 public:
  explicit SqliteTransaction(SqliteDatabase* db);
  ~SqliteTransaction();
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  void Commit();

 private:
  SqliteDatabase* db_;
  bool done_ = false;
};

}  // namespace vantage
