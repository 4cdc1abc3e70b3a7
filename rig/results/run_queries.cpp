#include "rig/results/run_queries.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "db/metric_rows.hpp"
#include "rig/analysis/orientation_metrics.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/common/usage_error.hpp"
#include "rig/exchange/damaged_run.hpp"

namespace imurig::results {
namespace {

io::Cell text_or_missing(const db::Statement& st, int column) {
  if (st.is_null(column)) return std::monostate{};
  return st.column_text(column);
}

io::Cell double_or_missing(const db::Statement& st, int column) {
  if (st.is_null(column)) return std::monostate{};
  return st.column_double(column);
}

std::string order_and_limit(std::string_view order_column, const QueryLimits& limits) {
  std::string sql =
      " ORDER BY " + std::string(order_column) + (limits.newest_first ? " DESC" : " ASC");
  if (limits.limit) sql += " LIMIT " + std::to_string(std::max<std::int64_t>(0, *limits.limit));
  return sql;
}

// Every metric name metric_rows() can write (all optional metrics present).
std::vector<std::string> program_metric_names() {
  const io::ResultTable catalogue = metric_catalogue();
  std::vector<std::string> names;
  for (const auto& row : catalogue.rows()) names.push_back(std::get<std::string>(row[0]));
  return names;
}

// The headline columns of a results row: metric name in the database → column title.
struct MetricColumn {
  std::string_view metric;
  std::string_view column;
  int precision;
};
constexpr MetricColumn kResultColumns[] = {
    {"q_rmse_w", "q_rmse_w", 4},
    {"q_rmse_x", "q_rmse_x", 4},
    {"q_rmse_y", "q_rmse_y", 4},
    {"q_rmse_z", "q_rmse_z", 4},
    {"total_error_rmse_deg", "total_deg", 3},
    {"heading_error_motion_rmse_deg", "heading_motion_deg", 3},
    {"inclination_error_motion_rmse_deg", "inclination_motion_deg", 3},
    {"total_error_late_rmse_deg", "total_late_deg", 3},
    {"settling_time_s", "settling_s", 1},
};

}  // namespace

io::ResultTable query_runs(db::Store& store, const RunFilter& filter, const QueryLimits& limits) {
  const SqlWhere where = run_with_analysis_where(filter);
  db::Statement st(store.database(),
                   "SELECT r.run_number, substr(r.uuid, 1, 8), c.name, r.campaign_run_number, "
                   "r.attempt, r.name, r.kind, r.rate_dps, r.status, " +
                       exchange::reason_with_damage_sql("r") +
                       ", "
                       "r.module_serial, r.module_firmware, r.started_at, "
                       "round((julianday(r.ended_at) - julianday(r.started_at)) * 86400.0, 1), "
                       "(SELECT count(*) FROM analyses AS n WHERE n.run_id = r.id) "
                       "FROM runs AS r " +
                       std::string(runs_campaigns_join(filter)) +
                       " campaigns AS c ON c.id = r.campaign_id WHERE " + where.sql +
                       order_and_limit("r.run_number", limits));
  bind_all(st, where);
  io::ResultTable table({{"run", 0},
                         {"uuid"},
                         {"campaign"},
                         {"slot", 0},
                         {"attempt", 0},
                         {"name"},
                         {"kind"},
                         {"rate_dps", 1},
                         {"status"},
                         {"reason"},
                         {"module"},
                         {"firmware"},
                         {"started_at"},
                         {"duration_s", 1},
                         {"analyses", 0}});
  while (st.step()) {
    table.add_row({st.column_int(0), st.column_text(1), st.column_text(2), st.column_int(3),
                   st.column_int(4), st.column_text(5), st.column_text(6), st.column_double(7),
                   st.column_text(8), st.column_text(9), text_or_missing(st, 10),
                   text_or_missing(st, 11), text_or_missing(st, 12), double_or_missing(st, 13),
                   st.column_int(14)});
  }
  return table;
}

io::ResultTable query_campaigns(db::Store& store, const RunFilter& filter,
                                const QueryLimits& limits) {
  const SqlWhere where = run_with_analysis_where(filter);
  db::Statement st(store.database(),
                   "SELECT s.campaign_id, substr(s.campaign_uuid, 1, 8), s.campaign, s.rig_kind, "
                   "s.status, s.status_reason, s.runs, s.runs_complete, s.runs_skipped, "
                   "s.attempts, s.attempts_failed, s.attempts_interrupted, s.created_at, "
                   "s.ended_at FROM v_campaign_summary AS s WHERE EXISTS (SELECT 1 FROM runs AS r "
                   "JOIN campaigns AS c ON c.id = r.campaign_id WHERE r.campaign_id = "
                   "s.campaign_id AND " +
                       where.sql + ")" + order_and_limit("s.campaign_id", limits));
  bind_all(st, where);
  io::ResultTable table({{"campaign_id", 0},
                         {"uuid"},
                         {"campaign"},
                         {"rig"},
                         {"status"},
                         {"reason"},
                         {"runs", 0},
                         {"complete", 0},
                         {"skipped", 0},
                         {"attempts", 0},
                         {"failed", 0},
                         {"interrupted", 0},
                         {"created_at"},
                         {"ended_at"}});
  while (st.step()) {
    table.add_row({st.column_int(0), st.column_text(1), st.column_text(2), st.column_text(3),
                   st.column_text(4), st.column_text(5), st.column_int(6), st.column_int(7),
                   st.column_int(8), st.column_int(9), st.column_int(10), st.column_int(11),
                   st.column_text(12), text_or_missing(st, 13)});
  }
  return table;
}

io::ResultTable query_results(db::Store& store, const RunFilter& filter,
                              const std::vector<std::string>& extra_metrics,
                              const QueryLimits& limits) {
  for (const std::string& m : extra_metrics) require_metric_name(store, "--metric", m);
  for (const MetricCondition& m : filter.metrics) require_metric_name(store, "--where", m.metric);
  const SqlWhere runs = run_where(filter);
  const SqlWhere analyses = analysis_where(filter);
  std::string sql =
      "SELECT r.run_number, c.name, r.campaign_run_number, r.attempt, r.name, r.rate_dps, "
      "r.module_serial, r.module_firmware, a.id, a.estimator, a.init_mode";
  // The headline columns come from analysis_headlines (one row per analysis, schema 5); extra
  // metrics are looked up by name, a bound parameter.
  for (const MetricColumn& m : kResultColumns) sql += ", h." + std::string(m.metric);
  for (std::size_t i = 0; i < extra_metrics.size(); ++i) {
    sql += ", (SELECT value FROM metrics WHERE analysis_id = a.id AND name = ?)";
  }
  sql += " FROM runs AS r " + std::string(runs_campaigns_join(filter)) +
         " campaigns AS c ON c.id = r.campaign_id JOIN analyses AS a ON "
         "a.run_id = r.id LEFT JOIN analysis_headlines AS h ON h.analysis_id = a.id WHERE " +
         runs.sql + " AND " + std::string(kNewestAnalysisSql) + " AND " + analyses.sql;
  sql += " ORDER BY r.run_number" + std::string(limits.newest_first ? " DESC" : "") +
         ", a.estimator, a.init_mode";
  if (limits.limit) sql += " LIMIT " + std::to_string(std::max<std::int64_t>(0, *limits.limit));
  db::Statement st(store.database(), sql);
  int next = 1;
  for (const std::string& m : extra_metrics) st.bind_text(next++, m);
  next = bind_all(st, runs, next);
  bind_all(st, analyses, next);

  std::vector<io::Column> columns = {{"run", 0},      {"campaign"},    {"slot", 0}, {"attempt", 0},
                                     {"name"},        {"rate_dps", 1}, {"module"},  {"firmware"},
                                     {"analysis", 0}, {"estimator"},   {"init"}};
  for (const MetricColumn& m : kResultColumns)
    columns.push_back({std::string(m.column), m.precision});
  for (const std::string& m : extra_metrics) columns.push_back({m, 4});
  io::ResultTable table(std::move(columns));
  const int metric_count = static_cast<int>(std::size(kResultColumns) + extra_metrics.size());
  while (st.step()) {
    std::vector<io::Cell> row = {
        st.column_int(0),  st.column_text(1),   st.column_int(2),       st.column_int(3),
        st.column_text(4), st.column_double(5), text_or_missing(st, 6), text_or_missing(st, 7),
        st.column_int(8),  st.column_text(9),   st.column_text(10)};
    for (int i = 0; i < metric_count; ++i) row.push_back(double_or_missing(st, 11 + i));
    table.add_row(std::move(row));
  }
  return table;
}

RunDetail query_run(db::Store& store, std::string_view spec) {
  const db::RunRecord run = analysis::resolve_run(store, spec);
  RunDetail d;
  d.title = analysis::describe_run(run);
  const std::optional<db::CampaignRecord> campaign = store.campaign(run.campaign_id);
  auto field = [&](std::string name, io::Cell value) {
    d.fields.add_row({std::move(name), value});
  };
  auto text = [](const std::string& s) -> io::Cell {
    if (s.empty()) return std::monostate{};
    return s;
  };
  field("run", run.run_number);
  field("uuid", run.uuid);
  field("campaign", campaign ? campaign->name + " (#" + std::to_string(campaign->id) + ", " +
                                   campaign->uuid.substr(0, 8) + ")"
                             : std::string("?"));
  field("sequence", campaign ? text(campaign->sequence_path) : io::Cell{});
  field("slot", run.campaign_run_number);
  field("attempt", run.attempt);
  field("name", run.name);
  field("kind", std::string(db::to_string(run.kind)));
  field("rate_dps", run.rate_dps);
  field("record_s", run.record_s);
  field("status", std::string(db::to_string(run.status)));
  field("exit_reason", text(run.exit_reason));
  if (const auto damaged = exchange::damaged_recording(run)) {
    field("recording_damaged", exchange::damaged_label(*damaged));
  }
  field("turntable", text(run.devices.turntable_id));
  field("turntable_firmware", text(run.devices.turntable_firmware));
  field("module_serial", text(run.devices.module_serial));
  field("module_firmware", text(run.devices.module_firmware));
  field("sensor_firmware", text(run.devices.sensor_firmware));
  field("seed", run.seed ? io::Cell(static_cast<std::int64_t>(*run.seed)) : io::Cell{});
  field("created_at", run.created_at);
  field("started_at", run.started_at ? io::Cell(*run.started_at) : io::Cell{});
  field("ended_at", run.ended_at ? io::Cell(*run.ended_at) : io::Cell{});
  {
    db::Statement st(store.database(),
                     "SELECT size_bytes, printf('%08x', crc32), file_name, source, "
                     "pruned_at IS NOT NULL FROM recordings WHERE run_id = ?");
    st.bind_int(1, run.id);
    if (st.step()) {
      field("recording", st.column_text(2) + " (" + st.column_text(3) + ", " +
                             std::to_string(st.column_int(0)) + " bytes, crc32 " +
                             st.column_text(1) + (st.column_int(4) ? ", pruned" : "") + ")");
    }
  }
  {
    db::Statement st(store.database(),
                     "SELECT method, flags, sample_count, max_deviation_deg FROM truth WHERE "
                     "run_id = ? ORDER BY id DESC LIMIT 1");
    st.bind_int(1, run.id);
    if (st.step()) {
      field("truth", st.column_text(0) + ", " + std::to_string(st.column_int(2)) +
                         " samples, flags " + st.column_text(1));
      field("truth_max_deviation_deg", double_or_missing(st, 3));
    }
  }
  {
    db::Statement st(store.database(),
                     "SELECT wall_time, kind, reason FROM run_events WHERE run_id = ? ORDER BY id");
    st.bind_int(1, run.id);
    while (st.step()) d.events.add_row({st.column_text(0), st.column_text(1), st.column_text(2)});
  }
  for (const db::CalibrationRecord& c : store.load_calibrations(run.id)) {
    d.calibrations.add_row(
        {c.id, c.kind, c.method, std::string(db::to_string(c.status)), c.value.dump()});
  }
  {
    db::Statement st(store.database(),
                     "SELECT a.id, a.estimator, a.init_mode, substr(a.params_fingerprint, 1, 12), "
                     "a.metric_count, (SELECT value FROM metrics WHERE analysis_id = a.id AND "
                     "name = 'total_error_rmse_deg'), a.created_at FROM analyses AS a WHERE "
                     "a.run_id = ? ORDER BY a.id");
    st.bind_int(1, run.id);
    while (st.step()) {
      d.analyses.add_row({st.column_int(0), st.column_text(1), st.column_text(2), st.column_text(3),
                          st.column_int(4), double_or_missing(st, 5), st.column_text(6)});
    }
  }
  return d;
}

io::ResultTable metric_catalogue() {
  est::RunMetrics m;
  m.gyro_bias_rmse_rad_s = Vec3::Zero();
  m.settling_time_s = 0.0;
  m.container_acceleration = est::ContainerAccelerationError{};
  io::ResultTable table({{"metric"}, {"unit"}});
  for (const db::MetricValue& v : db::metric_rows(m)) table.add_row({v.name, v.unit});
  // Analyses against an attitude truth (rig import --truth in BROAD's layout).
  for (const db::MetricValue& v : analysis::orientation_metric_rows({})) {
    table.add_row({v.name, v.unit});
  }
  return table;
}

void require_metric_name(db::Store& store, std::string_view option, std::string_view name) {
  static const std::vector<std::string> known = program_metric_names();
  if (std::find(known.begin(), known.end(), name) != known.end()) return;
  db::Statement st(store.database(), "SELECT 1 FROM metrics WHERE name = ? LIMIT 1");
  st.bind_text(1, name);
  if (st.step()) return;
  std::string close;
  for (const std::string& k : known) {
    const bool shares_start =
        k.substr(0, 4) == name.substr(0, std::min<std::size_t>(4, name.size()));
    if (shares_start) close += (close.empty() ? "" : ", ") + k;
  }
  throw UsageError(std::string(option) + " '" + std::string(name) + "': no such metric" +
                   (close.empty() ? std::string(" (rig query metrics lists them)")
                                  : " (did you mean one of: " + close + "?)"));
}

}  // namespace imurig::results
