// `rig compare`: estimators side by side over runs, and one metric across campaigns, firmware
// versions or modules, with mean and spread over repeated runs.
//
// Repeated runs are runs of the same commanded rate (to 1e-6 °/s) within a group; their spread is
// the sample standard deviation (n − 1 in the denominator; empty for a single run). A NaN value
// (an analysis without the metric) is counted in `missing`, not in the statistics.
#pragma once

#include <string>
#include <vector>

#include "db/store.hpp"
#include "rig/io/result_table.hpp"
#include "rig/results/metric_samples.hpp"
#include "rig/results/run_filter.hpp"

namespace imurig::results {

struct Summary {
  std::size_t n = 0;  // finite values
  std::size_t missing = 0;
  double mean = 0.0;
  double sd = 0.0;  // NaN when n < 2
  double min = 0.0;
  double max = 0.0;
};
Summary summarise(const std::vector<double>& values);

/// Ours: one row per estimator × init mode, one column per commanded rate (ascending) with the
/// mean of `metric` over the runs at that rate, and "<rate> sd" / "<rate> n" columns when a rate
/// was run more than once.
io::ResultTable estimators_by_rate(const std::vector<MetricSample>& samples);

/// The paper's Table 5: one row per metric (RMSE of q_w, q_x, q_y, q_z and of the gyro bias
/// x, y, z), one column per run × estimator ("1 ESKF", "1 PCF", ...), for one init mode. Runs are
/// numbered by their position in the campaign (slot) as the paper's "Versuch"; estimators in the
/// paper's order (eskf, pcf, dcf) and then the others. Values are as stored (quaternion RMSE
/// unitless, bias RMSE in rad/s); the paper prints its table scaled (apparently ×100).
io::ResultTable paper_table5(db::Store& store, const RunFilter& filter,
                             const std::string& init_mode);

enum class GroupBy { kCampaign, kModuleFirmware, kModule, kSensorFirmware, kNone };
/// "campaign", "firmware", "module", "sensor-firmware", "none"; throws std::invalid_argument.
GroupBy parse_group_by(std::string_view text);

/// One row per group × estimator × init mode × rate: n, missing, mean, sd, min, max of the metric.
io::ResultTable metric_across(const std::vector<MetricSample>& samples, GroupBy group_by);

}  // namespace imurig::results
