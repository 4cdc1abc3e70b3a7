#include "rig/analysis/stored_run.hpp"

#include <cctype>
#include <chrono>
#include <string>

#include "db/metric_rows.hpp"
#include "db/sqlite.hpp"
#include "estimators/plausibility.hpp"
#include "rig/analysis/analysis_util.hpp"
#include "rig/analysis/orientation_metrics.hpp"
#include "rig/analysis/recorded_samples.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/io/float_format.hpp"

namespace imurig::analysis {
namespace {

using Clock = std::chrono::steady_clock;

db::RunRecord require_run(db::Store& store, db::RunId id) {
  std::optional<db::RunRecord> run = store.run(id);
  if (!run) throw PipelineError("no run with id " + std::to_string(id) + " in the database");
  return *run;
}

// An identical calibration already stored for the run (same kind, method, value, quality,
// status and program version): JSON compared as the store writes it (sorted compact text).
std::optional<db::CalibrationId> find_calibration(const std::vector<db::CalibrationRecord>& stored,
                                                  const db::NewCalibration& c) {
  for (const db::CalibrationRecord& r : stored) {
    if (r.kind == c.kind && r.method == c.method && r.status == c.status &&
        r.program_version == c.program_version && r.value.dump() == c.value.dump() &&
        r.quality.dump() == c.quality.dump()) {
      return r.id;
    }
  }
  return std::nullopt;
}

}  // namespace

std::string describe_run(const db::RunRecord& run) {
  return "run " + std::to_string(run.run_number) + " (" + run.name + ", " + run.uuid.substr(0, 8) +
         ")";
}

db::RunRecord resolve_run(db::Store& store, std::string_view spec) {
  db::Database& database = store.database();
  if (spec == "last") {
    db::Statement st(database, "SELECT id FROM runs ORDER BY run_number DESC LIMIT 1");
    if (!st.step()) throw PipelineError("run 'last': the database has no runs");
    return require_run(store, st.column_int(0));
  }
  if (spec.empty()) throw PipelineError("run '': give a run number, a uuid prefix or 'last'");
  const bool digits =
      spec.size() <= 18 && spec.find_first_not_of("0123456789") == std::string_view::npos;
  if (digits) {
    db::Statement st(database, "SELECT id FROM runs WHERE run_number = ?");
    st.bind_int(1, std::stoll(std::string(spec)));
    if (st.step()) return require_run(store, st.column_int(0));
    if (spec.size() < 4) {
      throw PipelineError("run " + std::string(spec) + ": no run with that number");
    }
  }
  if (spec.size() < 4) {
    throw PipelineError("run '" + std::string(spec) +
                        "': a uuid prefix needs at least 4 characters");
  }
  if (spec.find_first_not_of("0123456789abcdefABCDEF-") != std::string_view::npos) {
    throw PipelineError("run '" + std::string(spec) +
                        "' is not a run number, a uuid prefix or 'last'");
  }
  std::string prefix(spec);
  for (char& ch : prefix) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  db::Statement st(database,
                   "SELECT id, run_number, uuid FROM runs WHERE substr(uuid, 1, ?) = ? "
                   "ORDER BY run_number");
  st.bind_int(1, static_cast<std::int64_t>(prefix.size())).bind_text(2, prefix);
  std::vector<db::RunId> ids;
  std::string matches;
  while (st.step()) {
    ids.push_back(st.column_int(0));
    matches += (matches.empty() ? "" : ", ") + std::to_string(st.column_int(1)) + " (" +
               st.column_text(2) + ")";
  }
  if (ids.empty()) {
    throw PipelineError("run '" + std::string(spec) + "': no run number or uuid matches");
  }
  if (ids.size() > 1) {
    throw PipelineError("run '" + std::string(spec) + "' is ambiguous: runs " + matches);
  }
  return require_run(store, ids.front());
}

namespace {

// A recording from elsewhere scored against an attitude truth is analysed as `rig estimate`
// analyses it (docs/estimators.md, "Real recordings"): a samples CSV carries no gyro range (nothing
// is clipped, impossible rates are still screened) and its gyro samples stand for the interval
// ending at them. A module recording keeps its range and timing. The user's overrides come after.
PipelineOptions as_estimate_runs_it(PipelineOptions options, const db::RecordingRecord& recording) {
  if (!is_samples_csv(recording)) return options;
  options.gyro_timing = est::GyroTiming::kIntervalEndingAtSample;
  options.overrides.insert(options.overrides.begin(),
                           {"gyro_range", io::format_shortest(est::kMaxPlausibleGyrRadS)});
  return options;
}

}  // namespace

StoredAnalysis analyse_stored_run(db::Store& store, db::RunId id, const StoredRunOptions& options) {
  StoredAnalysis out;
  auto start = Clock::now();
  out.run = require_run(store, id);
  const std::string who = describe_run(out.run);
  std::optional<db::RecordingRecord> recording = store.load_recording(id);
  if (!recording) {
    throw PipelineError(who + " has no recording (status " +
                        std::string(db::to_string(out.run.status)) + ")");
  }
  out.is_static = out.run.kind == db::RunKind::kStatic;
  std::optional<db::TruthRecord> truth;
  if (!out.is_static) {
    truth = store.load_truth(id);
    if (!truth) {
      throw PipelineError(who + " has no truth; the metrics need one (store_truth first)");
    }
    out.truth_id = truth->id;
  }
  out.times.load_s = seconds_since(start);

  start = Clock::now();
  // A module recording file or an imported samples CSV (recorded_samples.hpp); pruned bytes and
  // recordings without samples are refused there.
  const module::DecodedRecording decoded = decode_stored_recording(*recording, who);
  out.times.decode_s = seconds_since(start);

  PipelineOptions pipeline = options.pipeline;
  if (options.store_estimates) pipeline.keep_estimates = true;
  const bool attitude_truth = truth && truth->method == kAttitudeTruthMethod;
  if (attitude_truth) pipeline = as_estimate_runs_it(pipeline, *recording);
  try {
    if (out.is_static) {
      out.static_result = analyse_static_recording(decoded, pipeline);
    } else if (attitude_truth) {
      out.result = analyse_recording_against_attitude(decoded, truth->series, pipeline);
    } else {
      out.result = analyse_recording(decoded, truth->series, truth_reference_field(truth->summary),
                                     pipeline);
    }
  } catch (const PipelineError& e) {
    throw PipelineError(who + ": " + e.what());
  }
  const StageTimes& t = out.is_static ? out.static_result.times : out.result.times;
  out.times.calibrate_s = t.calibrate_s;
  out.times.estimators_s = t.estimators_s;
  out.times.metrics_s = t.metrics_s;

  start = Clock::now();
  if (out.is_static) {
    for (const db::NewNoiseModel& m : out.static_result.noise_models) {
      out.noise_models.push_back(store.store_noise_model(id, m));
    }
  } else {
    const std::vector<db::CalibrationRecord> stored = store.load_calibrations(id);
    for (const db::NewCalibration& c : out.result.calibration.records) {
      const std::optional<db::CalibrationId> same = find_calibration(stored, c);
      out.calibrations.push_back(same ? *same : store.store_calibration(id, c));
    }
    for (const EstimatorAnalysis& a : out.result.analyses) {
      db::NewAnalysis row;
      row.truth_id = out.truth_id;
      row.estimator = a.estimator;
      row.init_mode = std::string(to_string(a.init));
      row.params = a.params;
      row.params_fingerprint = a.params_fingerprint;
      row.options = out.result.options;
      row.options["estimates_stored"] = options.store_estimates;
      row.diagnostics = db::diagnostics_json(a.diagnostics);
      row.program_version = pipeline.program_version;
      row.metrics =
          a.orientation ? orientation_metric_rows(*a.orientation) : db::metric_rows(a.metrics);
      if (options.store_estimates) row.estimates = a.estimates;
      out.analyses.push_back(store.store_analysis(id, row));
    }
  }
  out.times.store_s = seconds_since(start);
  return out;
}

}  // namespace imurig::analysis
