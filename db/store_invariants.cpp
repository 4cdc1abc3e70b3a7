// Store::check_invariants(): what a consistent results database looks like, checked row by row
// (the crash tests run it after every kill; `rig` can run it on a lab database).
#include <fmt/format.h>

#include <cstring>

#include "db/store.hpp"
#include "firmware-protocol/crc32.hpp"

namespace imurig::db {
namespace {

// Each query returns one text column per violation.
struct SqlInvariant {
  const char* sql;
};

constexpr SqlInvariant kSqlInvariants[] = {
    {"SELECT 'run ' || id || ' is ' || status || ' but has no recording' FROM runs "
     "WHERE status IN ('recorded', 'analysed', 'complete') "
     "AND NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = runs.id)"},
    {"SELECT 'run ' || id || ' is ' || status || ' but has a recording' FROM runs "
     "WHERE status IN ('pending', 'running') "
     "AND EXISTS (SELECT 1 FROM recordings WHERE run_id = runs.id)"},
    {"SELECT 'run ' || id || ' is ' || status || ' but has no analysis or noise model' FROM runs "
     "WHERE status IN ('analysed', 'complete') "
     "AND NOT EXISTS (SELECT 1 FROM analyses WHERE run_id = runs.id) "
     "AND NOT EXISTS (SELECT 1 FROM noise_models WHERE source_run_id = runs.id)"},
    {"SELECT 'run ' || id || ' is recorded but has an analysis or noise model' FROM runs "
     "WHERE status = 'recorded' AND (EXISTS (SELECT 1 FROM analyses WHERE run_id = runs.id) "
     "OR EXISTS (SELECT 1 FROM noise_models WHERE source_run_id = runs.id))"},
    {"SELECT 'analysis ' || a.id || ' of run ' || a.run_id || ' has no recording' "
     "FROM analyses AS a WHERE NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = a.run_id)"},
    {"SELECT 'truth ' || t.id || ' of run ' || t.run_id || ' has no recording' "
     "FROM truth AS t WHERE NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = t.run_id)"},
    {"SELECT 'analysis ' || a.id || ' declares ' || a.metric_count || ' metrics but has ' || "
     "(SELECT count(*) FROM metrics WHERE analysis_id = a.id) FROM analyses AS a "
     "WHERE a.metric_count <> (SELECT count(*) FROM metrics WHERE analysis_id = a.id)"},
    {"SELECT 'recording of run ' || run_id || ' has ' || length(bytes) || ' bytes, stored as ' || "
     "size_bytes FROM recordings WHERE bytes IS NOT NULL AND length(bytes) <> size_bytes"},
    // Only the newest attempt of a slot may be anything but failed or interrupted.
    {"SELECT 'run ' || r.id || ' (#' || r.campaign_run_number || ' attempt ' || r.attempt || ') is "
     "' || r.status || ' but a later attempt exists' FROM runs AS r "
     "WHERE r.status NOT IN ('failed', 'interrupted') AND EXISTS (SELECT 1 FROM runs AS l "
     "WHERE l.campaign_id = r.campaign_id AND l.campaign_run_number = r.campaign_run_number "
     "AND l.attempt > r.attempt)"},
    // Status and its event are written in one transaction: the newest status event tells the
    // current status (runs that never left 'pending' have none).
    {"SELECT 'run ' || r.id || ' is ' || r.status || ' but its last status event says ' || "
     "coalesce(json_extract(e.details, '$.to'), 'nothing') FROM runs AS r "
     "LEFT JOIN run_events AS e ON e.id = (SELECT max(id) FROM run_events "
     "  WHERE run_id = r.id AND kind = 'status') "
     "WHERE coalesce(json_extract(e.details, '$.to'), 'pending') IS NOT r.status"},
};

std::uint32_t header_count(std::span<const std::uint8_t> header) {
  std::uint32_t n = 0;
  if (header.size() >= 12) std::memcpy(&n, header.data() + 8, sizeof n);
  return n;
}

}  // namespace

std::vector<std::string> Store::check_invariants() {
  std::vector<std::string> problems;
  for (const SqlInvariant& inv : kSqlInvariants) {
    Statement st(db_, inv.sql);
    while (st.step()) problems.push_back(st.column_text(0));
  }
  for (const std::string& fk : db_.foreign_key_check()) {
    problems.push_back("foreign key broken: " + fk);
  }
  {
    Statement st(db_, "SELECT run_id, crc32, bytes FROM recordings WHERE bytes IS NOT NULL");
    while (st.step()) {
      const auto crc = fw::crc32(st.column_blob_view(2));
      if (crc != static_cast<std::uint32_t>(st.column_int(1))) {
        problems.push_back(fmt::format("recording of run {}: CRC-32 {:08x}, stored {:08x}",
                                       st.column_int(0), crc, st.column_int(1)));
      }
    }
  }
  // The series blobs' sample counts (header bytes 8..11) match their rows.
  {
    Statement st(db_, "SELECT id, sample_count, substr(series, 1, 12) FROM truth");
    while (st.step()) {
      if (header_count(st.column_blob_view(2)) != static_cast<std::uint64_t>(st.column_int(1))) {
        problems.push_back(fmt::format("truth {}: series count differs from sample_count {}",
                                       st.column_int(0), st.column_int(1)));
      }
    }
  }
  {
    Statement st(db_, "SELECT analysis_id, sample_count, substr(series, 1, 12) FROM estimates");
    while (st.step()) {
      if (header_count(st.column_blob_view(2)) != static_cast<std::uint64_t>(st.column_int(1))) {
        problems.push_back(fmt::format("estimates of analysis {}: series count differs from {}",
                                       st.column_int(0), st.column_int(1)));
      }
    }
  }
  return problems;
}

}  // namespace imurig::db
