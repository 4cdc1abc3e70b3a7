// BROAD's scores (orientation_scores.hpp) as rows of the metrics table, so an analysis against an
// attitude truth (`rig import --truth` with BROAD's layout) is queried like every other metric:
//   broad_total_rmse_deg, broad_heading_rmse_deg, broad_inclination_rmse_deg   deg
//   broad_heading_offset_deg   deg (0 unless the offset was removed)
//   broad_scored_samples, broad_unmatched_samples                               count
#pragma once

#include <vector>

#include "db/records.hpp"
#include "rig/analysis/orientation_scores.hpp"

namespace imurig::analysis {

std::vector<db::MetricValue> orientation_metric_rows(const OrientationScores& scores);

}  // namespace imurig::analysis
