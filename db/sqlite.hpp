// A small RAII layer over the SQLite C API: one connection (Database), prepared statements
// (Statement) and write transactions (Transaction). Host code, not the hot path: every failure
// throws DbError naming the operation, the database path and SQLite's own message, so a setup
// error reads "sqlite prepare failed on /lab/rig.db: no such table: runs [SQL: SELECT ...]".
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace imurig::db {

/// Every SQLite failure. code() is SQLite's extended result code (SQLITE_CONSTRAINT_CHECK, ...),
/// 0 when the failure was found by this layer (wrong column type, unknown parameter name).
class DbError : public std::runtime_error {
 public:
  DbError(const std::string& message, int code) : std::runtime_error(message), code_(code) {}
  int code() const noexcept { return code_; }

 private:
  int code_;
};

struct OpenOptions {
  bool read_only = false;  // no create, no schema change; WAL is kept as the file has it
  bool create = true;      // create the file when missing (ignored when read_only)
  int busy_timeout_ms = 5000;
  /// PRAGMA synchronous. FULL: each commit is on disk when commit() returns, even across a power
  /// cut (commits are per completed stage, a few per run, so the fsync costs nothing that matters).
  std::string_view synchronous = "FULL";
};

/// One open connection. Opening sets WAL journal mode (concurrent readers while the engine
/// writes), foreign_keys=ON (off by default in SQLite) and the busy timeout.
class Database {
 public:
  static Database open(const std::filesystem::path& path, const OpenOptions& options = {});

  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  const std::filesystem::path& path() const noexcept { return path_; }
  sqlite3* handle() const noexcept { return handle_; }

  /// Runs one or more ';'-separated statements with no parameters and no result rows wanted.
  void exec(std::string_view sql);

  std::int64_t last_insert_rowid() const noexcept;
  /// Rows changed by the most recent INSERT/UPDATE/DELETE.
  std::int64_t changes() const noexcept;
  bool in_transaction() const noexcept;

  /// PRAGMA user_version: the schema version (db/migrations.hpp).
  int user_version();
  std::int64_t application_id();
  std::string journal_mode();

  /// PRAGMA integrity_check rows; {"ok"} for a sound file.
  std::vector<std::string> integrity_check();
  /// PRAGMA foreign_key_check rows, as "table rowid=N -> parent"; empty when every reference holds.
  std::vector<std::string> foreign_key_check();

  /// Copies the whole database into `destination` (overwritten) with the online backup API, so
  /// the copy is a consistent snapshot even while other connections write.
  void backup_to(const std::filesystem::path& destination);

  /// Throws DbError for a non-OK SQLite result: "sqlite <operation> failed on <path>: <message>".
  void check(int rc, std::string_view operation, std::string_view sql = {}) const;

 private:
  Database(sqlite3* handle, std::filesystem::path path) : handle_(handle), path_(std::move(path)) {}
  /// sqlite3_open_v2 on `name` (the path or a URI) and the connection settings.
  static Database open_configured(const std::filesystem::path& path, const std::string& name,
                                  int flags, const OpenOptions& options);
  /// Whether the schema can be read (a read-only WAL database without its -shm cannot).
  bool readable();

  sqlite3* handle_ = nullptr;
  std::filesystem::path path_;
};

/// A prepared statement. Parameters are 1-based (SQLite's convention), columns 0-based. Text and
/// blobs are copied when bound (SQLITE_TRANSIENT), so arguments need not outlive the call.
class Statement {
 public:
  Statement(Database& db, std::string_view sql);
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  Statement& bind_int(int index, std::int64_t value);
  /// NaN is stored as NULL (SQLite has no NaN); ±inf are stored as REAL; −0.0 reads back as
  /// +0.0 (SQLite stores integral REAL values as integers). Every other double is bit-exact.
  Statement& bind_double(int index, double value);
  Statement& bind_text(int index, std::string_view value);
  Statement& bind_blob(int index, std::span<const std::uint8_t> value);
  Statement& bind_null(int index);
  Statement& bind_optional_int(int index, const std::optional<std::int64_t>& value);
  Statement& bind_optional_double(int index, const std::optional<double>& value);
  /// Empty text is bound as NULL ("unknown").
  Statement& bind_text_or_null(int index, std::string_view value);

  /// The same by parameter name, written with its prefix (":rate", "@rate" or "$rate").
  Statement& bind_int(std::string_view name, std::int64_t value);
  Statement& bind_double(std::string_view name, double value);
  Statement& bind_text(std::string_view name, std::string_view value);
  Statement& bind_blob(std::string_view name, std::span<const std::uint8_t> value);
  Statement& bind_null(std::string_view name);
  int parameter_index(std::string_view name) const;

  /// Steps once: true when a row is available, false when the statement is done.
  bool step();
  /// Steps to completion; throws if the statement returns a row (use step() for queries).
  void run();
  /// Resets for another execution; keeps bindings unless clear_bindings() is called.
  void reset();
  void clear_bindings();

  int column_count() const noexcept;
  bool is_null(int column) const;
  std::int64_t column_int(int column) const;
  double column_double(int column) const;  // NULL reads as NaN
  std::string column_text(int column) const;
  std::vector<std::uint8_t> column_blob(int column) const;
  /// Valid until the next step(), reset() or destruction.
  std::span<const std::uint8_t> column_blob_view(int column) const;
  std::optional<std::int64_t> column_optional_int(int column) const;
  std::optional<double> column_optional_double(int column) const;
  std::optional<std::string> column_optional_text(int column) const;

  std::string_view sql() const;

 private:
  void check_bind(int rc, int index) const;
  void check_column(int column) const;

  Database* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

enum class TransactionKind {
  kImmediate,  // BEGIN IMMEDIATE: takes the write lock now, so a stage never fails half-way on
               // SQLITE_BUSY when it first writes
  kDeferred,   // BEGIN: for read-only snapshots
};

/// BEGIN on construction, ROLLBACK on destruction unless commit() succeeded. Not nestable (SQLite
/// transactions are not); constructing one while another is open throws.
class Transaction {
 public:
  explicit Transaction(Database& db, TransactionKind kind = TransactionKind::kImmediate);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  void commit();
  bool committed() const noexcept { return done_; }

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace imurig::db
