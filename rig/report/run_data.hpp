// Everything a run report shows, loaded from the results database: the run, its campaign, the
// recording decoded, the newest truth, calibrations, analyses with their metrics, noise models,
// and per-sample estimates of every estimator × init mode shown.
//
// Per-sample estimates come from the store when an analysis kept them (load_estimates); otherwise
// they are recomputed: the stored recording is decoded and analyse_recording runs with
// keep_estimates and the pipeline options the stored analyses were made with (their `options`
// JSON: windows, thresholds, hard iron, given b0, parameter overrides). The pipeline is
// deterministic, so the recomputed estimates are those the stored metrics were computed from
// when the program version matches; the report says which source each series has and whether
// the recomputed metrics equal the stored ones.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "db/records.hpp"
#include "db/store.hpp"
#include "estimators/metrics.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/module/recording_decoder.hpp"

namespace imurig::report {

/// True when `name` passes a --estimators style filter (an empty filter passes everything).
inline bool selected_by(const std::vector<std::string>& filter, const std::string& name) {
  return filter.empty() || std::find(filter.begin(), filter.end(), name) != filter.end();
}

/// The report's one decode of a stored recording's bytes: analysis::decode_stored_recording
/// (module recording files and imported samples CSVs). Throws analysis::PipelineError (a
/// std::runtime_error) naming the run when the bytes do not decode to gyro samples.
module::DecodedRecording decode_stored_recording(const db::RecordingRecord& recording,
                                                 const std::string& who);

/// PipelineOptions from a stored analysis's `options` JSON (keys written by the pipeline);
/// missing keys keep their defaults.
analysis::PipelineOptions pipeline_options_from_stored(const nlohmann::json& options);

enum class EstimateSource { kStored, kRecomputed };
std::string_view to_string(EstimateSource source);  // "stored", "recomputed"

/// One estimator × init mode of the run: the newest stored analysis and its series.
struct EstimatorSeries {
  db::AnalysisRecord analysis;
  est::RunMetrics stored_metrics;
  std::vector<est::EstimateSample> estimates;
  EstimateSource source = EstimateSource::kStored;
  /// Recomputed only: the recomputed metrics' total error RMSE equals the stored one exactly.
  std::optional<bool> recomputed_matches;
};

struct RunReportData {
  db::RunRecord run;
  std::optional<db::CampaignRecord> campaign;
  std::optional<db::RecordingRecord> recording;  // bytes dropped after decoding
  std::optional<module::DecodedRecording> decoded;
  std::optional<db::TruthRecord> truth;
  std::vector<db::CalibrationRecord> calibrations;
  std::vector<db::AnalysisRecord> analyses;  // all stored, oldest first
  std::vector<db::NoiseModelRecord> noise_models;
  std::vector<EstimatorSeries> series;  // newest analysis per estimator × init mode, filtered
  /// Static runs with a decodable recording: the Allan analysis recomputed from the bytes.
  std::optional<analysis::StaticResult> allan;
  std::vector<std::string> notes;  // what was recomputed, what could not be shown and why
};

struct RunDataOptions {
  std::vector<std::string> estimators;  // empty: every stored estimator
  unsigned threads = 0;
};

/// Loads and, where needed, recomputes. Does not throw for a run without recording, truth or
/// analyses: what is missing is listed in `notes`. Throws db::StoreError for a CRC mismatch.
RunReportData load_run_report_data(db::Store& store, const db::RunRecord& run,
                                   const RunDataOptions& options);

}  // namespace imurig::report
