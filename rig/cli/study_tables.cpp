#include "rig/cli/study_tables.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace imurig::cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double bias_rmse_dps(const est::RunMetrics& m, int axis) {
  return m.gyro_bias_rmse_rad_s ? (*m.gyro_bias_rmse_rad_s)[axis] * kRadToDeg : kNaN;
}

std::string settling_text(const est::RunMetrics& m) {
  switch (m.settling_status) {
    case est::SettlingStatus::kSettled:
      return "";
    case est::SettlingStatus::kNeverSettled:
      return "never";
    case est::SettlingStatus::kNoMotion:
      return "no motion";
  }
  return "";
}

io::Cell settling_cell(const est::RunMetrics& m) {
  if (m.settling_time_s) return *m.settling_time_s;
  return settling_text(m);
}

std::vector<io::Cell> key_cells(const analysis::StudyRow& r) {
  return {static_cast<std::int64_t>(r.scenario.id), r.scenario.rate_dps,
          static_cast<std::int64_t>(r.seed), r.estimator, std::string(analysis::to_string(r.init))};
}

std::vector<io::Column> key_columns() {
  return {{"scenario"}, {"rate_dps", 0}, {"seed"}, {"estimator"}, {"init"}};
}

double acc_rmse(const est::RunMetrics& m) {
  return m.container_acceleration ? m.container_acceleration->norm_rmse_mps2 : kNaN;
}

}  // namespace

io::ResultTable paper_table(const std::vector<analysis::StudyRow>& rows) {
  std::vector<io::Column> columns = key_columns();
  for (const char* name : {"qw", "qx", "qy", "qz", "bx", "by", "bz"}) {
    columns.push_back({std::string(name) + "x100", 2});
  }
  io::ResultTable table(columns);
  for (const analysis::StudyRow& r : rows) {
    std::vector<io::Cell> cells = key_cells(r);
    for (int i = 0; i < 4; ++i) cells.emplace_back(100.0 * r.metrics.quat_component_rmse_wxyz[i]);
    for (int i = 0; i < 3; ++i)
      cells.push_back(io::number_or_missing(100.0 * bias_rmse_dps(r.metrics, i)));
    table.add_row(std::move(cells));
  }
  return table;
}

io::ResultTable metrics_table(const std::vector<analysis::StudyRow>& rows) {
  std::vector<io::Column> columns = key_columns();
  for (const char* name :
       {"total", "heading", "incl", "total_mot", "head_mot", "incl_mot", "total_gt60", "final"}) {
    columns.push_back({std::string(name) + "_deg", 3});
  }
  columns.push_back({"settle_s", 1});
  columns.push_back({"acc_mps2", 3});
  io::ResultTable table(columns);
  for (const analysis::StudyRow& r : rows) {
    const est::RunMetrics& m = r.metrics;
    std::vector<io::Cell> cells = key_cells(r);
    for (double v : {m.total_error_rmse_deg, m.heading_error_rmse_deg, m.inclination_error_rmse_deg,
                     m.total_error_motion_rmse_deg, m.heading_error_motion_rmse_deg,
                     m.inclination_error_motion_rmse_deg, m.total_error_late_rmse_deg,
                     m.total_error_final_deg}) {
      cells.push_back(io::number_or_missing(v));
    }
    cells.push_back(settling_cell(m));
    cells.push_back(io::number_or_missing(acc_rmse(m)));
    table.add_row(std::move(cells));
  }
  return table;
}

io::ResultTable full_table(const std::vector<analysis::StudyRow>& rows) {
  std::vector<io::Column> columns = key_columns();
  columns.insert(columns.begin() + 2, io::Column{"revolutions", 0});
  for (const char* name : {"rmse_qw",
                           "rmse_qx",
                           "rmse_qy",
                           "rmse_qz",
                           "rmse_bias_x_dps",
                           "rmse_bias_y_dps",
                           "rmse_bias_z_dps",
                           "total_rmse_deg",
                           "heading_rmse_deg",
                           "inclination_rmse_deg",
                           "total_motion_rmse_deg",
                           "heading_motion_rmse_deg",
                           "inclination_motion_rmse_deg",
                           "total_late_rmse_deg",
                           "heading_late_rmse_deg",
                           "inclination_late_rmse_deg",
                           "total_max_deg",
                           "total_final_deg",
                           "yaw_rmse_deg",
                           "pitch_rmse_deg",
                           "settling_s",
                           "settling",
                           "container_acc_rmse_mps2",
                           "hard_iron_x_uT",
                           "hard_iron_y_uT",
                           "acc_rejected",
                           "mag_rejected",
                           "gyro_saturated",
                           "flags"}) {
    columns.push_back({name, 6});
  }
  io::ResultTable table(columns);
  for (const analysis::StudyRow& r : rows) {
    const est::RunMetrics& m = r.metrics;
    std::vector<io::Cell> cells = key_cells(r);
    cells.insert(cells.begin() + 2, r.scenario.revolutions);
    for (int i = 0; i < 4; ++i) cells.emplace_back(m.quat_component_rmse_wxyz[i]);
    for (int i = 0; i < 3; ++i) cells.push_back(io::number_or_missing(bias_rmse_dps(m, i)));
    for (double v :
         {m.total_error_rmse_deg, m.heading_error_rmse_deg, m.inclination_error_rmse_deg,
          m.total_error_motion_rmse_deg, m.heading_error_motion_rmse_deg,
          m.inclination_error_motion_rmse_deg, m.total_error_late_rmse_deg,
          m.heading_error_late_rmse_deg, m.inclination_error_late_rmse_deg, m.total_error_max_deg,
          m.total_error_final_deg, m.yaw_error_rmse_deg, m.pitch_error_rmse_deg}) {
      cells.push_back(io::number_or_missing(v));
    }
    cells.push_back(m.settling_time_s ? io::Cell(*m.settling_time_s) : io::Cell());
    cells.push_back(m.settling_time_s ? std::string("settled") : settling_text(m));
    cells.push_back(io::number_or_missing(acc_rmse(m)));
    cells.emplace_back(r.hard_iron.offset_uT.x());
    cells.emplace_back(r.hard_iron.offset_uT.y());
    cells.emplace_back(static_cast<std::int64_t>(r.diagnostics.rejected_acc));
    cells.emplace_back(static_cast<std::int64_t>(r.diagnostics.rejected_mag));
    cells.emplace_back(static_cast<std::int64_t>(r.diagnostics.saturated_gyr));
    cells.emplace_back(static_cast<std::int64_t>(r.diagnostics.sticky_flags));
    table.add_row(std::move(cells));
  }
  return table;
}

}  // namespace imurig::cli
