// Result tables of the simulation study: the paper's Table 5 layout and ours.
#pragma once

#include <vector>

#include "rig/analysis/study.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::cli {

/// The paper's Table 5 layout: RMSE of each quaternion component and gyro-bias axis, scaled ×100
/// (our reading of the paper's table; quaternion components dimensionless, bias in °/s).
io::ResultTable paper_table(const std::vector<analysis::StudyRow>& rows);

/// Our metrics: total / heading / inclination RMS (whole record, motion only, t > 60 s), the
/// settling time after the table stops, the final error and the container-frame acceleration.
io::ResultTable metrics_table(const std::vector<analysis::StudyRow>& rows);

/// Every metric of every row, unscaled SI-style units in the column names (for CSV and JSON).
io::ResultTable full_table(const std::vector<analysis::StudyRow>& rows);

}  // namespace imurig::cli
