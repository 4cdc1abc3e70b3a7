#include "db/migrations.hpp"

#include <fmt/format.h>

#include "db/crash_point.hpp"

namespace imurig::db {
namespace {

void check_known(Database& db, int version) {
  if (version > latest_schema_version()) {
    throw SchemaError(
        fmt::format("database {} has schema version {}, this program knows up to {}; upgrade rig",
                    db.path().string(), version, latest_schema_version()));
  }
  if (version < 0) {
    throw SchemaError(fmt::format("database {} has schema version {}: not an imurig database",
                                  db.path().string(), version));
  }
}

void check_identity(Database& db, int version) {
  const std::int64_t app = db.application_id();
  if (version == 0) {
    Statement st(db, "SELECT count(*) FROM sqlite_schema");
    st.step();
    if (st.column_int(0) != 0 || app != 0) {
      throw SchemaError(fmt::format(
          "database {} is not an imurig database: it has tables but no imurig schema version",
          db.path().string()));
    }
  } else if (app != kApplicationId) {
    throw SchemaError(
        fmt::format("database {} is not an imurig database (application_id {:#x}, expected {:#x})",
                    db.path().string(), app, kApplicationId));
  }
}

// One migration step in its own transaction. The version is re-read under the write lock, so
// two processes opening an old database at once apply each step exactly once.
void apply_step(Database& db, const Migration& m) {
  Transaction tx(db);
  const int current = db.user_version();
  if (current >= m.version) return;  // another connection got here first
  if (current != m.version - 1) {
    throw SchemaError(fmt::format("database {} is at schema version {}, cannot apply migration {}",
                                  db.path().string(), current, m.version));
  }
  try {
    db.exec(m.sql);
  } catch (const DbError& e) {
    throw DbError(fmt::format("migration {} ({}) failed: {}", m.version, m.name, e.what()),
                  e.code());
  }
  db.exec(fmt::format("PRAGMA user_version = {}", m.version));
  crash_point("db.migrate.before_commit");
  tx.commit();
  crash_point("db.migrate.after_commit");
}

}  // namespace

int latest_schema_version() {
  return migrations().back().version;
}

std::filesystem::path backup_path(const std::filesystem::path& db_path, int version) {
  return std::filesystem::path(fmt::format("{}.v{}.bak", db_path.string(), version));
}

void apply_migrations(Database& db, int version) {
  const int current = db.user_version();
  check_known(db, current);
  check_identity(db, current);
  if (version > latest_schema_version() || version < 0) {
    throw SchemaError(fmt::format("no schema version {} (this program knows 0..{})", version,
                                  latest_schema_version()));
  }
  if (current > version) {
    throw SchemaError(fmt::format("database {} is at schema version {}, newer than {}",
                                  db.path().string(), current, version));
  }
  for (const Migration& m : migrations()) {
    if (m.version > current && m.version <= version) apply_step(db, m);
  }
}

MigrationReport migrate(Database& db) {
  MigrationReport report;
  report.from_version = db.user_version();
  report.to_version = report.from_version;
  check_known(db, report.from_version);
  check_identity(db, report.from_version);
  if (report.from_version == latest_schema_version()) return report;
  if (report.from_version > 0) {
    const auto destination = backup_path(db.path(), report.from_version);
    db.backup_to(destination);
    report.backup = destination;
    crash_point("db.migrate.after_backup");
  }
  apply_migrations(db, latest_schema_version());
  report.to_version = db.user_version();
  return report;
}

}  // namespace imurig::db
