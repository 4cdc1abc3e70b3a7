#include "db/sqlite.hpp"

#include <sqlite3.h>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <utility>

namespace imurig::db {
namespace {

// SQL in messages is cut so a multi-kilobyte migration does not flood the error text.
std::string sql_excerpt(std::string_view sql) {
  constexpr std::size_t kMax = 160;
  std::string s(sql.substr(0, kMax));
  for (char& c : s) {
    if (c == '\n' || c == '\t') c = ' ';
  }
  if (sql.size() > kMax) s += "...";
  return s;
}

std::string error_text(sqlite3* handle, int rc) {
  if (handle != nullptr && sqlite3_errcode(handle) == rc) return sqlite3_errmsg(handle);
  return sqlite3_errstr(rc);
}

// A read-only URI for `path` that tells SQLite the file cannot change (immutable=1): no -shm or
// -wal file is created or read, so a database in a read-only directory or mount can be read.
std::string immutable_uri(const std::filesystem::path& path) {
  std::string uri = "file:";
  for (const char c : path.string()) {
    if (c == '%' || c == '?' || c == '#') {
      uri += fmt::format("%{:02X}", static_cast<unsigned char>(c));
    } else {
      uri += c;
    }
  }
  return uri + "?mode=ro&immutable=1";
}

// Whether a write-ahead log beside the database holds pages that an immutable open would miss.
bool wal_has_pages(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path.string() + "-wal", ec);
  return !ec && size > 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Database

Database Database::open(const std::filesystem::path& path, const OpenOptions& options) {
  int flags = SQLITE_OPEN_EXRESCODE;
  if (options.read_only) {
    flags |= SQLITE_OPEN_READONLY;
  } else {
    flags |= SQLITE_OPEN_READWRITE;
    if (options.create) flags |= SQLITE_OPEN_CREATE;
  }
  Database db = open_configured(path, path.string(), flags, options);
  if (options.read_only && !db.readable()) {
    // A WAL database needs its -shm file even to be read; in a read-only directory or mount
    // SQLite cannot create it. Without WAL pages to miss, the file is read as immutable instead.
    if (wal_has_pages(path)) {
      throw DbError(fmt::format("{}: cannot be read where it is (a read-only directory?) and its "
                                "write-ahead log {}-wal holds pages; open it once where it can be "
                                "written (any rig command that writes) to fold the log in",
                                path.string(), path.string()),
                    SQLITE_CANTOPEN);
    }
    db = open_configured(path, immutable_uri(path), flags | SQLITE_OPEN_URI, options);
  }
  return db;
}

bool Database::readable() {
  try {
    Statement st(*this, "SELECT count(*) FROM sqlite_schema");
    st.step();
    return true;
  } catch (const DbError&) {
    return false;
  }
}

Database Database::open_configured(const std::filesystem::path& path, const std::string& name,
                                   int flags, const OpenOptions& options) {
  sqlite3* handle = nullptr;
  const int rc = sqlite3_open_v2(name.c_str(), &handle, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = error_text(handle, rc);
    sqlite3_close_v2(handle);  // sqlite3_open_v2 allocates a handle even on failure
    throw DbError(fmt::format("sqlite open failed on {}: {}", path.string(), message), rc);
  }
  Database db(handle, path);
  db.check(sqlite3_extended_result_codes(handle, 1), "enable extended result codes");
  db.check(sqlite3_busy_timeout(handle, options.busy_timeout_ms), "set busy_timeout");
  db.exec("PRAGMA foreign_keys = ON");
  if (!options.read_only) {
    // WAL: readers (rig status, rig query) never block the engine's writes and vice versa.
    const std::string mode = [&] {
      Statement st(db, "PRAGMA journal_mode = WAL");
      st.step();
      return st.column_text(0);
    }();
    if (mode != "wal") {
      throw DbError(
          fmt::format(
              "sqlite journal_mode=WAL failed on {}: the file stays in '{}' mode (WAL needs "
              "a local file system with shared memory)",
              path.string(), mode),
          0);
    }
    db.exec(fmt::format("PRAGMA synchronous = {}", options.synchronous));
  }
  // foreign_keys is silently ignored inside a transaction or by builds without it: verify.
  Statement fk(db, "PRAGMA foreign_keys");
  if (!fk.step() || fk.column_int(0) != 1) {
    throw DbError(fmt::format("sqlite foreign_keys=ON failed on {}", path.string()), 0);
  }
  return db;
}

Database::Database(Database&& other) noexcept
    : handle_(std::exchange(other.handle_, nullptr)), path_(std::move(other.path_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    if (handle_ != nullptr) sqlite3_close_v2(handle_);
    handle_ = std::exchange(other.handle_, nullptr);
    path_ = std::move(other.path_);
  }
  return *this;
}

Database::~Database() {
  // close_v2 defers the close until every statement is finalised, so destruction order of
  // Statements and the Database does not matter.
  if (handle_ != nullptr) sqlite3_close_v2(handle_);
}

void Database::check(int rc, std::string_view operation, std::string_view sql) const {
  if (rc == SQLITE_OK || rc == SQLITE_ROW || rc == SQLITE_DONE) return;
  std::string message =
      fmt::format("sqlite {} failed on {}: {}", operation, path_.string(), error_text(handle_, rc));
  if (!sql.empty()) message += fmt::format(" [SQL: {}]", sql_excerpt(sql));
  throw DbError(message, rc);
}

void Database::exec(std::string_view sql) {
  // sqlite3_exec needs a NUL-terminated string.
  const std::string text(sql);
  char* raw_error = nullptr;
  const int rc = sqlite3_exec(handle_, text.c_str(), nullptr, nullptr, &raw_error);
  if (rc != SQLITE_OK) {
    const std::string message = raw_error != nullptr ? raw_error : sqlite3_errstr(rc);
    sqlite3_free(raw_error);
    throw DbError(fmt::format("sqlite exec failed on {}: {} [SQL: {}]", path_.string(), message,
                              sql_excerpt(sql)),
                  rc);
  }
}

std::int64_t Database::last_insert_rowid() const noexcept {
  return sqlite3_last_insert_rowid(handle_);
}

std::int64_t Database::changes() const noexcept {
  return sqlite3_changes64(handle_);
}

bool Database::in_transaction() const noexcept {
  return sqlite3_get_autocommit(handle_) == 0;
}

int Database::user_version() {
  Statement st(*this, "PRAGMA user_version");
  st.step();
  return static_cast<int>(st.column_int(0));
}

std::int64_t Database::application_id() {
  Statement st(*this, "PRAGMA application_id");
  st.step();
  return st.column_int(0);
}

std::string Database::journal_mode() {
  Statement st(*this, "PRAGMA journal_mode");
  st.step();
  return st.column_text(0);
}

std::vector<std::string> Database::integrity_check() {
  std::vector<std::string> rows;
  Statement st(*this, "PRAGMA integrity_check");
  while (st.step()) rows.push_back(st.column_text(0));
  return rows;
}

std::vector<std::string> Database::foreign_key_check() {
  std::vector<std::string> rows;
  Statement st(*this, "PRAGMA foreign_key_check");
  while (st.step()) {
    rows.push_back(fmt::format("{} rowid={} -> {}", st.column_text(0),
                               st.is_null(1) ? std::string("?") : st.column_text(1),
                               st.column_text(2)));
  }
  return rows;
}

void Database::backup_to(const std::filesystem::path& destination) {
  sqlite3* dest = nullptr;
  int rc = sqlite3_open_v2(destination.c_str(), &dest, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                           nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = error_text(dest, rc);
    sqlite3_close_v2(dest);
    throw DbError(fmt::format("sqlite backup of {} failed: cannot open {}: {}", path_.string(),
                              destination.string(), message),
                  rc);
  }
  sqlite3_backup* backup = sqlite3_backup_init(dest, "main", handle_, "main");
  if (backup == nullptr) {
    const std::string message = sqlite3_errmsg(dest);
    rc = sqlite3_errcode(dest);
    sqlite3_close_v2(dest);
    throw DbError(fmt::format("sqlite backup of {} to {} failed: {}", path_.string(),
                              destination.string(), message),
                  rc);
  }
  // -1: all pages in one step; the source is read-locked only for the copy.
  rc = sqlite3_backup_step(backup, -1);
  const int finish_rc = sqlite3_backup_finish(backup);
  if (rc == SQLITE_DONE) rc = finish_rc;
  const std::string message = rc == SQLITE_OK ? std::string() : error_text(dest, rc);
  const int close_rc = sqlite3_close_v2(dest);
  if (rc == SQLITE_OK) rc = close_rc;
  if (rc != SQLITE_OK) {
    throw DbError(
        fmt::format("sqlite backup of {} to {} failed: {}", path_.string(), destination.string(),
                    message.empty() ? std::string(sqlite3_errstr(rc)) : message),
        rc);
  }
}

// ---------------------------------------------------------------------------------------------
// Statement

Statement::Statement(Database& db, std::string_view sql) : db_(&db) {
  if (sql.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw DbError(fmt::format("sqlite prepare failed on {}: SQL too long", db.path().string()), 0);
  }
  const char* tail = nullptr;
  const int rc =
      sqlite3_prepare_v3(db.handle(), sql.data(), static_cast<int>(sql.size()), 0, &stmt_, &tail);
  db.check(rc, "prepare", sql);
  if (stmt_ == nullptr) {
    throw DbError(fmt::format("sqlite prepare failed on {}: empty statement [SQL: {}]",
                              db.path().string(), sql_excerpt(sql)),
                  0);
  }
  // One statement per Statement: trailing SQL would be silently ignored otherwise.
  const std::string_view rest(tail, static_cast<std::size_t>(sql.data() + sql.size() - tail));
  if (rest.find_first_not_of(" \t\r\n;") != std::string_view::npos) {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    throw DbError(fmt::format("sqlite prepare failed on {}: more than one statement [SQL: {}]",
                              db.path().string(), sql_excerpt(sql)),
                  0);
  }
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)) {}

Statement::~Statement() {
  if (stmt_ != nullptr) sqlite3_finalize(stmt_);
}

std::string_view Statement::sql() const {
  const char* text = sqlite3_sql(stmt_);
  return text != nullptr ? std::string_view(text) : std::string_view();
}

void Statement::check_bind(int rc, int index) const {
  if (rc == SQLITE_OK) return;
  db_->check(rc, fmt::format("bind of parameter {}", index), sql());
}

Statement& Statement::bind_int(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind_double(int index, double value) {
  if (std::isnan(value)) return bind_null(index);
  check_bind(sqlite3_bind_double(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind_text(int index, std::string_view value) {
  check_bind(
      sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
      index);
  return *this;
}

Statement& Statement::bind_blob(int index, std::span<const std::uint8_t> value) {
  // A zero-length blob must stay a blob, not NULL: zeroblob(0) does that.
  const int rc = value.empty() ? sqlite3_bind_zeroblob(stmt_, index, 0)
                               : sqlite3_bind_blob64(stmt_, index, value.data(), value.size(),
                                                     SQLITE_TRANSIENT);
  check_bind(rc, index);
  return *this;
}

Statement& Statement::bind_null(int index) {
  check_bind(sqlite3_bind_null(stmt_, index), index);
  return *this;
}

Statement& Statement::bind_optional_int(int index, const std::optional<std::int64_t>& value) {
  return value ? bind_int(index, *value) : bind_null(index);
}

Statement& Statement::bind_optional_double(int index, const std::optional<double>& value) {
  return value ? bind_double(index, *value) : bind_null(index);
}

Statement& Statement::bind_text_or_null(int index, std::string_view value) {
  return value.empty() ? bind_null(index) : bind_text(index, value);
}

int Statement::parameter_index(std::string_view name) const {
  const std::string key(name);
  const int index = sqlite3_bind_parameter_index(stmt_, key.c_str());
  if (index == 0) {
    throw DbError(fmt::format("sqlite bind failed on {}: no parameter named '{}' [SQL: {}]",
                              db_->path().string(), name, sql_excerpt(sql())),
                  0);
  }
  return index;
}

Statement& Statement::bind_int(std::string_view name, std::int64_t value) {
  return bind_int(parameter_index(name), value);
}
Statement& Statement::bind_double(std::string_view name, double value) {
  return bind_double(parameter_index(name), value);
}
Statement& Statement::bind_text(std::string_view name, std::string_view value) {
  return bind_text(parameter_index(name), value);
}
Statement& Statement::bind_blob(std::string_view name, std::span<const std::uint8_t> value) {
  return bind_blob(parameter_index(name), value);
}
Statement& Statement::bind_null(std::string_view name) {
  return bind_null(parameter_index(name));
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_->check(rc, "step", sql());
  return false;
}

void Statement::run() {
  if (step()) {
    throw DbError(fmt::format("sqlite run failed on {}: the statement returned rows [SQL: {}]",
                              db_->path().string(), sql_excerpt(sql())),
                  0);
  }
}

void Statement::reset() {
  // The error of a failed step was already thrown by step(); reset() repeats it, so ignore it.
  sqlite3_reset(stmt_);
}

void Statement::clear_bindings() {
  sqlite3_clear_bindings(stmt_);
}

int Statement::column_count() const noexcept {
  return sqlite3_column_count(stmt_);
}

void Statement::check_column(int column) const {
  if (column < 0 || column >= sqlite3_data_count(stmt_)) {
    throw DbError(
        fmt::format("sqlite column read failed on {}: column {} out of range (no row or "
                    "{} columns) [SQL: {}]",
                    db_->path().string(), column, sqlite3_data_count(stmt_), sql_excerpt(sql())),
        0);
  }
}

bool Statement::is_null(int column) const {
  check_column(column);
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

std::int64_t Statement::column_int(int column) const {
  check_column(column);
  const int type = sqlite3_column_type(stmt_, column);
  if (type != SQLITE_INTEGER) {
    throw DbError(fmt::format("sqlite column read failed on {}: column {} ('{}') is not an integer "
                              "[SQL: {}]",
                              db_->path().string(), column, sqlite3_column_name(stmt_, column),
                              sql_excerpt(sql())),
                  0);
  }
  return sqlite3_column_int64(stmt_, column);
}

double Statement::column_double(int column) const {
  check_column(column);
  const int type = sqlite3_column_type(stmt_, column);
  if (type == SQLITE_NULL) return std::numeric_limits<double>::quiet_NaN();
  if (type != SQLITE_FLOAT && type != SQLITE_INTEGER) {
    throw DbError(fmt::format("sqlite column read failed on {}: column {} ('{}') is not a number "
                              "[SQL: {}]",
                              db_->path().string(), column, sqlite3_column_name(stmt_, column),
                              sql_excerpt(sql())),
                  0);
  }
  return sqlite3_column_double(stmt_, column);
}

std::string Statement::column_text(int column) const {
  check_column(column);
  const auto* text = sqlite3_column_text(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size));
}

std::span<const std::uint8_t> Statement::column_blob_view(int column) const {
  check_column(column);
  const void* data = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  if (data == nullptr || size <= 0) return {};
  return {static_cast<const std::uint8_t*>(data), static_cast<std::size_t>(size)};
}

std::vector<std::uint8_t> Statement::column_blob(int column) const {
  const auto view = column_blob_view(column);
  return {view.begin(), view.end()};
}

std::optional<std::int64_t> Statement::column_optional_int(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_int(column);
}

std::optional<double> Statement::column_optional_double(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_double(column);
}

std::optional<std::string> Statement::column_optional_text(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_text(column);
}

// ---------------------------------------------------------------------------------------------
// Transaction

Transaction::Transaction(Database& db, TransactionKind kind) : db_(db) {
  if (db.in_transaction()) {
    throw DbError(fmt::format("sqlite begin failed on {}: a transaction is already open "
                              "(transactions do not nest)",
                              db.path().string()),
                  0);
  }
  db.exec(kind == TransactionKind::kImmediate ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED");
}

Transaction::~Transaction() {
  if (done_ || !db_.in_transaction()) return;
  // Destructors must not throw; a failed ROLLBACK leaves SQLite to roll back on close.
  sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  if (done_) {
    throw DbError(fmt::format("sqlite commit failed on {}: transaction already committed",
                              db_.path().string()),
                  0);
  }
  db_.exec("COMMIT");
  done_ = true;
}

}  // namespace imurig::db
