// `rig export run`: one stored run as plain files (docs/exchange.md has every layout):
//   samples.csv     decoded samples (rig/io/recording_csv.hpp layout; exact ns times, shortest
//                   round-trip floats: importing it reproduces the decoded samples bit for bit)
//   truth.csv       the newest truth (rig/exchange/truth_csv.hpp), when the run has one
//   recording.bin   the stored recording's exact bytes (recording.csv for an imported CSV)
//   metrics.csv     analysis,estimator,init_mode,metric,value,unit — every stored analysis
//   estimates/<analysis>_<estimator>_<init>.csv  the STORED per-sample estimates of analyses
//                   that have them (`rig analyze --store-estimates`)
//   estimates/recomputed_<estimator>_<init>.csv  only with RunExportOptions::recompute_estimates
//                   (`--recompute-estimates`): the pipeline re-run on the stored recording and
//                   truth with the given options; run.json names the stored analysis each one
//                   reproduces (same estimator, init mode and params fingerprint), if any
//   run.json        metadata, devices, calibrations, truth summary and flags, noise models,
//                   recording file name, size and CRC-32, the analyses' params and options
// A run without a recording (pending, failed before recording) exports run.json and metrics.csv
// only.
#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/store.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/exchange/export_files.hpp"

namespace imurig::exchange {

inline constexpr int kRunExportVersion = 1;

struct RunExportOptions {
  /// Re-run the pipeline (rotation runs with a truth) and write every estimator's estimates.
  bool recompute_estimates = false;
  analysis::PipelineOptions pipeline;  // used when recomputing
};

struct RunExport {
  std::vector<ExportedFile> files;  // names relative to the run's directory; run.json last
  nlohmann::json run_json;
};

/// Writes the run's files into `dir` (which must exist). Throws std::runtime_error naming the
/// run when its recording does not decode or a file cannot be written; db::StoreError when the
/// stored bytes no longer match their CRC.
RunExport export_run(db::Store& store, const db::RunRecord& run, const std::filesystem::path& dir,
                     const RunExportOptions& options = {});

/// run.json's "run" object (also used by the campaign manifest).
nlohmann::json run_metadata_json(const db::RunRecord& run);

}  // namespace imurig::exchange
