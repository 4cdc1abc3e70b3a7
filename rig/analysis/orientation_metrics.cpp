#include "rig/analysis/orientation_metrics.hpp"

namespace imurig::analysis {

std::vector<db::MetricValue> orientation_metric_rows(const OrientationScores& scores) {
  return {
      {"broad_total_rmse_deg", scores.total_deg, "deg"},
      {"broad_heading_rmse_deg", scores.heading_deg, "deg"},
      {"broad_inclination_rmse_deg", scores.inclination_deg, "deg"},
      {"broad_heading_offset_deg", scores.heading_offset_deg, "deg"},
      {"broad_scored_samples", static_cast<double>(scores.scored), "count"},
      {"broad_unmatched_samples", static_cast<double>(scores.unmatched), "count"},
  };
}

}  // namespace imurig::analysis
