#include "db/metric_rows.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace imurig::db {
namespace {

constexpr std::array<const char*, 4> kQuatAxes = {"w", "x", "y", "z"};
constexpr std::array<const char*, 3> kBodyAxes = {"x", "y", "z"};
// Container-frame acceleration is in the NED world frame.
constexpr std::array<const char*, 3> kWorldAxes = {"n", "e", "d"};

// Scalar metrics of RunMetrics that are always present, with their units (settling_status, an
// enum, is written separately).
struct ScalarField {
  const char* name;
  double est::RunMetrics::*field;
  const char* unit;
};
constexpr std::array<ScalarField, 14> kScalars = {{
    {"total_error_rmse_deg", &est::RunMetrics::total_error_rmse_deg, "deg"},
    {"total_error_motion_rmse_deg", &est::RunMetrics::total_error_motion_rmse_deg, "deg"},
    {"total_error_late_rmse_deg", &est::RunMetrics::total_error_late_rmse_deg, "deg"},
    {"heading_error_rmse_deg", &est::RunMetrics::heading_error_rmse_deg, "deg"},
    {"heading_error_motion_rmse_deg", &est::RunMetrics::heading_error_motion_rmse_deg, "deg"},
    {"heading_error_late_rmse_deg", &est::RunMetrics::heading_error_late_rmse_deg, "deg"},
    {"inclination_error_rmse_deg", &est::RunMetrics::inclination_error_rmse_deg, "deg"},
    {"inclination_error_motion_rmse_deg", &est::RunMetrics::inclination_error_motion_rmse_deg,
     "deg"},
    {"inclination_error_late_rmse_deg", &est::RunMetrics::inclination_error_late_rmse_deg, "deg"},
    {"total_error_max_deg", &est::RunMetrics::total_error_max_deg, "deg"},
    {"total_error_final_deg", &est::RunMetrics::total_error_final_deg, "deg"},
    {"yaw_error_rmse_deg", &est::RunMetrics::yaw_error_rmse_deg, "deg"},
    {"pitch_error_rmse_deg", &est::RunMetrics::pitch_error_rmse_deg, "deg"},
    {"motion_end_time_s", &est::RunMetrics::motion_end_time_s, "s"},
}};

double settling_code(est::SettlingStatus s) {
  switch (s) {
    case est::SettlingStatus::kSettled:
      return 0.0;
    case est::SettlingStatus::kNeverSettled:
      return 1.0;
    case est::SettlingStatus::kNoMotion:
      return 2.0;
  }
  return 2.0;
}

est::SettlingStatus settling_from_code(double code) {
  if (code == 0.0) return est::SettlingStatus::kSettled;
  if (code == 1.0) return est::SettlingStatus::kNeverSettled;
  if (code == 2.0) return est::SettlingStatus::kNoMotion;
  throw std::invalid_argument(fmt::format("metric settling_status: unknown code {}", code));
}

class RowIndex {
 public:
  explicit RowIndex(std::span<const MetricValue> rows) : rows_(rows) {}
  const MetricValue* find(std::string_view name) const {
    for (const auto& r : rows_) {
      if (r.name == name) return &r;
    }
    return nullptr;
  }
  double required(std::string_view name) const {
    const MetricValue* r = find(name);
    if (r == nullptr) {
      throw std::invalid_argument(fmt::format("stored metrics lack '{}'", name));
    }
    return r->value;
  }
  std::size_t count(std::string_view name) const {
    const double v = required(name);
    if (!(v >= 0.0) || v != std::floor(v)) {
      throw std::invalid_argument(fmt::format("metric '{}' = {} is not a count", name, v));
    }
    return static_cast<std::size_t>(v);
  }

 private:
  std::span<const MetricValue> rows_;
};

}  // namespace

std::vector<MetricValue> metric_rows(const est::RunMetrics& m) {
  std::vector<MetricValue> rows;
  rows.reserve(40);
  auto add = [&rows](std::string name, double value, const char* unit) {
    rows.push_back({std::move(name), value, unit});
  };
  add("samples", static_cast<double>(m.samples), "count");
  add("motion_samples", static_cast<double>(m.motion_samples), "count");
  add("late_samples", static_cast<double>(m.late_samples), "count");
  for (int i = 0; i < 4; ++i) {
    add(fmt::format("q_rmse_{}", kQuatAxes[i]), m.quat_component_rmse_wxyz(i), "1");
  }
  if (m.gyro_bias_rmse_rad_s) {
    for (int i = 0; i < 3; ++i) {
      add(fmt::format("gyro_bias_rmse_{}", kBodyAxes[i]), (*m.gyro_bias_rmse_rad_s)(i), "rad/s");
    }
  }
  for (const ScalarField& f : kScalars) {
    add(f.name, m.*(f.field), f.unit);
  }
  add("settling_status", settling_code(m.settling_status), "enum");
  if (m.settling_time_s) add("settling_time_s", *m.settling_time_s, "s");
  if (m.container_acceleration) {
    const auto& c = *m.container_acceleration;
    for (int i = 0; i < 3; ++i) {
      add(fmt::format("container_acc_rmse_{}", kWorldAxes[i]), c.rmse_mps2(i), "m/s^2");
    }
    add("container_acc_norm_rmse", c.norm_rmse_mps2, "m/s^2");
    add("container_acc_samples", static_cast<double>(c.samples), "count");
  }
  return rows;
}

est::RunMetrics run_metrics_from_rows(std::span<const MetricValue> rows) {
  const RowIndex idx(rows);
  est::RunMetrics m;
  m.samples = idx.count("samples");
  m.motion_samples = idx.count("motion_samples");
  m.late_samples = idx.count("late_samples");
  for (int i = 0; i < 4; ++i) {
    m.quat_component_rmse_wxyz(i) = idx.required(fmt::format("q_rmse_{}", kQuatAxes[i]));
  }
  if (idx.find("gyro_bias_rmse_x") != nullptr) {
    Vec3 b;
    for (int i = 0; i < 3; ++i) b(i) = idx.required(fmt::format("gyro_bias_rmse_{}", kBodyAxes[i]));
    m.gyro_bias_rmse_rad_s = b;
  }
  for (const ScalarField& f : kScalars) {
    m.*(f.field) = idx.required(f.name);
  }
  m.settling_status = settling_from_code(idx.required("settling_status"));
  if (const MetricValue* r = idx.find("settling_time_s")) m.settling_time_s = r->value;
  if (idx.find("container_acc_samples") != nullptr) {
    est::ContainerAccelerationError c;
    for (int i = 0; i < 3; ++i) {
      c.rmse_mps2(i) = idx.required(fmt::format("container_acc_rmse_{}", kWorldAxes[i]));
    }
    c.norm_rmse_mps2 = idx.required("container_acc_norm_rmse");
    c.samples = idx.count("container_acc_samples");
    m.container_acceleration = c;
  }
  return m;
}

std::vector<std::string> flag_names(std::uint32_t flags) {
  static constexpr std::array<std::pair<std::uint32_t, const char*>, 14> kNames = {{
      {est::kFlagNonFinite, "non_finite"},
      {est::kFlagZeroVector, "zero_vector"},
      {est::kFlagBadTimeStep, "bad_time_step"},
      {est::kFlagGyroSaturated, "gyro_saturated"},
      {est::kFlagDegenerateVectors, "degenerate_vectors"},
      {est::kFlagNoAccelerometer, "no_accelerometer"},
      {est::kFlagAccDeweighted, "acc_deweighted"},
      {est::kFlagAccRejected, "acc_rejected"},
      {est::kFlagMagRejected, "mag_rejected"},
      {est::kFlagCovarianceRepaired, "covariance_repaired"},
      {est::kFlagReinitialised, "reinitialised"},
      {est::kFlagAttitudeInflated, "attitude_inflated"},
      {est::kFlagImplausible, "implausible"},
      {est::kFlagGap, "gap"},
  }};
  std::vector<std::string> names;
  std::uint32_t known = 0;
  for (const auto& [bit, name] : kNames) {
    known |= bit;
    if ((flags & bit) != 0) names.emplace_back(name);
  }
  // Flags added to diagnostics.hpp later still show up, by bit number.
  for (int bit = 0; bit < 32; ++bit) {
    const std::uint32_t mask = 1u << bit;
    if ((flags & mask) != 0 && (known & mask) == 0) names.push_back(fmt::format("bit{}", bit));
  }
  return names;
}

nlohmann::json diagnostics_json(const est::Diagnostics& d) {
  return nlohmann::json{
      {"gyr_samples", d.gyr_samples},     {"acc_samples", d.acc_samples},
      {"mag_samples", d.mag_samples},     {"rejected_gyr", d.rejected_gyr},
      {"rejected_acc", d.rejected_acc},   {"rejected_mag", d.rejected_mag},
      {"saturated_gyr", d.saturated_gyr}, {"last_flags", d.last_flags},
      {"sticky_flags", d.sticky_flags},   {"sticky_flag_names", flag_names(d.sticky_flags)}};
}

}  // namespace imurig::db
