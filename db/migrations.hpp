// Versioned schema: PRAGMA user_version is the schema version; migration k (db/migrations/
// 000k_*.sql, embedded into the program by db/migrations_sql.cpp) takes a database from version
// k−1 to k inside one transaction, so a crash mid-migration leaves version k−1 intact.
//
// Opening rules (migrate()):
// - version 0 with no tables (a new or empty file): every migration is applied;
// - 0 < version < latest: the file is first copied to "<path>.v<version>.bak" with the online
//   backup API, then migrated in place;
// - version == latest: nothing to do;
// - version > latest: refused, "database <path> has schema version 5, this program knows up to
//   3; upgrade rig", and the file is not touched;
// - a file with tables but no imurig schema, or another program's application_id: refused.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string_view>

#include "db/sqlite.hpp"

namespace imurig::db {

struct Migration {
  int version;            // the user_version after this migration
  std::string_view name;  // the .sql file it was embedded from
  std::string_view sql;
};

/// All migrations, version 1, 2, ... in order (generated into db/migrations_sql.cpp).
std::span<const Migration> migrations();

/// The newest schema version this program knows.
int latest_schema_version();

/// 'IMRG', PRAGMA application_id of an imurig database (set by migration 1).
inline constexpr std::int64_t kApplicationId = 0x494D5247;

/// The database is of a newer schema, or is not an imurig database: it must not be written.
class SchemaError : public DbError {
 public:
  explicit SchemaError(const std::string& message) : DbError(message, 0) {}
};

struct MigrationReport {
  int from_version = 0;
  int to_version = 0;
  std::optional<std::filesystem::path> backup;  // set when an older database was copied first
};

/// Brings `db` to latest_schema_version() following the rules above.
MigrationReport migrate(Database& db);

/// Applies migrations up to and including `version` (no backup), e.g. to build a database of an
/// older schema in tests. Throws SchemaError when the database is already newer than `version`.
void apply_migrations(Database& db, int version);

/// "<db_path>.v<version>.bak".
std::filesystem::path backup_path(const std::filesystem::path& db_path, int version);

}  // namespace imurig::db
