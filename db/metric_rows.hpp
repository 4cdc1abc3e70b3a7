// est::RunMetrics ↔ rows of the metrics table (long format: analysis_id, name, value, unit), so
// a new metric is a new name, never a schema migration. The names below are the contract with
// the views (v_table5 ...) and with anyone querying with plain sqlite3; db/README.md lists them.
// NaN (a window without samples) is stored as NULL; an optional metric that is absent (no true
// gyro bias, not settled, no container-frame acceleration) has no row at all.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/records.hpp"
#include "estimators/diagnostics.hpp"
#include "estimators/metrics.hpp"

namespace imurig::db {

/// Every field of `m`, in a fixed order: samples, motion_samples, late_samples, q_rmse_w..z,
/// gyro_bias_rmse_x..z (when known), the total/heading/inclination error RMSEs (whole, motion,
/// late), total_error_max/final, yaw/pitch RMSE, settling_status (0 settled, 1 never settled,
/// 2 no motion), settling_time_s (when settled), motion_end_time_s, container_acc_* (when
/// computed).
std::vector<MetricValue> metric_rows(const est::RunMetrics& m);

/// The inverse of metric_rows(): rebuilds RunMetrics from stored rows (NULL → NaN). Throws
/// std::invalid_argument naming a missing required metric. Rows with other names are ignored.
est::RunMetrics run_metrics_from_rows(std::span<const MetricValue> rows);

/// The estimator's counters and flags as JSON for analyses.diagnostics: counters by name, and
/// sticky/last flags both as numbers and as flag names ("acc_rejected", ...).
nlohmann::json diagnostics_json(const est::Diagnostics& d);

/// Names of the bits set in a Diagnostics flag word, lowest bit first.
std::vector<std::string> flag_names(std::uint32_t flags);

}  // namespace imurig::db
