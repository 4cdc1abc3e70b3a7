// Plain structs exchanged between the campaign engine (and the analysis pipeline, importers,
// queries) and the store (db/store.hpp). New* structs are what a stage writes; *Record structs
// are what readers return. JSON-valued fields are nlohmann::json objects, stored as compact text
// (keys sorted, so equal content gives equal bytes) in columns that SQLite checks with
// json_valid(). Wall times are ISO 8601 UTC text (db/wall_time.hpp), stamped by the store.
// Every member has a default member initializer, so designated initializers such as
// NewRecording{.bytes = b, .file_name = "R1.BIN"} compile cleanly under GCC's
// -Wmissing-field-initializers.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimators/metrics.hpp"
#include "estimators/replay.hpp"

namespace imurig::db {

using CampaignId = std::int64_t;
using RunId = std::int64_t;
using TruthId = std::int64_t;
using CalibrationId = std::int64_t;
using NoiseModelId = std::int64_t;
using AnalysisId = std::int64_t;
using EventId = std::int64_t;

/// One attempt of one run of a campaign. Allowed transitions (table status_transitions):
///   pending → running | failed | skipped
///   running → recorded | failed | interrupted
///   recorded → analysed | failed | interrupted
///   analysed → complete | failed | interrupted
///   failed | interrupted → skipped
/// recorded: the exact downloaded bytes are stored; analysed: at least one analysis or noise
/// model is stored (more may follow); complete: the engine finished every stage. Only `complete`
/// counts a run as done; `skipped` gives up its slot (failure policy) so resume moves on.
enum class RunStatus {
  kPending,
  kRunning,
  kRecorded,
  kAnalysed,
  kComplete,
  kInterrupted,
  kFailed,
  kSkipped
};

/// running → paused | complete | stopped | aborted | failed; paused → running | stopped | aborted;
/// stopped | aborted | failed → running (resume). complete is final.
enum class CampaignStatus { kRunning, kPaused, kComplete, kStopped, kAborted, kFailed };

enum class RigKind { kHardware, kSimulation, kImport };
enum class RunKind { kRotation, kStatic };
enum class RecordingSource { kDownload, kSimulation, kImport };
enum class CalibrationStatus { kOk, kWarning, kRejected };

std::string_view to_string(RunStatus s);
std::string_view to_string(CampaignStatus s);
std::string_view to_string(RigKind k);
std::string_view to_string(RunKind k);
std::string_view to_string(RecordingSource s);
std::string_view to_string(CalibrationStatus s);
/// Throw std::invalid_argument naming the unknown text and the accepted values.
RunStatus parse_run_status(std::string_view text);
CampaignStatus parse_campaign_status(std::string_view text);
RigKind parse_rig_kind(std::string_view text);
RunKind parse_run_kind(std::string_view text);
RecordingSource parse_recording_source(std::string_view text);
CalibrationStatus parse_calibration_status(std::string_view text);

// ---------------------------------------------------------------------------------------------
// Written by stages

struct NewRun {
  std::string name{};                   // the run's name in the sequence, e.g. "rate-90"
  RunKind kind = RunKind::kRotation;    // static: rest only (Allan runs)
  double rate_dps = 0.0;                // main commanded table rate; 0 for static runs
  std::optional<double> revolutions{};  // commanded revolutions, when the run is given by them
  double record_s = 0.0;                // planned record length
  nlohmann::json plan = nlohmann::json::object();  // the run's phases as the engine executes them
  std::optional<std::uint64_t> seed{};             // the run's simulation seed (derived)
};

struct NewCampaign {
  std::string name{};
  std::string operator_name{};
  std::string notes{};
  RigKind rig_kind = RigKind::kSimulation;
  std::string sequence_path{};  // where the sequence was read from (informational)
  std::string sequence_text{};  // the exact text; its SHA-256 is stored beside it
  nlohmann::json failure_policy = nlohmann::json::object();  // e.g. {"on_failure":"retry",...}
  nlohmann::json rig_config = nlohmann::json::object();      // ports, mounting, sim options
  std::optional<std::uint64_t> seed{};
  std::string program_version{};
  /// Set: campaign and run uuids are name-based (version 8) from this seed and their ordinals,
  /// so a simulated campaign is reproducible to the byte; unset: random version-4 uuids.
  std::optional<std::uint64_t> id_seed{};
};

struct CreatedCampaign {
  CampaignId id = 0;
  std::string uuid{};
  std::vector<RunId> run_ids{};  // in the order of the runs given, campaign_run_number 1, 2, ...
};

/// Devices a run was made with; an empty string is "unknown" (stored as NULL).
struct DeviceIdentity {
  std::string turntable_id{};  // serial / device id of the stage
  std::string turntable_firmware{};
  std::string module_serial{};  // the lab module's serial number
  std::string module_firmware{};
  std::string sensor_firmware{};                      // BNO055 SW revision / bootloader
  nlohmann::json details = nlohmann::json::object();  // anything else the drivers report
};

struct NewRecording {
  std::span<const std::uint8_t> bytes{};  // the exact downloaded file; copied during the call
  int format_version = 1;                 // of the module's recording file format
  RecordingSource source = RecordingSource::kDownload;
  std::string file_name{};  // on the module's SD card, or the imported file
  nlohmann::json decode_summary = nlohmann::json::object();  // sample counts, span, gaps, errors
  /// When set (the file check value of the module's listing: CRC-32C of the whole file,
  /// PROTOCOL.md §3.10), the store refuses bytes whose CRC-32C differs: a corrupt download is
  /// never recorded as good. Not the `crc32` column, which is a plain CRC-32 (a duplicate
  /// pre-filter) and cannot tell a file assembled from valid blocks of another recording.
  std::optional<std::uint32_t> expected_crc32c{};
  /// The host's log of the run (rig/campaign/capture_log.hpp), stored with the bytes in the same
  /// transaction; empty: none (imports, simulations without a rig).
  std::span<const std::uint8_t> rig_log{};
  std::string rig_log_format{};
};

struct NewTruth {
  std::string method{};              // e.g. "simulation", "readback-fit"
  std::vector<std::string> flags{};  // e.g. {"readback_deviation"}; empty = nothing flagged
  std::span<const est::TruthSample> series{};  // encoded by db/series_codec.hpp
  std::optional<double> max_deviation_deg{};   // read-back vs commanded profile, when measured
  nlohmann::json summary = nlohmann::json::object();  // clock offset/ratio, mounting, heading...
  std::string program_version{};
};

struct NewCalibration {
  std::string kind{};  // a row of calibration_kinds: gyro_bias, acc_bias, mag_hard_iron, ...
  std::string method{};
  nlohmann::json value = nlohmann::json::object();    // e.g. {"bias_rad_s":[...]}
  nlohmann::json quality = nlohmann::json::object();  // residuals, coverage, sample counts
  CalibrationStatus status = CalibrationStatus::kOk;
  std::string program_version{};
};

struct NewNoiseModel {
  std::string sensor{};                             // "gyr", "acc" or "mag"
  std::string method{};                             // e.g. "allan-overlapping"
  nlohmann::json model = nlohmann::json::object();  // every fitted term per axis, with units
  std::string program_version{};
};

struct MetricValue {
  std::string name{};
  double value = 0.0;  // NaN is stored as NULL and read back as NaN
  std::string unit{};  // "deg", "rad/s", "m/s^2", "s", "1", "count", "enum"

  bool operator==(const MetricValue&) const = default;
};

struct NewAnalysis {
  std::optional<TruthId> truth_id{};  // the truth row the metrics were computed against
  std::string estimator{};            // est::estimator_names()
  std::string init_mode{};            // "paper" or "aligned"
  nlohmann::json params = nlohmann::json::object();   // every parameter in effect: key → value
  std::string params_fingerprint{};                   // est::params_fingerprint()
  nlohmann::json options = nlohmann::json::object();  // pipeline options (windows, b0, ...)
  nlohmann::json diagnostics = nlohmann::json::object();  // db::diagnostics_json()
  std::string program_version{};
  std::vector<MetricValue> metrics{};  // names unique (db::metric_rows() and any extras)
  /// Optional per-sample output; empty = not stored (≈ 64 B per sample, see series_codec.hpp).
  std::span<const est::EstimateSample> estimates{};
};

struct NewEvent {
  CampaignId campaign_id = 0;
  std::optional<RunId> run_id{};  // unset: a campaign-level event
  std::string kind{};             // interrupt, emergency_stop, stop, abort, fault, retry, ...
  std::string reason{};
  nlohmann::json details = nlohmann::json::object();
  std::optional<std::int64_t> rig_time_ns{};  // on the rig's (possibly virtual) clock
};

// ---------------------------------------------------------------------------------------------
// Read back

struct CampaignRecord {
  CampaignId id = 0;
  std::string uuid{};
  std::string name{};
  std::string operator_name{};
  std::string notes{};
  RigKind rig_kind = RigKind::kSimulation;
  std::string sequence_path{};
  std::string sequence_text{};
  std::string sequence_sha256{};
  nlohmann::json failure_policy{};
  nlohmann::json rig_config{};
  std::optional<std::uint64_t> seed{};
  std::string program_version{};
  CampaignStatus status = CampaignStatus::kRunning;
  std::string status_reason{};
  std::string created_at{};
  std::optional<std::string> ended_at{};
};

struct RunRecord {
  RunId id = 0;
  std::string uuid{};
  std::int64_t run_number = 0;  // global, 1, 2, ... over the whole database
  CampaignId campaign_id = 0;
  std::int64_t campaign_run_number = 0;  // position in the sequence, 1-based
  std::int64_t attempt = 1;              // 1 for the first try, 2 for the first retry, ...
  std::string name{};
  RunKind kind = RunKind::kRotation;
  double rate_dps = 0.0;
  std::optional<double> revolutions{};
  double record_s = 0.0;
  nlohmann::json plan{};
  std::optional<std::uint64_t> seed{};
  RunStatus status = RunStatus::kPending;
  std::string exit_reason{};
  DeviceIdentity devices{};
  std::string created_at{};
  std::optional<std::string> started_at{};
  std::optional<std::string> ended_at{};
};

struct RigLogRecord {
  RunId run_id = 0;
  std::string format{};
  std::vector<std::uint8_t> bytes{};
};

struct RecordingRecord {
  RunId run_id = 0;
  int format_version = 0;
  RecordingSource source = RecordingSource::kDownload;
  std::string file_name{};
  std::int64_t size_bytes = 0;
  std::uint32_t crc32 = 0;
  nlohmann::json decode_summary{};
  std::string stored_at{};
  /// The bytes were dropped later to save space (size and CRC kept); `bytes` is then empty.
  bool pruned = false;
  std::vector<std::uint8_t> bytes{};  // CRC-checked when loaded
};

struct TruthRecord {
  TruthId id = 0;
  RunId run_id = 0;
  std::string method{};
  std::vector<std::string> flags{};
  std::int64_t sample_count = 0;
  std::optional<std::int64_t> t_first_ns{};
  std::optional<std::int64_t> t_last_ns{};
  double max_rate_dps = 0.0;
  std::int64_t motion_samples = 0;
  bool has_gyro_bias = false;
  std::optional<double> max_deviation_deg{};
  nlohmann::json summary{};
  std::string program_version{};
  std::string stored_at{};
  std::vector<est::TruthSample> series{};
};

struct CalibrationRecord {
  CalibrationId id = 0;
  RunId run_id = 0;
  std::string kind{};
  std::string method{};
  nlohmann::json value{};
  nlohmann::json quality{};
  CalibrationStatus status = CalibrationStatus::kOk;
  std::string program_version{};
  std::string created_at{};
};

struct NoiseModelRecord {
  NoiseModelId id = 0;
  RunId source_run_id = 0;
  std::string sensor{};
  std::string method{};
  nlohmann::json model{};
  std::string program_version{};
  std::string created_at{};
};

struct AnalysisRecord {
  AnalysisId id = 0;
  RunId run_id = 0;
  std::optional<TruthId> truth_id{};
  std::string estimator{};
  std::string init_mode{};
  nlohmann::json params{};
  std::string params_fingerprint{};
  nlohmann::json options{};
  nlohmann::json diagnostics{};
  std::string program_version{};
  std::string created_at{};
  std::vector<MetricValue> metrics{};  // ordered by name
  bool has_estimates = false;
};

struct EventRecord {
  EventId id = 0;
  CampaignId campaign_id = 0;
  std::optional<RunId> run_id{};
  std::string wall_time{};
  std::optional<std::int64_t> rig_time_ns{};
  std::string kind{};
  std::string reason{};
  nlohmann::json details{};
};

}  // namespace imurig::db
