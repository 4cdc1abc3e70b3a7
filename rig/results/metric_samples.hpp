// One metric of the newest analyses (run × estimator × init mode) of the runs a filter selects,
// as plain rows: what `rig compare` and limit checks aggregate. One query through the indexes:
// runs by the run-level filter, their analyses by (run_id, estimator, init_mode), the metric by
// the metrics primary key (analysis_id, name).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "rig/results/run_filter.hpp"

namespace imurig::results {

struct MetricSample {
  std::int64_t run_number = 0;
  std::int64_t campaign_id = 0;
  std::string campaign;
  std::int64_t slot = 0;  // campaign_run_number
  std::int64_t attempt = 1;
  std::string run_name;
  double rate_dps = 0.0;
  std::string module_serial;  // empty: unknown
  std::string module_firmware;
  std::string sensor_firmware;
  std::int64_t analysis_id = 0;
  std::string estimator;
  std::string init_mode;
  double value = 0.0;  // NaN: the analysis has no value for the metric (NULL or no row)
};

/// Every newest analysis of the matching runs with its value of `metric`, ordered by run number,
/// estimator, init mode. Throws std::invalid_argument for an unknown metric name.
std::vector<MetricSample> fetch_metric(db::Store& store, const RunFilter& filter,
                                       const std::string& metric);

}  // namespace imurig::results
