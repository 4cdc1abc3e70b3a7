#include "estimators/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "estimators/quaternion.hpp"

namespace imurig::est {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Accumulates a mean square; rmse() is NaN for an empty window.
struct MeanSquare {
  double sum = 0.0;
  std::size_t count = 0;
  void add(double value) {
    sum += value * value;
    ++count;
  }
  double rmse() const { return count == 0 ? kNaN : std::sqrt(sum / static_cast<double>(count)); }
};

void check_aligned(std::span<const TruthSample> truth, std::span<const EstimateSample> estimates) {
  if (truth.empty()) throw std::invalid_argument("metrics: no truth samples");
  if (truth.size() != estimates.size()) {
    throw std::invalid_argument("metrics: " + std::to_string(truth.size()) + " truth samples but " +
                                std::to_string(estimates.size()) + " estimates");
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].t_ns != estimates[i].t_ns) {
      throw std::invalid_argument("metrics: sample " + std::to_string(i) + ": truth at " +
                                  std::to_string(truth[i].t_ns) + " ns, estimate at " +
                                  std::to_string(estimates[i].t_ns) + " ns");
    }
  }
}

void check_options(const MetricsOptions& o) {
  auto require = [](bool ok, const char* field, double value) {
    if (!ok) {
      throw std::invalid_argument(std::string("MetricsOptions.") + field +
                                  " is invalid: " + std::to_string(value));
    }
  };
  require(std::isfinite(o.late_window_start_s) && o.late_window_start_s >= 0.0,
          "late_window_start_s", o.late_window_start_s);
  require(std::isfinite(o.settling_threshold_deg) && o.settling_threshold_deg > 0.0,
          "settling_threshold_deg", o.settling_threshold_deg);
  require(std::isfinite(o.motion_rate_threshold_rad_s) && o.motion_rate_threshold_rad_s >= 0.0,
          "motion_rate_threshold_rad_s", o.motion_rate_threshold_rad_s);
}

bool in_motion(const TruthSample& truth, const MetricsOptions& options) {
  return truth.in_motion || std::abs(truth.table_rate_rad_s) > options.motion_rate_threshold_rad_s;
}

}  // namespace

double wrap_angle(double angle_rad) {
  return std::remainder(angle_rad, 2.0 * kPi);
}

AttitudeErrorAngles attitude_error_angles(const Quat& q_true, const Quat& q_est) {
  const Quat e = q_est * q_true.conjugate();
  const double twist = std::sqrt(e.w() * e.w() + e.z() * e.z());
  const double swing = std::sqrt(e.x() * e.x() + e.y() * e.y());
  AttitudeErrorAngles out;
  out.total_rad = attitude_angle(q_true, q_est);
  out.heading_rad = 2.0 * std::atan2(std::abs(e.z()), std::abs(e.w()));
  out.inclination_rad = 2.0 * std::atan2(swing, twist);
  return out;
}

std::vector<ErrorSample> attitude_error_series(std::span<const TruthSample> truth,
                                               std::span<const EstimateSample> estimates,
                                               const MetricsOptions& options) {
  check_options(options);
  check_aligned(truth, estimates);
  std::vector<ErrorSample> series;
  series.reserve(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const AttitudeErrorAngles angles = attitude_error_angles(truth[i].q_wb, estimates[i].q_wb);
    const Vec3 euler_true = euler_zyx(truth[i].q_wb);
    const Vec3 euler_est = euler_zyx(estimates[i].q_wb);
    ErrorSample s;
    s.t_ns = truth[i].t_ns;
    s.total_deg = angles.total_rad * kRadToDeg;
    s.heading_deg = angles.heading_rad * kRadToDeg;
    s.inclination_deg = angles.inclination_rad * kRadToDeg;
    s.yaw_error_deg = wrap_angle(euler_est.x() - euler_true.x()) * kRadToDeg;
    s.pitch_error_deg = wrap_angle(euler_est.y() - euler_true.y()) * kRadToDeg;
    s.in_motion = in_motion(truth[i], options);
    series.push_back(s);
  }
  return series;
}

Settling settling_time(std::span<const ErrorSample> series, double threshold_deg) {
  Settling out;
  std::size_t end = series.size();  // index of the last in-motion sample
  for (std::size_t i = series.size(); i-- > 0;) {
    if (series[i].in_motion) {
      end = i;
      break;
    }
  }
  if (end == series.size()) return out;  // kNoMotion
  out.motion_end_ns = series[end].t_ns;

  // The last sample after the motion whose error is not below the threshold; the record is
  // settled from the sample after it on.
  std::size_t last_bad = end;
  bool any_bad = false;
  for (std::size_t i = series.size(); i-- > end + 1;) {
    if (!(series[i].total_deg < threshold_deg)) {  // NaN counts as not settled
      last_bad = i;
      any_bad = true;
      break;
    }
  }
  if (!any_bad) {
    out.status = SettlingStatus::kSettled;
    out.settling_time_s = 0.0;
    return out;
  }
  if (last_bad + 1 >= series.size()) {
    out.status = SettlingStatus::kNeverSettled;
    return out;
  }
  out.status = SettlingStatus::kSettled;
  out.settling_time_s = ns_to_s(series[last_bad + 1].t_ns - out.motion_end_ns);
  return out;
}

ContainerAccelerationError container_acceleration_error(std::span<const TriadSample> acc,
                                                        std::span<const Vec3> true_acc_world_mps2,
                                                        std::span<const EstimateSample> estimates) {
  if (acc.size() != true_acc_world_mps2.size()) {
    throw std::invalid_argument("container_acceleration_error: " + std::to_string(acc.size()) +
                                " accelerometer samples but " +
                                std::to_string(true_acc_world_mps2.size()) + " true accelerations");
  }
  MeanSquare axis[3];
  MeanSquare norm;
  std::size_t e = 0;  // first estimate after the current accelerometer time
  for (std::size_t i = 0; i < acc.size(); ++i) {
    while (e < estimates.size() && estimates[e].t_ns <= acc[i].t_ns) ++e;
    if (e == 0) continue;  // before the first estimate
    // f_B = Rᵀ(a_W − g_W), so the world acceleration is R·f_B + g_W (paper eq. 1).
    const Vec3 a_est = estimates[e - 1].q_wb * acc[i].v + gravity_world();
    const Vec3 error = a_est - true_acc_world_mps2[i];
    for (int k = 0; k < 3; ++k) axis[k].add(error[k]);
    norm.add(error.norm());
  }
  ContainerAccelerationError out;
  out.rmse_mps2 = Vec3(axis[0].rmse(), axis[1].rmse(), axis[2].rmse());
  out.norm_rmse_mps2 = norm.rmse();
  out.samples = norm.count;
  return out;
}

RunMetrics compute_run_metrics(std::span<const TruthSample> truth,
                               std::span<const EstimateSample> estimates,
                               const MetricsOptions& options) {
  const std::vector<ErrorSample> series = attitude_error_series(truth, estimates, options);

  RunMetrics m;
  m.samples = truth.size();
  const double late_start_ns = options.late_window_start_s * 1e9;
  const std::int64_t t_first = truth.front().t_ns;

  MeanSquare quat[4];
  MeanSquare bias[3];
  bool all_bias = true;
  MeanSquare total[3], heading[3], inclination[3];  // [whole, motion, late]
  MeanSquare yaw, pitch;
  double max_total = 0.0;

  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Quat q_est = same_hemisphere(estimates[i].q_wb, truth[i].q_wb);
    quat[0].add(q_est.w() - truth[i].q_wb.w());
    quat[1].add(q_est.x() - truth[i].q_wb.x());
    quat[2].add(q_est.y() - truth[i].q_wb.y());
    quat[3].add(q_est.z() - truth[i].q_wb.z());

    if (truth[i].gyro_bias_rad_s) {
      const Vec3 d = estimates[i].gyro_bias - *truth[i].gyro_bias_rad_s;
      for (int k = 0; k < 3; ++k) bias[k].add(d[k]);
    } else {
      all_bias = false;
    }

    const ErrorSample& s = series[i];
    const bool late = static_cast<double>(truth[i].t_ns - t_first) > late_start_ns;  // "t > 60 s"
    const bool windows[3] = {true, s.in_motion, late};
    for (int w = 0; w < 3; ++w) {
      if (!windows[w]) continue;
      total[w].add(s.total_deg);
      heading[w].add(s.heading_deg);
      inclination[w].add(s.inclination_deg);
    }
    yaw.add(s.yaw_error_deg);
    pitch.add(s.pitch_error_deg);
    max_total = std::max(max_total, s.total_deg);
  }

  m.motion_samples = total[1].count;
  m.late_samples = total[2].count;
  m.quat_component_rmse_wxyz =
      Eigen::Vector4d(quat[0].rmse(), quat[1].rmse(), quat[2].rmse(), quat[3].rmse());
  if (all_bias) m.gyro_bias_rmse_rad_s = Vec3(bias[0].rmse(), bias[1].rmse(), bias[2].rmse());

  m.total_error_rmse_deg = total[0].rmse();
  m.total_error_motion_rmse_deg = total[1].rmse();
  m.total_error_late_rmse_deg = total[2].rmse();
  m.heading_error_rmse_deg = heading[0].rmse();
  m.heading_error_motion_rmse_deg = heading[1].rmse();
  m.heading_error_late_rmse_deg = heading[2].rmse();
  m.inclination_error_rmse_deg = inclination[0].rmse();
  m.inclination_error_motion_rmse_deg = inclination[1].rmse();
  m.inclination_error_late_rmse_deg = inclination[2].rmse();
  m.total_error_max_deg = max_total;
  m.total_error_final_deg = series.back().total_deg;
  m.yaw_error_rmse_deg = yaw.rmse();
  m.pitch_error_rmse_deg = pitch.rmse();

  const Settling settling = settling_time(series, options.settling_threshold_deg);
  m.settling_status = settling.status;
  m.settling_time_s = settling.settling_time_s;
  m.motion_end_time_s =
      settling.status == SettlingStatus::kNoMotion ? kNaN : ns_to_s(settling.motion_end_ns);
  return m;
}

RunMetrics compute_run_metrics(std::span<const TruthSample> truth,
                               std::span<const EstimateSample> estimates,
                               std::span<const TriadSample> acc,
                               std::span<const Vec3> true_acc_world_mps2,
                               const MetricsOptions& options) {
  RunMetrics m = compute_run_metrics(truth, estimates, options);
  m.container_acceleration = container_acceleration_error(acc, true_acc_world_mps2, estimates);
  return m;
}

void mark_motion(std::span<TruthSample> truth, std::span<const MotionInterval> intervals) {
  for (TruthSample& sample : truth) {
    for (const MotionInterval& interval : intervals) {
      if (sample.t_ns >= interval.start_ns && sample.t_ns <= interval.end_ns) {
        sample.in_motion = true;
        break;
      }
    }
  }
}

}  // namespace imurig::est
