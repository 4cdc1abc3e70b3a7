// The tables of a run report: metadata, calibrations, noise models and metrics (estimators ×
// init modes, the paper's Table 5 columns and ours), built from what run_data.hpp loaded.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rig/analysis/hard_iron.hpp"
#include "rig/io/result_table.hpp"
#include "rig/report/run_data.hpp"

namespace imurig::report {

/// Run, campaign, devices, recording and truth as key/value rows (text as stored).
std::vector<std::pair<std::string, std::string>> run_metadata(const RunReportData& d);

/// kind, method, status, value, quality (JSON as stored), created.
io::ResultTable calibration_table(std::span<const db::CalibrationRecord> calibrations);

/// sensor, method, model (JSON as stored), created.
io::ResultTable noise_model_table(std::span<const db::NoiseModelRecord> models);

/// One row per series: estimator, init, analysis id, q_rmse_w..z, total/heading/inclination RMSE
/// (whole, motion, late), yaw/pitch RMSE, settling time, container-acceleration RMSE, and where
/// the per-sample estimates came from.
io::ResultTable metrics_table(std::span<const EstimatorSeries> series);

/// The newest stored magnetometer hard-iron calibration as the pipeline found it (offset,
/// radius, applied, reason); not applied when none is stored.
analysis::HardIronEstimate stored_hard_iron(std::span<const db::CalibrationRecord> calibrations);

}  // namespace imurig::report
