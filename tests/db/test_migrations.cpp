// Versioned migrations: from an empty file, from every older schema version (with its backup),
// refusal of a newer or foreign database, atomic steps under a kill, the embedded SQL equal to
// db/migrations/*.sql, and query plans that use the indexes.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "db/crash_point.hpp"
#include "db/migrations.hpp"
#include "db/store.hpp"
#include "tests/db/db_test_support.hpp"

namespace imurig::db {
namespace {

using test::count_rows;
using test::TempDir;

std::vector<std::string> schema_objects(Database& db, const std::string& type) {
  Statement st(db,
               "SELECT name FROM sqlite_schema WHERE type = ? AND name NOT LIKE 'sqlite_%' "
               "ORDER BY name");
  st.bind_text(1, type);
  std::vector<std::string> names;
  while (st.step()) names.push_back(st.column_text(0));
  return names;
}

// Rows an older program would have written at schema version `version` (plain SQL: today's
// Store always works at the latest version).
void write_old_rows(Database& db, int version) {
  db.exec(
      "INSERT INTO campaigns (id, uuid, name, rig_kind, sequence_text, sequence_sha256, "
      "program_version, created_at) VALUES (1, '11111111-1111-4111-8111-111111111111', 'old', "
      "'simulation', 'seq', '" +
      std::string(64, 'a') +
      "', 'imurig 0.0.9', '2024-01-01T00:00:00.000Z');"
      "INSERT INTO runs (id, uuid, run_number, campaign_id, campaign_run_number, name, kind, "
      "rate_dps, created_at) VALUES (1, '22222222-2222-4222-8222-222222222222', 1, 1, 1, "
      "'rate-90', 'rotation', 90, '2024-01-01T00:00:00.000Z');"
      "UPDATE runs SET status = 'running', started_at = '2024-01-01T00:00:01.000Z';"
      "INSERT INTO recordings (run_id, format_version, source, size_bytes, crc32, stored_at, "
      "bytes) VALUES (1, 1, 'download', 3, 1438416925, '2024-01-01T00:10:00.000Z', x'010203');"
      "UPDATE runs SET status = 'recorded';"
      "INSERT INTO run_events (campaign_id, run_id, wall_time, kind, details) VALUES "
      "(1, 1, '2024-01-01T00:00:01.000Z', 'status', '{\"to\":\"running\"}'),"
      "(1, 1, '2024-01-01T00:10:00.000Z', 'status', '{\"to\":\"recorded\"}');");
  if (version >= 2) {
    db.exec(
        "INSERT INTO analyses (id, run_id, estimator, init_mode, params_fingerprint, "
        "program_version, metric_count, created_at) VALUES (1, 1, 'eskf', 'paper', 'k=1', "
        "'imurig 0.0.9', 1, '2024-01-01T00:11:00.000Z');"
        "INSERT INTO metrics (analysis_id, name, value, unit) VALUES (1, 'q_rmse_w', 0.125, '1');"
        "UPDATE runs SET status = 'analysed';"
        "INSERT INTO run_events (campaign_id, run_id, wall_time, kind, details) VALUES "
        "(1, 1, '2024-01-01T00:11:00.000Z', 'status', '{\"to\":\"analysed\"}');");
  }
}

TEST(Migrations, EmbeddedSqlEqualsTheSqlFiles) {
  const std::filesystem::path dir =
      std::filesystem::path(IMURIG_TEST_DATA_DIR) / ".." / ".." / "db" / "migrations";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".sql") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), migrations().size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::ifstream in(files[i], std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(migrations()[i].version, static_cast<int>(i) + 1);
    EXPECT_EQ(migrations()[i].name, files[i].filename().string());
    EXPECT_EQ(migrations()[i].sql, text.str())
        << files[i] << " differs from db/migrations_sql.cpp: regenerate it (db/README.md)";
  }
}

TEST(Migrations, FromAnEmptyFile) {
  TempDir dir;
  for (const bool zero_byte_file : {false, true}) {
    const auto path = dir.file(zero_byte_file ? "empty.db" : "new.db");
    if (zero_byte_file) std::ofstream(path).close();
    Store s(path, test::test_options());
    EXPECT_EQ(s.migration().from_version, 0);
    EXPECT_EQ(s.migration().to_version, latest_schema_version());
    EXPECT_FALSE(s.migration().backup);
    EXPECT_EQ(s.database().user_version(), latest_schema_version());
    EXPECT_EQ(s.database().application_id(), kApplicationId);
    EXPECT_EQ(schema_objects(s.database(), "table"),
              (std::vector<std::string>{"analyses", "analysis_headlines", "calibration_kinds",
                                        "calibrations", "campaigns", "estimates", "metrics",
                                        "noise_models", "recordings", "rig_logs", "run_events",
                                        "runs", "status_transitions", "truth"}));
    EXPECT_EQ(schema_objects(s.database(), "view"),
              (std::vector<std::string>{"v_campaign_summary", "v_events", "v_failed_runs",
                                        "v_latest_analyses", "v_metrics_by_run_estimator",
                                        "v_noise_models", "v_run_summary", "v_table5"}));
    EXPECT_FALSE(std::filesystem::exists(backup_path(path, 0)));
    test::expect_consistent(path);
  }
}

TEST(Migrations, FromEachOlderVersionWithABackup) {
  ASSERT_GE(latest_schema_version(), 3);
  for (int old = 1; old < latest_schema_version(); ++old) {
    SCOPED_TRACE("from version " + std::to_string(old));
    TempDir dir;
    const auto path = dir.file("lab.db");
    {
      Database db = Database::open(path);
      apply_migrations(db, old);
      EXPECT_EQ(db.user_version(), old);
      write_old_rows(db, old);
    }
    {
      Store s(path, test::test_options());
      EXPECT_EQ(s.migration().from_version, old);
      EXPECT_EQ(s.migration().to_version, latest_schema_version());
      ASSERT_TRUE(s.migration().backup);
      EXPECT_EQ(*s.migration().backup, dir.file("lab.db.v" + std::to_string(old) + ".bak"));
      // The old data is all there and reachable through the new layers.
      const auto run = s.run(1);
      ASSERT_TRUE(run);
      EXPECT_EQ(run->status, old >= 2 ? RunStatus::kAnalysed : RunStatus::kRecorded);
      EXPECT_EQ(s.load_recording(1)->bytes, (std::vector<std::uint8_t>{1, 2, 3}));
      EXPECT_EQ(count_rows(s.database(), "SELECT count(*) FROM v_run_summary"), 1);
      // The migrated database takes the next stages.
      if (old < 2) s.store_analysis(1, test::sample_analysis("eskf", "paper", 3));
      s.mark_run_complete(1);
      EXPECT_EQ(count_rows(s.database(), "SELECT count(*) FROM v_table5"), 1);
    }
    test::expect_consistent(path);
    // The backup is the old database, unchanged and sound.
    Database backup = Database::open(backup_path(path, old));
    EXPECT_EQ(backup.user_version(), old);
    EXPECT_EQ(backup.integrity_check(), std::vector<std::string>{"ok"});
    EXPECT_EQ(count_rows(backup, "SELECT count(*) FROM runs WHERE status <> 'complete'"), 1);
  }
}

TEST(Migrations, ANewerDatabaseIsRefusedAndLeftAlone) {
  TempDir dir;
  const auto path = dir.file("future.db");
  const int newer = latest_schema_version() + 2;
  {
    Store s(path, test::test_options());
    s.database().exec("PRAGMA user_version = " + std::to_string(newer));
  }
  try {
    Store s(path, test::test_options());
    FAIL() << "a newer database was opened";
  } catch (const SchemaError& e) {
    EXPECT_EQ(std::string(e.what()), "database " + path.string() + " has schema version " +
                                         std::to_string(newer) + ", this program knows up to " +
                                         std::to_string(latest_schema_version()) + "; upgrade rig");
  }
  Database db = Database::open(path);
  EXPECT_EQ(db.user_version(), newer);
  EXPECT_FALSE(std::filesystem::exists(backup_path(path, newer)));
  EXPECT_EQ(db.integrity_check(), std::vector<std::string>{"ok"});
}

TEST(Migrations, AForeignDatabaseIsRefused) {
  TempDir dir;
  const auto tables = dir.file("other.db");
  {
    Database db = Database::open(tables);
    db.exec("CREATE TABLE accounts (id INTEGER)");
  }
  try {
    Store s(tables, test::test_options());
    FAIL();
  } catch (const SchemaError& e) {
    EXPECT_NE(std::string(e.what()).find("is not an imurig database"), std::string::npos);
  }
  const auto app = dir.file("app.db");
  {
    Database db = Database::open(app);
    db.exec("PRAGMA application_id = 42; PRAGMA user_version = 1; CREATE TABLE x (y INTEGER)");
  }
  try {
    Store s(app, test::test_options());
    FAIL();
  } catch (const SchemaError& e) {
    EXPECT_NE(std::string(e.what()).find("application_id 0x2a"), std::string::npos) << e.what();
  }
  Database db = Database::open(tables);
  EXPECT_EQ(count_rows(db, "SELECT count(*) FROM sqlite_schema"), 1);
}

TEST(Migrations, ApplyMigrationsBuildsExactlyTheRequestedVersion) {
  TempDir dir;
  Database db = Database::open(dir.file("a.db"));
  apply_migrations(db, 1);
  EXPECT_EQ(db.user_version(), 1);
  EXPECT_EQ(schema_objects(db, "view"), std::vector<std::string>{});
  EXPECT_EQ(count_rows(db, "SELECT count(*) FROM sqlite_schema WHERE name = 'analyses'"), 0);
  apply_migrations(db, 2);
  EXPECT_EQ(count_rows(db, "SELECT count(*) FROM sqlite_schema WHERE name = 'analyses'"), 1);
  EXPECT_THROW(apply_migrations(db, 1), SchemaError);
  EXPECT_THROW(apply_migrations(db, latest_schema_version() + 1), SchemaError);
}

int run_in_child(const std::string& crash_at, const std::filesystem::path& path) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv(kCrashAtVariable, crash_at.c_str(), 1);
    try {
      Store s(path, test::test_options());
    } catch (...) {
      _exit(3);
    }
    _exit(0);
  }
  int wstatus = 0;
  waitpid(pid, &wstatus, 0);
  return wstatus;
}

TEST(Migrations, AKillDuringAMigrationKeepsTheLastCompleteVersion) {
  struct Case {
    int start;  // version of the file before the killed open
    std::string crash_at;
    int expected;  // version found after the kill
    bool backup;
  };
  const Case cases[] = {
      {0, "db.migrate.before_commit", 0, false},    // inside step 1
      {0, "db.migrate.after_commit", 1, false},     // step 1 committed
      {0, "db.migrate.before_commit:2", 1, false},  // inside step 2
      {0, "db.migrate.before_commit:3", 2, false},  // inside step 3
      {1, "db.migrate.after_backup", 1, true},      // backup written, nothing migrated
      {1, "db.migrate.before_commit", 1, true},     // inside step 2
      {2, "db.migrate.after_commit", 3, true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.crash_at + " from version " + std::to_string(c.start));
    TempDir dir;
    const auto path = dir.file("rig.db");
    if (c.start > 0) {
      Database db = Database::open(path);
      apply_migrations(db, c.start);
      write_old_rows(db, c.start);
    }
    const int wstatus = run_in_child(c.crash_at, path);
    ASSERT_TRUE(WIFSIGNALED(wstatus) && WTERMSIG(wstatus) == SIGKILL);
    {
      Database db = Database::open(path);
      EXPECT_EQ(db.user_version(), c.expected);
      EXPECT_EQ(db.integrity_check(), std::vector<std::string>{"ok"});
      EXPECT_TRUE(db.foreign_key_check().empty());
      if (c.expected >= 1) {
        EXPECT_EQ(db.application_id(), kApplicationId);
      }
    }
    EXPECT_EQ(std::filesystem::exists(backup_path(path, c.start)), c.backup);
    // The next open finishes the job.
    {
      Store s(path, test::test_options());
      EXPECT_EQ(s.database().user_version(), latest_schema_version());
      if (c.start > 0) {
        EXPECT_TRUE(s.run(1).has_value());
      }
    }
    test::expect_consistent(path);
  }
}

// Schema 5: analysis_headlines is backfilled from the metrics of an older file and kept equal to
// the metrics of every analysis stored afterwards (the trigger), NULL where a metric is absent.
TEST(Migrations, HeadlinesFollowTheMetrics) {
  TempDir dir;
  const auto path = dir.file("rig.db");
  {
    Database db = Database::open(path);
    apply_migrations(db, 4);
    write_old_rows(db, 4);
  }
  Store s(path, test::test_options());
  {
    Statement st(s.database(),
                 "SELECT q_rmse_w, q_rmse_x, total_error_rmse_deg FROM analysis_headlines "
                 "WHERE analysis_id = 1");
    ASSERT_TRUE(st.step());
    EXPECT_EQ(st.column_double(0), 0.125);
    EXPECT_TRUE(st.is_null(1));
    EXPECT_TRUE(st.is_null(2));
  }
  NewAnalysis a = test::sample_analysis("pcf", "aligned", 0);
  a.metrics = {{"q_rmse_z", 0.5, "1"},
               {"total_error_rmse_deg", 2.25, "deg"},
               {"settling_time_s", 3.5, "s"},
               {"yaw_error_rmse_deg", 9.0, "deg"}};
  const AnalysisId id = s.store_analysis(1, a);
  Statement st(s.database(),
               "SELECT q_rmse_w, q_rmse_z, total_error_rmse_deg, settling_time_s, "
               "heading_error_motion_rmse_deg FROM analysis_headlines WHERE analysis_id = ?");
  st.bind_int(1, id);
  ASSERT_TRUE(st.step());
  EXPECT_TRUE(st.is_null(0));
  EXPECT_EQ(st.column_double(1), 0.5);
  EXPECT_EQ(st.column_double(2), 2.25);
  EXPECT_EQ(st.column_double(3), 3.5);
  EXPECT_TRUE(st.is_null(4));
  test::expect_consistent(path);
}

std::string query_plan(Database& db, const std::string& sql) {
  Statement st(db, "EXPLAIN QUERY PLAN " + sql);
  std::string plan;
  while (st.step()) plan += st.column_text(3) + "\n";
  return plan;
}

// The common questions are answered through indexes, never by walking a big table: checked on
// the plans SQLite chooses for a fresh database (with the schema's fixed statistics).
TEST(Migrations, CommonQueriesUseIndexes) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  Database& db = s.database();
  struct Query {
    std::string sql;
    std::string must_contain;
  };
  const Query queries[] = {
      {"SELECT * FROM runs WHERE rate_dps = 90", "USING INDEX runs_by_rate"},
      {"SELECT * FROM runs WHERE campaign_id = 3 ORDER BY campaign_run_number, attempt",
       "USING INDEX sqlite_autoindex_runs_3"},
      {"SELECT * FROM runs WHERE module_serial = 'M-1'", "USING INDEX runs_by_module"},
      {"SELECT * FROM runs WHERE status = 'failed'", "USING INDEX runs_by_status"},
      {"SELECT * FROM analyses WHERE estimator = 'eskf'", "USING INDEX analyses_by_estimator"},
      {"SELECT value FROM metrics WHERE analysis_id = 5 AND name = 'q_rmse_w'",
       "USING PRIMARY KEY"},
      {"SELECT analysis_id FROM metrics WHERE name = 'total_error_rmse_deg' AND value > 5",
       "USING COVERING INDEX metrics_by_name"},
      {"SELECT value FROM v_metrics_by_run_estimator WHERE rate_dps = 90 AND estimator = 'eskf' "
       "AND metric = 'total_error_rmse_deg'",
       "SEARCH r USING INDEX runs_by_rate"},
      {"SELECT * FROM v_table5 WHERE campaign_id = 3", "SEARCH r USING INDEX runs_by_status"},
      {"SELECT * FROM v_table5 WHERE rate_dps = 270 AND estimator = 'dcf'",
       "SEARCH r USING INDEX runs_by_rate"},
      {"SELECT * FROM v_run_summary WHERE module_serial = 'M-1'", "USING INDEX runs_by_module"},
      {"SELECT * FROM v_failed_runs", "USING INDEX runs_by_status"},
  };
  for (const Query& q : queries) {
    const std::string plan = query_plan(db, q.sql);
    EXPECT_NE(plan.find(q.must_contain), std::string::npos) << q.sql << "\n" << plan;
    for (const char* big :
         {"SCAN runs", "SCAN r\n", "SCAN analyses", "SCAN a\n", "SCAN metrics", "SCAN m\n"}) {
      EXPECT_EQ(plan.find(big), std::string::npos) << q.sql << "\n" << plan;
    }
  }
}

}  // namespace
}  // namespace imurig::db
