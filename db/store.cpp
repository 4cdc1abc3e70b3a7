// The store's writers: one transaction per stage (see store.hpp).
#include "db/store.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <type_traits>
#include <utility>

#include "db/crash_point.hpp"
#include "db/series_codec.hpp"
#include "db/sha256.hpp"
#include "db/store_rows.hpp"
#include "db/uuid.hpp"
#include "estimators/types.hpp"
#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"

namespace imurig::db {
namespace {

using detail::json_text;
using detail::seed_to_sql;

// The stages and their mid-stage crash points, in the order a run goes through them. Every
// stage also has "begin", "before_commit" and "after_commit".
struct StageCrashPoints {
  std::string_view stage;
  std::array<std::string_view, 4> mid;  // empty entries unused
};
constexpr std::array<StageCrashPoints, 15> kStages = {{
    {"create_campaign", {"run"}},
    {"set_campaign_status", {}},
    {"add_run", {}},
    {"add_attempt", {}},
    {"mark_run_started", {"after_status"}},
    {"store_recording", {"after_insert", "after_status"}},
    {"store_truth", {}},
    {"store_calibration", {}},
    {"store_noise_model", {"after_insert", "after_status"}},
    {"store_analysis", {"after_analysis_row", "metric", "after_estimates", "after_status"}},
    {"mark_run_complete", {"after_status"}},
    {"mark_run_failed", {"after_status"}},
    {"mark_run_interrupted", {"after_status"}},
    {"mark_run_skipped", {"after_status"}},
    {"record_event", {}},
}};

std::string point(std::string_view stage, std::string_view name) {
  return fmt::format("db.{}.{}", stage, name);
}

// One stage = one IMMEDIATE transaction framed by its crash points. An exception anywhere rolls
// the whole stage back (Transaction's destructor).
template <class F>
auto in_stage(Database& db, std::string_view stage, F&& body) {
  Transaction tx(db);
  crash_point(point(stage, "begin"));
  auto finish = [&] {
    crash_point(point(stage, "before_commit"));
    tx.commit();
    crash_point(point(stage, "after_commit"));
  };
  if constexpr (std::is_void_v<decltype(body())>) {
    body();
    finish();
  } else {
    auto result = body();
    finish();
    return result;
  }
}

bool is_terminal_run_status(RunStatus s) {
  return s == RunStatus::kComplete || s == RunStatus::kFailed || s == RunStatus::kInterrupted ||
         s == RunStatus::kSkipped;
}

bool is_ended_campaign_status(CampaignStatus s) {
  return s == CampaignStatus::kComplete || s == CampaignStatus::kStopped ||
         s == CampaignStatus::kAborted || s == CampaignStatus::kFailed;
}

void require_text(std::string_view value, std::string_view field, std::string_view stage) {
  if (value.empty()) throw StoreError(fmt::format("{}: {} must not be empty", stage, field));
}

void require_finite(double value, std::string_view field, std::string_view stage) {
  if (!std::isfinite(value)) {
    throw StoreError(fmt::format("{}: {} must be finite (got {})", stage, field, value));
  }
}

bool has_recording(Database& db, RunId run) {
  Statement st(db, "SELECT 1 FROM recordings WHERE run_id = ?");
  st.bind_int(1, run);
  return st.step();
}

void require_recording(Database& db, RunId run, std::string_view stage) {
  if (!has_recording(db, run)) {
    throw StoreError(fmt::format("{}: run {} has no stored recording (store_recording comes first)",
                                 stage, run));
  }
}

std::int64_t next_value(Database& db, std::string_view sql) {
  Statement st(db, sql);
  st.step();
  return st.column_int(0);
}

}  // namespace

std::span<const std::string_view> store_crash_points() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& s : kStages) {
      n.push_back(point(s.stage, "begin"));
      for (const auto mid : s.mid) {
        if (!mid.empty()) n.push_back(point(s.stage, mid));
      }
      n.push_back(point(s.stage, "before_commit"));
      n.push_back(point(s.stage, "after_commit"));
    }
    n.emplace_back("db.migrate.after_backup");
    n.emplace_back("db.migrate.before_commit");
    n.emplace_back("db.migrate.after_commit");
    return n;
  }();
  static const std::vector<std::string_view> views(names.begin(), names.end());
  return views;
}

Store::Store(const std::filesystem::path& path, StoreOptions options)
    : db_(Database::open(path, options.open)), options_(std::move(options)) {
  migration_ = migrate(db_);
}

std::string Store::now() const {
  return format_wall_time(options_.clock ? options_.clock() : std::chrono::system_clock::now());
}

void Store::require_transition(std::string_view entity, std::string_view from, std::string_view to,
                               std::string_view what) {
  Statement st(db_,
               "SELECT 1 FROM status_transitions WHERE entity = ? AND from_status = ? AND "
               "to_status = ?");
  st.bind_text(1, entity).bind_text(2, from).bind_text(3, to);
  if (!st.step()) {
    throw StoreError(fmt::format("{}: status {} → {} is not allowed", what, from, to));
  }
}

RunRecord Store::require_run(RunId id, std::string_view stage) {
  auto r = run(id);
  if (!r) throw StoreError(fmt::format("{}: no run with id {}", stage, id));
  return *r;
}

void Store::write_event(CampaignId campaign, std::optional<RunId> run, std::string_view kind,
                        std::string_view reason, const nlohmann::json& details) {
  Statement st(db_,
               "INSERT INTO run_events (campaign_id, run_id, wall_time, kind, reason, details) "
               "VALUES (?, ?, ?, ?, ?, ?)");
  st.bind_int(1, campaign).bind_optional_int(2, run).bind_text(3, now());
  st.bind_text(4, kind).bind_text(5, reason).bind_text(6, json_text(details));
  st.run();
}

void Store::change_run_status(const RunRecord& run, RunStatus to, std::string_view reason,
                              std::string_view stage) {
  const std::string_view from = to_string(run.status);
  require_transition("run", from, to_string(to),
                     fmt::format("{} of run {} (#{} attempt {})", stage, run.id,
                                 run.campaign_run_number, run.attempt));
  const bool ends = is_terminal_run_status(to);
  // `AND status = :from`: a concurrent writer that changed the status first makes this a no-op,
  // reported below instead of silently overwriting its transition.
  Statement st(db_,
               "UPDATE runs SET status = :to, "
               "exit_reason = CASE WHEN :ends THEN :reason ELSE exit_reason END, "
               "ended_at = CASE WHEN :ends THEN :now ELSE ended_at END "
               "WHERE id = :id AND status = :from");
  st.bind_text(":to", to_string(to)).bind_int(":ends", ends ? 1 : 0).bind_text(":reason", reason);
  st.bind_text(":now", now()).bind_int(":id", run.id).bind_text(":from", from);
  st.run();
  if (db_.changes() != 1) {
    throw StoreError(
        fmt::format("{}: run {} is no longer {} (changed by another writer)", stage, run.id, from));
  }
  crash_point(point(stage, "after_status"));
  write_event(run.campaign_id, run.id, "status", reason,
              nlohmann::json{{"from", from}, {"to", to_string(to)}});
}

std::string Store::run_uuid(const CampaignRecord& campaign, std::int64_t campaign_run_number,
                            std::int64_t attempt) {
  // A campaign with name-based ids (version 8, see uuid.hpp) names its runs the same way, from
  // its own uuid and the run's place, so the whole campaign is reproducible.
  if (campaign.uuid.size() == 36 && campaign.uuid[14] == '8') {
    return name_based_uuid(fmt::format("imurig run campaign={} run={} attempt={}", campaign.uuid,
                                       campaign_run_number, attempt));
  }
  return random_uuid();
}

RunId Store::insert_run(const CampaignRecord& campaign, std::int64_t campaign_run_number,
                        std::int64_t attempt, const NewRun& run) {
  constexpr std::string_view kStage = "add_run";
  require_text(run.name, "run name", kStage);
  require_finite(run.rate_dps, "rate_dps", kStage);
  require_finite(run.record_s, "record_s", kStage);
  if (run.revolutions) require_finite(*run.revolutions, "revolutions", kStage);
  // Global run numbers are max + 1 under the write lock this stage holds: no gaps, no races.
  const std::int64_t run_number =
      next_value(db_, "SELECT coalesce(max(run_number), 0) + 1 FROM runs");
  Statement st(db_,
               "INSERT INTO runs (uuid, run_number, campaign_id, campaign_run_number, attempt, "
               "name, kind, rate_dps, revolutions, record_s, plan, seed, created_at) "
               "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind_text(1, run_uuid(campaign, campaign_run_number, attempt));
  st.bind_int(2, run_number).bind_int(3, campaign.id).bind_int(4, campaign_run_number);
  st.bind_int(5, attempt).bind_text(6, run.name).bind_text(7, to_string(run.kind));
  st.bind_double(8, run.rate_dps).bind_optional_double(9, run.revolutions);
  st.bind_double(10, run.record_s).bind_text(11, json_text(run.plan));
  if (run.seed) {
    st.bind_int(12, seed_to_sql(*run.seed));
  } else {
    st.bind_null(12);
  }
  st.bind_text(13, now());
  st.run();
  return db_.last_insert_rowid();
}

CreatedCampaign Store::create_campaign(const NewCampaign& c, std::span<const NewRun> runs) {
  constexpr std::string_view kStage = "create_campaign";
  require_text(c.name, "campaign name", kStage);
  require_text(c.program_version, "program_version", kStage);
  return in_stage(db_, kStage, [&] {
    CreatedCampaign created;
    created.id = next_value(db_, "SELECT coalesce(max(id), 0) + 1 FROM campaigns");
    const std::string sequence_hash = sha256_hex(c.sequence_text);
    created.uuid =
        c.id_seed
            ? name_based_uuid(fmt::format("imurig campaign seed={} ordinal={} sequence={} name={}",
                                          *c.id_seed, created.id, sequence_hash, c.name))
            : random_uuid();
    Statement st(db_,
                 "INSERT INTO campaigns (id, uuid, name, operator, notes, rig_kind, sequence_path, "
                 "sequence_text, sequence_sha256, failure_policy, rig_config, seed, "
                 "program_version, status, created_at) "
                 "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'running', ?)");
    st.bind_int(1, created.id).bind_text(2, created.uuid).bind_text(3, c.name);
    st.bind_text(4, c.operator_name).bind_text(5, c.notes).bind_text(6, to_string(c.rig_kind));
    st.bind_text(7, c.sequence_path).bind_text(8, c.sequence_text).bind_text(9, sequence_hash);
    st.bind_text(10, json_text(c.failure_policy)).bind_text(11, json_text(c.rig_config));
    if (c.seed) {
      st.bind_int(12, seed_to_sql(*c.seed));
    } else {
      st.bind_null(12);
    }
    st.bind_text(13, c.program_version).bind_text(14, now());
    st.run();

    CampaignRecord record;
    record.id = created.id;
    record.uuid = created.uuid;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      created.run_ids.push_back(insert_run(record, static_cast<std::int64_t>(i) + 1, 1, runs[i]));
      crash_point(point(kStage, "run"));
    }
    write_event(created.id, std::nullopt, "status", "campaign created",
                nlohmann::json{{"to", "running"}, {"runs", runs.size()}});
    return created;
  });
}

void Store::set_campaign_status(CampaignId id, CampaignStatus status, std::string_view reason) {
  constexpr std::string_view kStage = "set_campaign_status";
  in_stage(db_, kStage, [&] {
    const auto c = campaign(id);
    if (!c) throw StoreError(fmt::format("{}: no campaign with id {}", kStage, id));
    if (c->status == status) return;
    require_transition("campaign", to_string(c->status), to_string(status),
                       fmt::format("{} of campaign {}", kStage, id));
    Statement st(db_,
                 "UPDATE campaigns SET status = ?, status_reason = ?, ended_at = ? WHERE id = ?");
    st.bind_text(1, to_string(status)).bind_text(2, reason);
    if (is_ended_campaign_status(status)) {
      st.bind_text(3, now());
    } else {
      st.bind_null(3);
    }
    st.bind_int(4, id);
    st.run();
    write_event(id, std::nullopt, "status", reason,
                nlohmann::json{{"from", to_string(c->status)}, {"to", to_string(status)}});
  });
}

RunId Store::add_run(CampaignId campaign_id, const NewRun& run) {
  constexpr std::string_view kStage = "add_run";
  return in_stage(db_, kStage, [&] {
    const auto c = campaign(campaign_id);
    if (!c) throw StoreError(fmt::format("{}: no campaign with id {}", kStage, campaign_id));
    if (c->status == CampaignStatus::kComplete) {
      throw StoreError(fmt::format("{}: campaign {} is complete", kStage, campaign_id));
    }
    Statement next(db_,
                   "SELECT coalesce(max(campaign_run_number), 0) + 1 FROM runs WHERE "
                   "campaign_id = ?");
    next.bind_int(1, campaign_id);
    next.step();
    const std::int64_t number = next.column_int(0);
    return insert_run(*c, number, 1, run);
  });
}

RunId Store::add_attempt(RunId previous) {
  constexpr std::string_view kStage = "add_attempt";
  return in_stage(db_, kStage, [&] {
    const RunRecord prev = require_run(previous, kStage);
    if (prev.status != RunStatus::kFailed && prev.status != RunStatus::kInterrupted) {
      throw StoreError(
          fmt::format("{}: run {} is {}; only a failed or interrupted attempt is "
                      "retried",
                      kStage, previous, to_string(prev.status)));
    }
    Statement latest(db_,
                     "SELECT max(attempt) FROM runs WHERE campaign_id = ? AND "
                     "campaign_run_number = ?");
    latest.bind_int(1, prev.campaign_id).bind_int(2, prev.campaign_run_number);
    latest.step();
    if (latest.column_int(0) != prev.attempt) {
      throw StoreError(fmt::format("{}: run {} is attempt {} of run #{}, but attempt {} exists",
                                   kStage, previous, prev.attempt, prev.campaign_run_number,
                                   latest.column_int(0)));
    }
    const auto c = campaign(prev.campaign_id);
    NewRun copy;
    copy.name = prev.name;
    copy.kind = prev.kind;
    copy.rate_dps = prev.rate_dps;
    copy.revolutions = prev.revolutions;
    copy.record_s = prev.record_s;
    copy.plan = prev.plan;
    copy.seed = prev.seed;
    const RunId id = insert_run(*c, prev.campaign_run_number, prev.attempt + 1, copy);
    write_event(prev.campaign_id, id, "retry",
                fmt::format("attempt {} after {}: {}", prev.attempt + 1, to_string(prev.status),
                            prev.exit_reason),
                nlohmann::json{{"previous_run_id", previous}});
    return id;
  });
}

void Store::mark_run_started(RunId id, const DeviceIdentity& devices) {
  constexpr std::string_view kStage = "mark_run_started";
  in_stage(db_, kStage, [&] {
    const RunRecord r = require_run(id, kStage);
    require_transition("run", to_string(r.status), "running",
                       fmt::format("{} of run {}", kStage, id));
    Statement st(db_,
                 "UPDATE runs SET turntable_id = ?, turntable_firmware = ?, module_serial = ?, "
                 "module_firmware = ?, sensor_firmware = ?, devices = ?, started_at = ? "
                 "WHERE id = ?");
    st.bind_text_or_null(1, devices.turntable_id).bind_text_or_null(2, devices.turntable_firmware);
    st.bind_text_or_null(3, devices.module_serial).bind_text_or_null(4, devices.module_firmware);
    st.bind_text_or_null(5, devices.sensor_firmware).bind_text(6, json_text(devices.details));
    st.bind_text(7, now()).bind_int(8, id);
    st.run();
    change_run_status(r, RunStatus::kRunning, "", kStage);
  });
}

void Store::store_recording(RunId id, const NewRecording& rec) {
  constexpr std::string_view kStage = "store_recording";
  const std::uint32_t crc = fw::crc32(rec.bytes);
  if (rec.expected_crc32c) {
    const std::uint32_t check = fw::crc32c(rec.bytes);
    if (check != *rec.expected_crc32c) {
      throw StoreError(fmt::format(
          "{}: run {}: '{}': CRC-32C of the {} bytes is {:08x}, the module listed {:08x}; not "
          "stored",
          kStage, id, rec.file_name, rec.bytes.size(), check, *rec.expected_crc32c));
    }
  }
  in_stage(db_, kStage, [&] {
    const RunRecord r = require_run(id, kStage);
    require_transition("run", to_string(r.status), "recorded",
                       fmt::format("{} of run {}", kStage, id));
    if (has_recording(db_, id)) {
      throw StoreError(fmt::format("{}: run {} already has a recording", kStage, id));
    }
    Statement st(db_,
                 "INSERT INTO recordings (run_id, format_version, source, file_name, size_bytes, "
                 "crc32, decode_summary, stored_at, bytes) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    st.bind_int(1, id).bind_int(2, rec.format_version).bind_text(3, to_string(rec.source));
    st.bind_text(4, rec.file_name).bind_int(5, static_cast<std::int64_t>(rec.bytes.size()));
    st.bind_int(6, crc).bind_text(7, json_text(rec.decode_summary)).bind_text(8, now());
    st.bind_blob(9, rec.bytes);
    st.run();
    if (!rec.rig_log.empty()) {
      if (rec.rig_log_format.empty()) {
        throw StoreError(fmt::format("{}: run {}: a rig log needs its format", kStage, id));
      }
      Statement log(db_,
                    "INSERT INTO rig_logs (run_id, format, size_bytes, crc32, bytes) "
                    "VALUES (?, ?, ?, ?, ?)");
      log.bind_int(1, id).bind_text(2, rec.rig_log_format);
      log.bind_int(3, static_cast<std::int64_t>(rec.rig_log.size()));
      log.bind_int(4, fw::crc32(rec.rig_log)).bind_blob(5, rec.rig_log);
      log.run();
    }
    crash_point(point(kStage, "after_insert"));
    change_run_status(r, RunStatus::kRecorded, "", kStage);
  });
}

TruthId Store::store_truth(RunId id, const NewTruth& truth) {
  constexpr std::string_view kStage = "store_truth";
  require_text(truth.method, "truth method", kStage);
  require_text(truth.program_version, "program_version", kStage);
  // Summary columns, so queries need not decode the series.
  const double motion_threshold = est::MetricsOptions{}.motion_rate_threshold_rad_s;
  double max_rate = 0.0;
  std::int64_t motion = 0;
  bool all_bias = !truth.series.empty();
  for (const auto& s : truth.series) {
    max_rate = std::max(max_rate, std::abs(s.table_rate_rad_s));
    if (s.in_motion || std::abs(s.table_rate_rad_s) > motion_threshold) ++motion;
    all_bias = all_bias && s.gyro_bias_rad_s.has_value();
  }
  const std::vector<std::uint8_t> blob = encode_truth_series(truth.series);
  return in_stage(db_, kStage, [&] {
    require_run(id, kStage);
    require_recording(db_, id, kStage);
    Statement st(db_,
                 "INSERT INTO truth (run_id, method, flags, sample_count, t_first_ns, t_last_ns, "
                 "max_rate_dps, motion_samples, has_gyro_bias, max_deviation_deg, summary, "
                 "program_version, stored_at, series) "
                 "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    st.bind_int(1, id).bind_text(2, truth.method).bind_text(3, json_text(truth.flags));
    st.bind_int(4, static_cast<std::int64_t>(truth.series.size()));
    if (truth.series.empty()) {
      st.bind_null(5).bind_null(6);
    } else {
      st.bind_int(5, truth.series.front().t_ns).bind_int(6, truth.series.back().t_ns);
    }
    st.bind_double(7, max_rate * kRadToDeg).bind_int(8, motion).bind_int(9, all_bias ? 1 : 0);
    st.bind_optional_double(10, truth.max_deviation_deg).bind_text(11, json_text(truth.summary));
    st.bind_text(12, truth.program_version).bind_text(13, now()).bind_blob(14, blob);
    st.run();
    return db_.last_insert_rowid();
  });
}

CalibrationId Store::store_calibration(RunId id, const NewCalibration& cal) {
  constexpr std::string_view kStage = "store_calibration";
  require_text(cal.kind, "calibration kind", kStage);
  require_text(cal.program_version, "program_version", kStage);
  return in_stage(db_, kStage, [&] {
    require_run(id, kStage);
    require_recording(db_, id, kStage);
    Statement kind(db_, "SELECT 1 FROM calibration_kinds WHERE kind = ?");
    kind.bind_text(1, cal.kind);
    if (!kind.step()) {
      std::string known;
      Statement all(db_, "SELECT kind FROM calibration_kinds ORDER BY kind");
      while (all.step()) known += (known.empty() ? "" : ", ") + all.column_text(0);
      throw StoreError(
          fmt::format("{}: unknown calibration kind '{}' (known: {})", kStage, cal.kind, known));
    }
    Statement st(db_,
                 "INSERT INTO calibrations (run_id, kind, method, value, quality, status, "
                 "program_version, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    st.bind_int(1, id).bind_text(2, cal.kind).bind_text(3, cal.method);
    st.bind_text(4, json_text(cal.value)).bind_text(5, json_text(cal.quality));
    st.bind_text(6, to_string(cal.status)).bind_text(7, cal.program_version).bind_text(8, now());
    st.run();
    return db_.last_insert_rowid();
  });
}

NoiseModelId Store::store_noise_model(RunId id, const NewNoiseModel& model) {
  constexpr std::string_view kStage = "store_noise_model";
  if (model.sensor != "gyr" && model.sensor != "acc" && model.sensor != "mag") {
    throw StoreError(
        fmt::format("{}: sensor must be gyr, acc or mag (got '{}')", kStage, model.sensor));
  }
  require_text(model.program_version, "program_version", kStage);
  return in_stage(db_, kStage, [&] {
    const RunRecord r = require_run(id, kStage);
    require_recording(db_, id, kStage);
    Statement st(db_,
                 "INSERT INTO noise_models (source_run_id, sensor, method, model, "
                 "program_version, created_at) VALUES (?, ?, ?, ?, ?, ?)");
    st.bind_int(1, id).bind_text(2, model.sensor).bind_text(3, model.method);
    st.bind_text(4, json_text(model.model)).bind_text(5, model.program_version);
    st.bind_text(6, now());
    st.run();
    const NoiseModelId nm = db_.last_insert_rowid();
    crash_point(point(kStage, "after_insert"));
    if (r.status == RunStatus::kRecorded) change_run_status(r, RunStatus::kAnalysed, "", kStage);
    return nm;
  });
}

AnalysisId Store::store_analysis(RunId id, const NewAnalysis& a) {
  constexpr std::string_view kStage = "store_analysis";
  require_text(a.estimator, "estimator", kStage);
  require_text(a.init_mode, "init_mode", kStage);
  require_text(a.program_version, "program_version", kStage);
  std::set<std::string_view> names;
  for (const MetricValue& m : a.metrics) {
    require_text(m.name, "metric name", kStage);
    if (!names.insert(m.name).second) {
      throw StoreError(fmt::format("{}: metric '{}' given twice", kStage, m.name));
    }
  }
  const std::vector<std::uint8_t> estimates =
      a.estimates.empty() ? std::vector<std::uint8_t>() : encode_estimate_series(a.estimates);
  return in_stage(db_, kStage, [&] {
    const RunRecord r = require_run(id, kStage);
    require_recording(db_, id, kStage);
    if (a.truth_id) {
      Statement t(db_, "SELECT run_id FROM truth WHERE id = ?");
      t.bind_int(1, *a.truth_id);
      if (!t.step() || t.column_int(0) != id) {
        throw StoreError(
            fmt::format("{}: truth {} is not a truth of run {}", kStage, *a.truth_id, id));
      }
    }
    Statement st(db_,
                 "INSERT INTO analyses (run_id, truth_id, estimator, init_mode, params, "
                 "params_fingerprint, options, diagnostics, program_version, metric_count, "
                 "created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    st.bind_int(1, id).bind_optional_int(2, a.truth_id).bind_text(3, a.estimator);
    st.bind_text(4, a.init_mode).bind_text(5, json_text(a.params));
    st.bind_text(6, a.params_fingerprint).bind_text(7, json_text(a.options));
    st.bind_text(8, json_text(a.diagnostics)).bind_text(9, a.program_version);
    st.bind_int(10, static_cast<std::int64_t>(a.metrics.size())).bind_text(11, now());
    st.run();
    const AnalysisId analysis = db_.last_insert_rowid();
    crash_point(point(kStage, "after_analysis_row"));

    Statement metric(db_,
                     "INSERT INTO metrics (analysis_id, name, value, unit) VALUES (?, ?, ?, ?)");
    for (const MetricValue& m : a.metrics) {
      metric.bind_int(1, analysis).bind_text(2, m.name).bind_double(3, m.value);
      metric.bind_text(4, m.unit);
      metric.run();
      metric.reset();
      crash_point(point(kStage, "metric"));
    }
    if (!estimates.empty()) {
      Statement e(db_,
                  "INSERT INTO estimates (analysis_id, sample_count, series) VALUES (?, ?, ?)");
      e.bind_int(1, analysis).bind_int(2, static_cast<std::int64_t>(a.estimates.size()));
      e.bind_blob(3, estimates);
      e.run();
      crash_point(point(kStage, "after_estimates"));
    }
    if (r.status == RunStatus::kRecorded) change_run_status(r, RunStatus::kAnalysed, "", kStage);
    return analysis;
  });
}

void Store::mark_run_complete(RunId id) {
  constexpr std::string_view kStage = "mark_run_complete";
  in_stage(db_, kStage,
           [&] { change_run_status(require_run(id, kStage), RunStatus::kComplete, "", kStage); });
}

void Store::mark_run_failed(RunId id, std::string_view reason) {
  constexpr std::string_view kStage = "mark_run_failed";
  require_text(reason, "reason", kStage);
  in_stage(db_, kStage,
           [&] { change_run_status(require_run(id, kStage), RunStatus::kFailed, reason, kStage); });
}

void Store::mark_run_interrupted(RunId id, std::string_view reason) {
  constexpr std::string_view kStage = "mark_run_interrupted";
  require_text(reason, "reason", kStage);
  in_stage(db_, kStage, [&] {
    change_run_status(require_run(id, kStage), RunStatus::kInterrupted, reason, kStage);
  });
}

void Store::mark_run_skipped(RunId id, std::string_view reason) {
  constexpr std::string_view kStage = "mark_run_skipped";
  require_text(reason, "reason", kStage);
  in_stage(db_, kStage, [&] {
    const RunRecord r = require_run(id, kStage);
    // Skipping a failed or interrupted attempt keeps why it ended in the row, not only in events.
    const std::string full =
        r.exit_reason.empty()
            ? std::string(reason)
            : fmt::format("{}; was {}: {}", reason, to_string(r.status), r.exit_reason);
    change_run_status(r, RunStatus::kSkipped, full, kStage);
  });
}

EventId Store::record_event(const NewEvent& e) {
  constexpr std::string_view kStage = "record_event";
  require_text(e.kind, "event kind", kStage);
  return in_stage(db_, kStage, [&] {
    if (!campaign(e.campaign_id)) {
      throw StoreError(fmt::format("{}: no campaign with id {}", kStage, e.campaign_id));
    }
    if (e.run_id) {
      const RunRecord r = require_run(*e.run_id, kStage);
      if (r.campaign_id != e.campaign_id) {
        throw StoreError(fmt::format("{}: run {} belongs to campaign {}, not {}", kStage, r.id,
                                     r.campaign_id, e.campaign_id));
      }
    }
    Statement st(db_,
                 "INSERT INTO run_events (campaign_id, run_id, wall_time, rig_time_ns, kind, "
                 "reason, details) VALUES (?, ?, ?, ?, ?, ?, ?)");
    st.bind_int(1, e.campaign_id).bind_optional_int(2, e.run_id).bind_text(3, now());
    st.bind_optional_int(4, e.rig_time_ns).bind_text(5, e.kind).bind_text(6, e.reason);
    st.bind_text(7, json_text(e.details));
    st.run();
    return db_.last_insert_rowid();
  });
}

}  // namespace imurig::db
