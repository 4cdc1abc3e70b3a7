#include "rig/report/run_tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rig/exchange/damaged_run.hpp"
#include "rig/io/float_format.hpp"

namespace imurig::report {
namespace {

std::string opt_text(const std::optional<std::string>& s) {
  return s ? *s : "-";
}

// Six significant digits for a person (the table rate read back is 90.00005722045898 °/s).
std::string number(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "-";
}

double json_number(const nlohmann::json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_number()) return j[key].get<double>();
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> run_metadata(const RunReportData& d) {
  const db::RunRecord& r = d.run;
  std::vector<std::pair<std::string, std::string>> rows = {
      {"run number", std::to_string(r.run_number)},
      {"uuid", r.uuid},
      {"name", r.name},
      {"kind", std::string(db::to_string(r.kind))},
      {"status", std::string(db::to_string(r.status))},
      {"exit reason", r.exit_reason.empty() ? "-" : r.exit_reason},
      {"slot / attempt", std::to_string(r.campaign_run_number) + " / " + std::to_string(r.attempt)},
      {"rate [deg/s]", number(r.rate_dps)},
      {"revolutions", r.revolutions ? number(*r.revolutions) : "-"},
      {"record length [s]", number(r.record_s)},
      {"seed", r.seed ? std::to_string(*r.seed) : "-"},
      {"created / started / ended",
       r.created_at + " / " + opt_text(r.started_at) + " / " + opt_text(r.ended_at)},
      {"module serial / firmware",
       (r.devices.module_serial.empty() ? "-" : r.devices.module_serial) + " / " +
           (r.devices.module_firmware.empty() ? "-" : r.devices.module_firmware)},
      {"turntable / firmware",
       (r.devices.turntable_id.empty() ? "-" : r.devices.turntable_id) + " / " +
           (r.devices.turntable_firmware.empty() ? "-" : r.devices.turntable_firmware)},
  };
  if (const auto damaged = exchange::damaged_recording(r)) {
    rows.emplace_back("recording damaged", exchange::damaged_label(*damaged));
  }
  if (d.campaign) {
    rows.emplace_back("campaign", d.campaign->name + " (" + d.campaign->uuid + ", " +
                                      std::string(db::to_string(d.campaign->rig_kind)) + ")");
  }
  if (d.recording) {
    rows.emplace_back("recording", d.recording->file_name + ", " +
                                       std::to_string(d.recording->size_bytes) + " B, CRC-32 " +
                                       std::to_string(d.recording->crc32) + ", " +
                                       std::string(db::to_string(d.recording->source)) +
                                       (d.recording->pruned ? " (pruned)" : ""));
  }
  if (d.decoded) {
    rows.emplace_back("samples (gyr / acc / mag)",
                      std::to_string(d.decoded->imu.gyr.size()) + " / " +
                          std::to_string(d.decoded->imu.acc.size()) + " / " +
                          std::to_string(d.decoded->imu.mag.size()));
  }
  if (d.truth) {
    std::string flags;
    for (const std::string& f : d.truth->flags) flags += (flags.empty() ? "" : ", ") + f;
    rows.emplace_back("truth", d.truth->method + ", " + std::to_string(d.truth->sample_count) +
                                   " samples, max rate " + number(d.truth->max_rate_dps) +
                                   " deg/s" + (flags.empty() ? "" : ", flags: " + flags));
  }
  return rows;
}

std::string calibration_heading(const db::CalibrationRecord& c) {
  return label_and_unit(c.kind).first + ": " + c.method + ", " +
         std::string(db::to_string(c.status)) + ", " + c.created_at;
}

std::vector<Field> calibration_fields(const db::CalibrationRecord& c) {
  std::vector<Field> fields = json_fields(c.value);
  for (Field& f : json_fields(c.quality, "quality")) {
    f.label = "quality · " + f.label;
    fields.push_back(std::move(f));
  }
  return fields;
}

io::ResultTable noise_model_table(std::span<const db::NoiseModelRecord> models) {
  io::ResultTable t({{"sensor"}, {"method"}, {"created"}});
  for (const db::NoiseModelRecord& m : models) t.add_row({m.sensor, m.method, m.created_at});
  return t;
}

namespace {

std::string source_text(const EstimatorSeries& s) {
  std::string source = s.estimates.empty() ? "none" : std::string(to_string(s.source));
  if (s.recomputed_matches)
    source += *s.recomputed_matches ? " (metrics equal)" : " (metrics differ)";
  return source;
}

}  // namespace

io::ResultTable paper_metrics_table(std::span<const EstimatorSeries> series) {
  io::ResultTable t({{"estimator"},
                     {"init"},
                     {"analysis"},
                     {"q_w RMSE", 4},
                     {"q_x RMSE", 4},
                     {"q_y RMSE", 4},
                     {"q_z RMSE", 4}});
  for (const EstimatorSeries& s : series) {
    const est::RunMetrics& m = s.stored_metrics;
    t.add_row({s.analysis.estimator, s.analysis.init_mode, s.analysis.id,
               io::number_or_missing(m.quat_component_rmse_wxyz[0]),
               io::number_or_missing(m.quat_component_rmse_wxyz[1]),
               io::number_or_missing(m.quat_component_rmse_wxyz[2]),
               io::number_or_missing(m.quat_component_rmse_wxyz[3])});
  }
  return t;
}

io::ResultTable our_metrics_table(std::span<const EstimatorSeries> series) {
  io::ResultTable t({{"estimator"},
                     {"init"},
                     {"total [°]", 2},
                     {"total, motion [°]", 2},
                     {"total, late [°]", 2},
                     {"heading, motion [°]", 2},
                     {"inclination, motion [°]", 2},
                     {"yaw [°]", 2},
                     {"pitch [°]", 2},
                     {"settling [s]", 1},
                     {"container acc. [m/s²]", 3},
                     {"estimates"}});
  for (const EstimatorSeries& s : series) {
    const est::RunMetrics& m = s.stored_metrics;
    t.add_row(
        {s.analysis.estimator, s.analysis.init_mode, io::number_or_missing(m.total_error_rmse_deg),
         io::number_or_missing(m.total_error_motion_rmse_deg),
         io::number_or_missing(m.total_error_late_rmse_deg),
         io::number_or_missing(m.heading_error_motion_rmse_deg),
         io::number_or_missing(m.inclination_error_motion_rmse_deg),
         io::number_or_missing(m.yaw_error_rmse_deg), io::number_or_missing(m.pitch_error_rmse_deg),
         m.settling_time_s ? io::Cell(*m.settling_time_s) : io::Cell(),
         m.container_acceleration ? io::number_or_missing(m.container_acceleration->norm_rmse_mps2)
                                  : io::Cell(),
         source_text(s)});
  }
  return t;
}

std::vector<OptionGroup> option_groups(std::span<const EstimatorSeries> series) {
  std::vector<OptionGroup> groups;
  for (const EstimatorSeries& s : series) {
    const std::string who = s.analysis.estimator + "/" + s.analysis.init_mode;
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const OptionGroup& g) { return g.options == s.analysis.options; });
    if (it == groups.end()) {
      groups.push_back({{who}, s.analysis.options});
    } else {
      it->used_by.push_back(who);
    }
  }
  return groups;
}

analysis::HardIronEstimate stored_hard_iron(std::span<const db::CalibrationRecord> calibrations) {
  analysis::HardIronEstimate h;
  h.reason = "no hard-iron calibration stored";
  for (const db::CalibrationRecord& c : calibrations) {
    if (c.kind != "mag_hard_iron") continue;
    h = analysis::HardIronEstimate{};
    const nlohmann::json& v = c.value;
    if (v.contains("offset_uT") && v["offset_uT"].is_array() && v["offset_uT"].size() == 3) {
      h.offset_uT = Vec3(v["offset_uT"][0].get<double>(), v["offset_uT"][1].get<double>(),
                         v["offset_uT"][2].get<double>());
    }
    h.radius_uT = json_number(v, "radius_uT");
    h.applied = v.value("applied", false) && std::isfinite(h.radius_uT);
    h.reason = c.quality.is_object() ? c.quality.value("reason", std::string()) : std::string();
    if (!h.applied && h.reason.empty()) h.reason = "fit not applied";
  }
  return h;
}

}  // namespace imurig::report
