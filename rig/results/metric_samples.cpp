#include "rig/results/metric_samples.hpp"

#include <limits>

#include "rig/results/run_queries.hpp"

namespace imurig::results {

std::vector<MetricSample> fetch_metric(db::Store& store, const RunFilter& filter,
                                       const std::string& metric) {
  require_metric_name(store, "--metric", metric);
  for (const MetricCondition& m : filter.metrics) require_metric_name(store, "--where", m.metric);
  const SqlWhere runs = run_where(filter);
  const SqlWhere analyses = analysis_where(filter);
  db::Statement st(
      store.database(),
      "SELECT r.run_number, c.id, c.name, r.campaign_run_number, r.attempt, r.name, r.rate_dps, "
      "coalesce(r.module_serial, ''), coalesce(r.module_firmware, ''), "
      "coalesce(r.sensor_firmware, ''), a.id, a.estimator, a.init_mode, "
      "(SELECT value FROM metrics WHERE analysis_id = a.id AND name = ?) "
      "FROM runs AS r " +
          std::string(runs_campaigns_join(filter)) +
          " campaigns AS c ON c.id = r.campaign_id JOIN analyses AS a ON a.run_id = r.id WHERE " +
          runs.sql + " AND " + std::string(kNewestAnalysisSql) + " AND " + analyses.sql +
          " ORDER BY r.run_number, a.estimator, a.init_mode");
  st.bind_text(1, metric);
  bind_all(st, analyses, bind_all(st, runs, 2));
  std::vector<MetricSample> out;
  while (st.step()) {
    MetricSample s;
    s.run_number = st.column_int(0);
    s.campaign_id = st.column_int(1);
    s.campaign = st.column_text(2);
    s.slot = st.column_int(3);
    s.attempt = st.column_int(4);
    s.run_name = st.column_text(5);
    s.rate_dps = st.column_double(6);
    s.module_serial = st.column_text(7);
    s.module_firmware = st.column_text(8);
    s.sensor_firmware = st.column_text(9);
    s.analysis_id = st.column_int(10);
    s.estimator = st.column_text(11);
    s.init_mode = st.column_text(12);
    s.value = st.is_null(13) ? std::numeric_limits<double>::quiet_NaN() : st.column_double(13);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace imurig::results
