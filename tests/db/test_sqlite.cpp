// The RAII SQLite layer: pragmas on open, binding and reading every type, bit-exact blobs,
// transactions, and error messages that name the operation and the database.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>

#include "db/sqlite.hpp"
#include "tests/db/db_test_support.hpp"

namespace imurig::db {
namespace {

using test::TempDir;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const DbError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Sqlite, OpenSetsWalForeignKeysAndBusyTimeout) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  EXPECT_EQ(db.journal_mode(), "wal");
  EXPECT_EQ(test::count_rows(db, "PRAGMA foreign_keys"), 1);
  EXPECT_EQ(test::count_rows(db, "PRAGMA busy_timeout"), 5000);
  EXPECT_EQ(test::count_rows(db, "PRAGMA synchronous"), 2);  // FULL
  EXPECT_EQ(db.integrity_check(), std::vector<std::string>{"ok"});
}

TEST(Sqlite, ForeignKeysAreEnforced) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  db.exec("CREATE TABLE p (id INTEGER PRIMARY KEY); CREATE TABLE c (p INTEGER REFERENCES p(id));");
  const std::string msg = error_of([&] { db.exec("INSERT INTO c VALUES (42)"); });
  EXPECT_NE(msg.find("FOREIGN KEY constraint failed"), std::string::npos) << msg;
}

TEST(Sqlite, BindsAndReadsEveryTypeByIndexAndName) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  db.exec("CREATE TABLE t (i INTEGER, d REAL, s TEXT, b BLOB, n ANY) STRICT");
  const std::string text_with_nul("a\0b\xc2\xb5T", 6);  // embedded NUL and UTF-8 "µ"
  const std::vector<std::uint8_t> blob = {0, 1, 2, 255, 0};
  {
    Statement st(db, "INSERT INTO t VALUES (?, ?, ?, ?, ?)");
    st.bind_int(1, std::numeric_limits<std::int64_t>::min()).bind_double(2, -0.0);
    st.bind_text(3, text_with_nul).bind_blob(4, blob).bind_null(5);
    st.run();
    st.reset();
    st.bind_int(1, std::numeric_limits<std::int64_t>::max());
    st.bind_double(2, std::numeric_limits<double>::infinity());
    st.bind_text(3, "").bind_blob(4, std::span<const std::uint8_t>()).bind_int(5, 7);
    st.run();
  }
  {
    Statement st(db, "INSERT INTO t (i, d, s, b, n) VALUES (:i, @d, $s, :b, :n)");
    st.bind_int(":i", 3).bind_double("@d", std::numeric_limits<double>::denorm_min());
    st.bind_text("$s", "named").bind_blob(":b", blob).bind_null(":n");
    st.run();
  }
  Statement q(db, "SELECT i, d, s, b, n FROM t ORDER BY rowid");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), std::numeric_limits<std::int64_t>::min());
  // SQLite keeps integral REALs as integers on disk: −0.0 comes back as +0.0 (documented).
  EXPECT_EQ(q.column_double(1), 0.0);
  EXPECT_EQ(q.column_text(2), text_with_nul);
  EXPECT_EQ(q.column_blob(3), blob);
  EXPECT_TRUE(q.is_null(4));
  EXPECT_FALSE(q.column_optional_int(4).has_value());
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(q.column_double(1), std::numeric_limits<double>::infinity());
  EXPECT_EQ(q.column_text(2), "");
  EXPECT_FALSE(q.is_null(3)) << "an empty blob stays a blob, not NULL";
  EXPECT_TRUE(q.column_blob(3).empty());
  EXPECT_EQ(q.column_optional_int(4), 7);
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 3);
  EXPECT_EQ(q.column_double(1), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(q.column_text(2), "named");
  EXPECT_FALSE(q.step());
}

TEST(Sqlite, NanIsStoredAsNullAndReadAsNan) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  db.exec("CREATE TABLE t (d REAL)");
  Statement st(db, "INSERT INTO t VALUES (?)");
  st.bind_double(1, std::nan(""));
  st.run();
  EXPECT_EQ(test::count_rows(db, "SELECT count(*) FROM t WHERE d IS NULL"), 1);
  Statement q(db, "SELECT d FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_TRUE(std::isnan(q.column_double(0)));
  EXPECT_FALSE(q.column_optional_double(0).has_value());
}

TEST(Sqlite, BlobRoundTripIsBitExact) {
  TempDir dir;
  const auto bytes = test::recording_bytes(1'500'000, 99);
  {
    Database db = Database::open(dir.file("a.db"));
    db.exec("CREATE TABLE t (b BLOB)");
    Statement st(db, "INSERT INTO t VALUES (?)");
    st.bind_blob(1, bytes);
    st.run();
  }
  Database db = Database::open(dir.file("a.db"));
  Statement q(db, "SELECT b, length(b) FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(1), 1'500'000);
  const auto view = q.column_blob_view(0);
  ASSERT_EQ(view.size(), bytes.size());
  EXPECT_EQ(std::memcmp(view.data(), bytes.data(), bytes.size()), 0);
}

TEST(Sqlite, ErrorsNameTheOperationAndTheDatabase) {
  TempDir dir;
  const auto path = dir.file("lab.db");
  Database db = Database::open(path);
  std::string msg = error_of([&] { Statement st(db, "SELECT * FROM runs"); });
  EXPECT_NE(msg.find("sqlite prepare failed on " + path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such table: runs"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[SQL: SELECT * FROM runs]"), std::string::npos) << msg;

  db.exec("CREATE TABLE t (x INTEGER NOT NULL CHECK (x > 0))");
  msg = error_of([&] {
    Statement st(db, "INSERT INTO t VALUES (?)");
    st.bind_int(1, -1);
    st.run();
  });
  EXPECT_NE(msg.find("sqlite step failed on " + path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("CHECK constraint failed"), std::string::npos) << msg;

  msg = error_of([&] {
    Statement st(db, "SELECT x FROM t WHERE x = :x");
    st.bind_int(":y", 1);
  });
  EXPECT_NE(msg.find("no parameter named ':y'"), std::string::npos) << msg;

  msg = error_of([&] { Statement st(db, "SELECT 1; SELECT 2"); });
  EXPECT_NE(msg.find("more than one statement"), std::string::npos) << msg;

  msg = error_of([&] {
    Statement st(db, "SELECT 'text'");
    st.step();
    st.column_int(0);
  });
  EXPECT_NE(msg.find("is not an integer"), std::string::npos) << msg;

  const auto missing = dir.file("no/such/dir/x.db");
  msg = error_of([&] { Database::open(missing); });
  EXPECT_NE(msg.find("sqlite open failed on " + missing.string()), std::string::npos) << msg;
}

TEST(Sqlite, DbErrorCarriesTheExtendedResultCode) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  db.exec("CREATE TABLE t (x INTEGER PRIMARY KEY)");
  db.exec("INSERT INTO t VALUES (1)");
  try {
    db.exec("INSERT INTO t VALUES (1)");
    FAIL() << "duplicate key accepted";
  } catch (const DbError& e) {
    EXPECT_EQ(e.code(), 1555);  // SQLITE_CONSTRAINT_PRIMARYKEY
  }
}

TEST(Sqlite, NotADatabaseFileIsRefusedNamingThePath) {
  TempDir dir;
  const auto path = dir.file("notes.db");
  std::ofstream(path) << "this is a text file, not an SQLite database, and long enough to matter";
  const std::string msg = error_of([&] { Database::open(path); });
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("file is not a database"), std::string::npos) << msg;
}

TEST(Sqlite, TransactionRollsBackUnlessCommitted) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  db.exec("CREATE TABLE t (x INTEGER)");
  {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (1)");
    EXPECT_TRUE(db.in_transaction());
  }
  EXPECT_FALSE(db.in_transaction());
  EXPECT_EQ(test::count_rows(db, "SELECT count(*) FROM t"), 0);
  try {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (2)");
    throw std::runtime_error("stage failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(test::count_rows(db, "SELECT count(*) FROM t"), 0);
  {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (3)");
    tx.commit();
    EXPECT_TRUE(tx.committed());
  }
  EXPECT_EQ(test::count_rows(db, "SELECT count(*) FROM t"), 1);
}

TEST(Sqlite, TransactionsDoNotNest) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  Transaction outer(db);
  const std::string msg = error_of([&] { Transaction inner(db); });
  EXPECT_NE(msg.find("do not nest"), std::string::npos) << msg;
}

TEST(Sqlite, ImmediateTransactionHoldsTheWriteLock) {
  TempDir dir;
  const auto path = dir.file("a.db");
  Database a = Database::open(path);
  a.exec("CREATE TABLE t (x INTEGER)");
  OpenOptions impatient;
  impatient.busy_timeout_ms = 0;
  Database b = Database::open(path, impatient);
  Transaction tx(a);
  const std::string msg = error_of([&] { Transaction other(b); });
  EXPECT_NE(msg.find("database is locked"), std::string::npos) << msg;
  // WAL: a reader is not blocked by the writer.
  EXPECT_EQ(test::count_rows(b, "SELECT count(*) FROM t"), 0);
}

TEST(Sqlite, ReadOnlyConnectionCannotWrite) {
  TempDir dir;
  const auto path = dir.file("a.db");
  {
    Database db = Database::open(path);
    db.exec("CREATE TABLE t (x INTEGER)");
  }
  OpenOptions ro;
  ro.read_only = true;
  Database db = Database::open(path, ro);
  EXPECT_EQ(test::count_rows(db, "SELECT count(*) FROM t"), 0);
  const std::string msg = error_of([&] { db.exec("INSERT INTO t VALUES (1)"); });
  EXPECT_NE(msg.find("readonly"), std::string::npos) << msg;
}

TEST(Sqlite, BackupIsAConsistentCopy) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  db.exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2), (3);");
  db.backup_to(dir.file("copy.db"));
  Database copy = Database::open(dir.file("copy.db"));
  EXPECT_EQ(test::count_rows(copy, "SELECT sum(x) FROM t"), 6);
  EXPECT_EQ(copy.integrity_check(), std::vector<std::string>{"ok"});
}

TEST(Sqlite, MovedDatabaseKeepsWorking) {
  TempDir dir;
  Database a = Database::open(dir.file("a.db"));
  Database b = std::move(a);
  b.exec("CREATE TABLE t (x INTEGER)");
  EXPECT_EQ(test::count_rows(b, "SELECT count(*) FROM t"), 0);
  EXPECT_EQ(a.handle(), nullptr);  // NOLINT(bugprone-use-after-move): moved-from is empty
}

}  // namespace
}  // namespace imurig::db
