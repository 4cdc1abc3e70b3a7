// The store's readers and the row → record helpers they share with the writers.
#include <fmt/format.h>

#include <bit>
#include <cctype>

#include "db/series_codec.hpp"
#include "db/store.hpp"
#include "db/store_rows.hpp"
#include "firmware-protocol/crc32.hpp"

namespace imurig::db {

namespace detail {

std::int64_t seed_to_sql(std::uint64_t seed) {
  return std::bit_cast<std::int64_t>(seed);
}

std::optional<std::uint64_t> seed_from_sql(const std::optional<std::int64_t>& value) {
  if (!value) return std::nullopt;
  return std::bit_cast<std::uint64_t>(*value);
}

std::string json_text(const nlohmann::json& value) {
  // Invalid UTF-8 from a device string is replaced (U+FFFD) rather than failing the stage.
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json parse_json_column(const Statement& st, int column) {
  if (st.is_null(column)) return nullptr;
  return nlohmann::json::parse(st.column_text(column));
}

CampaignRecord read_campaign(const Statement& st) {
  CampaignRecord c;
  c.id = st.column_int(0);
  c.uuid = st.column_text(1);
  c.name = st.column_text(2);
  c.operator_name = st.column_text(3);
  c.notes = st.column_text(4);
  c.rig_kind = parse_rig_kind(st.column_text(5));
  c.sequence_path = st.column_text(6);
  c.sequence_text = st.column_text(7);
  c.sequence_sha256 = st.column_text(8);
  c.failure_policy = parse_json_column(st, 9);
  c.rig_config = parse_json_column(st, 10);
  c.seed = seed_from_sql(st.column_optional_int(11));
  c.program_version = st.column_text(12);
  c.status = parse_campaign_status(st.column_text(13));
  c.status_reason = st.column_text(14);
  c.created_at = st.column_text(15);
  c.ended_at = st.column_optional_text(16);
  return c;
}

RunRecord read_run(const Statement& st) {
  RunRecord r;
  r.id = st.column_int(0);
  r.uuid = st.column_text(1);
  r.run_number = st.column_int(2);
  r.campaign_id = st.column_int(3);
  r.campaign_run_number = st.column_int(4);
  r.attempt = st.column_int(5);
  r.name = st.column_text(6);
  r.kind = parse_run_kind(st.column_text(7));
  r.rate_dps = st.column_double(8);
  r.revolutions = st.column_optional_double(9);
  r.record_s = st.column_double(10);
  r.plan = parse_json_column(st, 11);
  r.seed = seed_from_sql(st.column_optional_int(12));
  r.status = parse_run_status(st.column_text(13));
  r.exit_reason = st.column_text(14);
  r.devices.turntable_id = st.column_optional_text(15).value_or("");
  r.devices.turntable_firmware = st.column_optional_text(16).value_or("");
  r.devices.module_serial = st.column_optional_text(17).value_or("");
  r.devices.module_firmware = st.column_optional_text(18).value_or("");
  r.devices.sensor_firmware = st.column_optional_text(19).value_or("");
  r.devices.details = parse_json_column(st, 20);
  r.created_at = st.column_text(21);
  r.started_at = st.column_optional_text(22);
  r.ended_at = st.column_optional_text(23);
  return r;
}

}  // namespace detail

using detail::parse_json_column;

std::optional<CampaignRecord> Store::campaign(CampaignId id) {
  Statement st(db_, fmt::format("SELECT {} FROM campaigns WHERE id = ?", detail::kCampaignColumns));
  st.bind_int(1, id);
  if (!st.step()) return std::nullopt;
  return detail::read_campaign(st);
}

std::optional<CampaignRecord> Store::campaign_by_uuid_prefix(std::string_view prefix) {
  if (prefix.size() < 4) {
    throw StoreError(fmt::format("uuid prefix '{}' is too short (at least 4 characters)", prefix));
  }
  // A range on the UNIQUE index instead of LIKE, so '%' and '_' in the prefix are literal.
  Statement st(db_, fmt::format("SELECT {} FROM campaigns WHERE uuid >= ? AND uuid < ? ORDER BY "
                                "uuid LIMIT 2",
                                detail::kCampaignColumns));
  std::string lower(prefix);
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const std::string upper = lower + '\x7f';
  st.bind_text(1, lower).bind_text(2, upper);
  if (!st.step()) return std::nullopt;
  CampaignRecord first = detail::read_campaign(st);
  if (st.step()) {
    throw StoreError(fmt::format("uuid prefix '{}' matches several campaigns ({}, {})", prefix,
                                 first.uuid, detail::read_campaign(st).uuid));
  }
  return first;
}

std::vector<CampaignRecord> Store::campaigns() {
  Statement st(db_,
               fmt::format("SELECT {} FROM campaigns ORDER BY id DESC", detail::kCampaignColumns));
  std::vector<CampaignRecord> out;
  while (st.step()) out.push_back(detail::read_campaign(st));
  return out;
}

std::optional<RunRecord> Store::run(RunId id) {
  Statement st(db_, fmt::format("SELECT {} FROM runs WHERE id = ?", detail::kRunColumns));
  st.bind_int(1, id);
  if (!st.step()) return std::nullopt;
  return detail::read_run(st);
}

std::vector<RunRecord> Store::runs_of_campaign(CampaignId campaign) {
  Statement st(db_, fmt::format("SELECT {} FROM runs WHERE campaign_id = ? ORDER BY "
                                "campaign_run_number, attempt",
                                detail::kRunColumns));
  st.bind_int(1, campaign);
  std::vector<RunRecord> out;
  while (st.step()) out.push_back(detail::read_run(st));
  return out;
}

std::optional<RunRecord> Store::first_incomplete_run(CampaignId campaign) {
  // A slot is done only when one of its attempts is complete (or it was given up: skipped);
  // running, recorded and analysed attempts are half-finished and never count.
  Statement st(db_, fmt::format("SELECT {} FROM runs AS r WHERE campaign_id = :c "
                                "AND NOT EXISTS (SELECT 1 FROM runs AS d WHERE d.campaign_id = :c "
                                "  AND d.campaign_run_number = r.campaign_run_number "
                                "  AND d.status IN ('complete', 'skipped')) "
                                "ORDER BY campaign_run_number, attempt DESC LIMIT 1",
                                detail::kRunColumns));
  st.bind_int(":c", campaign);
  if (!st.step()) return std::nullopt;
  return detail::read_run(st);
}

std::optional<RecordingRecord> Store::load_recording(RunId run) {
  Statement st(db_,
               "SELECT run_id, format_version, source, file_name, size_bytes, crc32, "
               "decode_summary, stored_at, pruned_at IS NOT NULL, bytes FROM recordings "
               "WHERE run_id = ?");
  st.bind_int(1, run);
  if (!st.step()) return std::nullopt;
  RecordingRecord r;
  r.run_id = st.column_int(0);
  r.format_version = static_cast<int>(st.column_int(1));
  r.source = parse_recording_source(st.column_text(2));
  r.file_name = st.column_text(3);
  r.size_bytes = st.column_int(4);
  r.crc32 = static_cast<std::uint32_t>(st.column_int(5));
  r.decode_summary = parse_json_column(st, 6);
  r.stored_at = st.column_text(7);
  r.pruned = st.column_int(8) != 0;
  if (!r.pruned) {
    r.bytes = st.column_blob(9);
    const std::uint32_t crc = fw::crc32(r.bytes);
    if (crc != r.crc32 || static_cast<std::int64_t>(r.bytes.size()) != r.size_bytes) {
      throw StoreError(
          fmt::format("recording of run {} in {} is corrupt: {} bytes with CRC-32 "
                      "{:08x}, stored as {} bytes with {:08x}",
                      run, db_.path().string(), r.bytes.size(), crc, r.size_bytes, r.crc32));
    }
  }
  return r;
}

std::optional<RigLogRecord> Store::load_rig_log(RunId run) {
  Statement st(db_, "SELECT run_id, format, crc32, bytes FROM rig_logs WHERE run_id = ?");
  st.bind_int(1, run);
  if (!st.step()) return std::nullopt;
  RigLogRecord r;
  r.run_id = st.column_int(0);
  r.format = st.column_text(1);
  const auto stored_crc = static_cast<std::uint32_t>(st.column_int(2));
  r.bytes = st.column_blob(3);
  if (fw::crc32(r.bytes) != stored_crc) {
    throw StoreError(fmt::format("rig log of run {} in {} is corrupt (CRC-32 mismatch)", run,
                                 db_.path().string()));
  }
  return r;
}

std::optional<TruthRecord> Store::load_truth(RunId run) {
  Statement st(db_,
               "SELECT id, run_id, method, flags, sample_count, t_first_ns, t_last_ns, "
               "max_rate_dps, motion_samples, has_gyro_bias, max_deviation_deg, summary, "
               "program_version, stored_at, series FROM truth WHERE run_id = ? "
               "ORDER BY id DESC LIMIT 1");
  st.bind_int(1, run);
  if (!st.step()) return std::nullopt;
  TruthRecord t;
  t.id = st.column_int(0);
  t.run_id = st.column_int(1);
  t.method = st.column_text(2);
  t.flags = parse_json_column(st, 3).get<std::vector<std::string>>();
  t.sample_count = st.column_int(4);
  t.t_first_ns = st.column_optional_int(5);
  t.t_last_ns = st.column_optional_int(6);
  t.max_rate_dps = st.column_double(7);
  t.motion_samples = st.column_int(8);
  t.has_gyro_bias = st.column_int(9) != 0;
  t.max_deviation_deg = st.column_optional_double(10);
  t.summary = parse_json_column(st, 11);
  t.program_version = st.column_text(12);
  t.stored_at = st.column_text(13);
  t.series = decode_truth_series(st.column_blob_view(14));
  return t;
}

std::vector<AnalysisRecord> Store::load_analyses(RunId run) {
  Statement st(db_,
               "SELECT id, run_id, truth_id, estimator, init_mode, params, params_fingerprint, "
               "options, diagnostics, program_version, created_at, "
               "EXISTS (SELECT 1 FROM estimates WHERE analysis_id = analyses.id) "
               "FROM analyses WHERE run_id = ? ORDER BY id");
  st.bind_int(1, run);
  std::vector<AnalysisRecord> out;
  while (st.step()) {
    AnalysisRecord a;
    a.id = st.column_int(0);
    a.run_id = st.column_int(1);
    a.truth_id = st.column_optional_int(2);
    a.estimator = st.column_text(3);
    a.init_mode = st.column_text(4);
    a.params = parse_json_column(st, 5);
    a.params_fingerprint = st.column_text(6);
    a.options = parse_json_column(st, 7);
    a.diagnostics = parse_json_column(st, 8);
    a.program_version = st.column_text(9);
    a.created_at = st.column_text(10);
    a.has_estimates = st.column_int(11) != 0;
    out.push_back(std::move(a));
  }
  Statement m(db_, "SELECT name, value, unit FROM metrics WHERE analysis_id = ? ORDER BY name");
  for (AnalysisRecord& a : out) {
    m.bind_int(1, a.id);
    while (m.step()) a.metrics.push_back({m.column_text(0), m.column_double(1), m.column_text(2)});
    m.reset();
  }
  return out;
}

std::optional<std::vector<est::EstimateSample>> Store::load_estimates(AnalysisId analysis) {
  Statement st(db_, "SELECT series FROM estimates WHERE analysis_id = ?");
  st.bind_int(1, analysis);
  if (!st.step()) return std::nullopt;
  return decode_estimate_series(st.column_blob_view(0));
}

std::vector<CalibrationRecord> Store::load_calibrations(RunId run) {
  Statement st(db_,
               "SELECT id, run_id, kind, method, value, quality, status, program_version, "
               "created_at FROM calibrations WHERE run_id = ? ORDER BY id");
  st.bind_int(1, run);
  std::vector<CalibrationRecord> out;
  while (st.step()) {
    CalibrationRecord c;
    c.id = st.column_int(0);
    c.run_id = st.column_int(1);
    c.kind = st.column_text(2);
    c.method = st.column_text(3);
    c.value = parse_json_column(st, 4);
    c.quality = parse_json_column(st, 5);
    c.status = parse_calibration_status(st.column_text(6));
    c.program_version = st.column_text(7);
    c.created_at = st.column_text(8);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<NoiseModelRecord> Store::load_noise_models(RunId run) {
  Statement st(db_,
               "SELECT id, source_run_id, sensor, method, model, program_version, created_at "
               "FROM noise_models WHERE source_run_id = ? ORDER BY id");
  st.bind_int(1, run);
  std::vector<NoiseModelRecord> out;
  while (st.step()) {
    NoiseModelRecord n;
    n.id = st.column_int(0);
    n.source_run_id = st.column_int(1);
    n.sensor = st.column_text(2);
    n.method = st.column_text(3);
    n.model = parse_json_column(st, 4);
    n.program_version = st.column_text(5);
    n.created_at = st.column_text(6);
    out.push_back(std::move(n));
  }
  return out;
}

std::vector<RunId> Store::runs_with_recording(std::uint32_t crc32, std::int64_t size_bytes) {
  Statement st(db_,
               "SELECT run_id FROM recordings WHERE crc32 = ? AND size_bytes = ? AND "
               "pruned_at IS NULL ORDER BY run_id");
  st.bind_int(1, static_cast<std::int64_t>(crc32)).bind_int(2, size_bytes);
  std::vector<RunId> out;
  while (st.step()) out.push_back(st.column_int(0));
  return out;
}

std::vector<EventRecord> Store::events_of_campaign(CampaignId campaign) {
  Statement st(db_,
               "SELECT id, campaign_id, run_id, wall_time, rig_time_ns, kind, reason, details "
               "FROM run_events WHERE campaign_id = ? ORDER BY id");
  st.bind_int(1, campaign);
  std::vector<EventRecord> out;
  while (st.step()) {
    EventRecord e;
    e.id = st.column_int(0);
    e.campaign_id = st.column_int(1);
    e.run_id = st.column_optional_int(2);
    e.wall_time = st.column_text(3);
    e.rig_time_ns = st.column_optional_int(4);
    e.kind = st.column_text(5);
    e.reason = st.column_text(6);
    e.details = parse_json_column(st, 7);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace imurig::db
