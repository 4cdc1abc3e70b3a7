// The tables of a run report: metadata, calibrations, noise models and metrics (estimators ×
// init modes, the paper's Table 5 columns and ours), built from what run_data.hpp loaded.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rig/analysis/hard_iron.hpp"
#include "rig/io/result_table.hpp"
#include "rig/report/json_fields.hpp"
#include "rig/report/run_data.hpp"

namespace imurig::report {

/// Run, campaign, devices, recording and truth as key/value rows (text as stored, units in the
/// keys).
std::vector<std::pair<std::string, std::string>> run_metadata(const RunReportData& d);

/// A calibration's heading: "gyro bias: mean-first-window, ok, 2026-…".
std::string calibration_heading(const db::CalibrationRecord& calibration);

/// A calibration's value, then its quality, as labelled fields with units.
std::vector<Field> calibration_fields(const db::CalibrationRecord& calibration);

/// sensor, method, created (the model's fields: json_fields of `model`).
io::ResultTable noise_model_table(std::span<const db::NoiseModelRecord> models);

/// The paper's Table 5 columns: estimator, init, analysis id, RMSE of each quaternion component
/// (unscaled; the paper prints them ×100).
io::ResultTable paper_metrics_table(std::span<const EstimatorSeries> series);

/// Ours: total attitude error RMSE over the record, the motion and the late window, heading
/// and inclination RMSE during the motion, yaw and pitch RMSE over the record, settling time,
/// container-acceleration RMSE, and where the per-sample estimates came from.
io::ResultTable our_metrics_table(std::span<const EstimatorSeries> series);

/// The newest analyses' pipeline options grouped: one entry per distinct `options` JSON, with
/// the "estimator/init" pairs that used it.
struct OptionGroup {
  std::vector<std::string> used_by;
  nlohmann::json options;
};
std::vector<OptionGroup> option_groups(std::span<const EstimatorSeries> series);

/// The newest stored magnetometer hard-iron calibration as the pipeline found it (offset,
/// radius, applied, reason); not applied when none is stored.
analysis::HardIronEstimate stored_hard_iron(std::span<const db::CalibrationRecord> calibrations);

}  // namespace imurig::report
