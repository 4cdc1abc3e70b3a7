// The analysis pipeline (pipeline.hpp) on a run in the results database: load the recording
// (CRC-checked) and the newest truth, analyse, store calibrations and one analysis per estimator
// × init mode, each in its own transaction as db::Store does; a static run gets its noise models
// instead. Re-running adds analyses beside the old ones (the old rows are never touched), so
// `rig analyze` with the same parameters reproduces stored metrics exactly and with other
// parameters adds a comparable set.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "db/records.hpp"
#include "db/store.hpp"
#include "rig/analysis/pipeline.hpp"

namespace imurig::analysis {

struct StoredRunOptions {
  PipelineOptions pipeline;
  /// Store each analysis's per-sample estimates (≈ 64 B per gyro sample and analysis).
  bool store_estimates = false;
};

struct StoredAnalysis {
  db::RunRecord run;
  bool is_static = false;
  std::optional<db::TruthId> truth_id;
  /// Ids of this call's calibrations: newly stored, or the identical row already stored by an
  /// earlier analysis of the run (a re-analysis does not duplicate an unchanged calibration).
  std::vector<db::CalibrationId> calibrations;
  std::vector<db::AnalysisId> analyses;  // in the order of result.analyses
  std::vector<db::NoiseModelId> noise_models;
  PipelineResult result;       // rotation runs (estimates only when keep_estimates)
  StaticResult static_result;  // static runs
  StageTimes times;
};

/// Analyses run `run` and stores the results. Throws PipelineError naming the run when it does
/// not exist, has no recording (or only a pruned one), its recording does not decode, or a
/// rotation run has no truth (metrics need one); std::invalid_argument for an unknown estimator
/// or parameter; db::StoreError when the recording's bytes no longer match their CRC.
StoredAnalysis analyse_stored_run(db::Store& store, db::RunId run, const StoredRunOptions& options);

/// The run named by `spec`: a global run number ("12"), a run uuid prefix of at least 4
/// characters ("3f2a9c"), or "last" (the highest run number). Throws PipelineError for no match
/// or an ambiguous prefix (listing the matches).
db::RunRecord resolve_run(db::Store& store, std::string_view spec);

/// "run 12 (rate-90, 3f2a9c01…)": how errors and reports name a run.
std::string describe_run(const db::RunRecord& run);

}  // namespace imurig::analysis
