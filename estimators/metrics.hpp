// Error metrics of one estimator run against the truth (docs/estimators.md, "Metrics"): the paper's
// per-component RMSEs (Table 5), the total attitude error and its heading/inclination split over
// three windows, yaw/pitch error series, settling time after the motion, and the container-frame
// acceleration of the paper's Fig. 7. Angles are reported in degrees (this is an edge of the
// system: results go to reports and the database), rates in rad/s.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "estimators/recording.hpp"
#include "estimators/replay.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

/// Truth at one estimate timestamp.
struct TruthSample {
  std::int64_t t_ns = 0;
  Quat q_wb = Quat::Identity();         // true body → NED world attitude
  std::optional<Vec3> gyro_bias_rad_s;  // true gyro bias when known (simulation)
  double table_rate_rad_s = 0.0;        // |table (or body) rate|, 0 at rest
  bool in_motion = false;               // alternative to the rate: set when only a flag is known
};

struct MetricsOptions {
  /// Start of the late window "t > 60 s", measured from the first truth sample's time. Reported
  /// because q0 = identity is 180° from a chip-up truth (docs/estimators.md, "Initialisation"): the
  /// first minute shows how the filter escapes, the late window how it tracks.
  double late_window_start_s = 60.0;
  /// Total error below which the attitude counts as settled (settling time).
  double settling_threshold_deg = 1.0;
  /// A sample is in motion when TruthSample::in_motion is set or the table rate exceeds this.
  double motion_rate_threshold_rad_s = 0.1 * kDegToRad;
};

/// Attitude error split (rad). With e = q_est ⊗ q_true⁻¹ (world frame): heading is the twist of e
/// about the world z axis, 2·atan2(|e_z|, |e_w|); inclination the remaining swing,
/// 2·acos(√(e_w² + e_z²)), evaluated as 2·atan2(√(e_x² + e_y²), √(e_w² + e_z²)) (equal for a unit
/// e, and exact near zero where acos loses half the digits). total = attitude_angle(q_true, q_est).
struct AttitudeErrorAngles {
  double total_rad = 0.0;
  double heading_rad = 0.0;
  double inclination_rad = 0.0;
};
AttitudeErrorAngles attitude_error_angles(const Quat& q_true, const Quat& q_est);

/// Wraps an angle (rad) into [−π, π].
double wrap_angle(double angle_rad);

/// Per-sample error series, for plots (the paper's Figs. 6 and 9) and the settling time.
struct ErrorSample {
  std::int64_t t_ns = 0;
  double total_deg = 0.0;
  double heading_deg = 0.0;
  double inclination_deg = 0.0;
  double yaw_error_deg = 0.0;    // ZYX yaw of the estimate minus that of the truth, wrapped ±180°
  double pitch_error_deg = 0.0;  // ZYX pitch difference, wrapped ±180°
  bool in_motion = false;
};

/// The error series. Throws std::invalid_argument when truth and estimates differ in length or
/// in any timestamp (the metrics compare samples at the same times; the index is named).
std::vector<ErrorSample> attitude_error_series(std::span<const TruthSample> truth,
                                               std::span<const EstimateSample> estimates,
                                               const MetricsOptions& options = {});

enum class SettlingStatus {
  kSettled,       // settling_time_s holds the time from the end of motion
  kNeverSettled,  // the error is still above the threshold at the last sample
  kNoMotion,      // the record has no motion, so there is no end of motion to measure from
};

struct Settling {
  SettlingStatus status = SettlingStatus::kNoMotion;
  std::optional<double> settling_time_s;  // set only when kSettled
  std::int64_t motion_end_ns = 0;         // time of the last in-motion sample (when there is one)
};

/// Settling time: from the last in-motion sample (the table rate returns to zero) until the total
/// error falls below threshold_deg and stays below for the rest of the record. 0 when the error is
/// already below at every sample after the motion.
Settling settling_time(std::span<const ErrorSample> series, double threshold_deg);

/// RMSE of the estimated container-frame acceleration R(q_est)·f_B + g_W against the true world
/// acceleration (centripetal + tangential), the paper's Fig. 7.
struct ContainerAccelerationError {
  Vec3 rmse_mps2 = Vec3::Zero();  // per world axis (NED)
  double norm_rmse_mps2 = 0.0;    // √(mean ‖a_est − a_true‖²)
  std::size_t samples = 0;        // accelerometer samples with an estimate at or before them
};

/// `true_acc_world_mps2[i]` is the true world acceleration at `acc[i].t_ns`. The estimate used at
/// an accelerometer time is the estimate with the same t_ns if present, else the nearest previous
/// one; accelerometer samples before the first estimate are skipped. Throws std::invalid_argument
/// when the two accelerometer spans differ in length. RMSEs are NaN when no sample qualifies.
ContainerAccelerationError container_acceleration_error(std::span<const TriadSample> acc,
                                                        std::span<const Vec3> true_acc_world_mps2,
                                                        std::span<const EstimateSample> estimates);

/// Every metric of one run. RMSEs over a window without samples are NaN.
struct RunMetrics {
  std::size_t samples = 0;
  std::size_t motion_samples = 0;
  std::size_t late_samples = 0;  // samples with t − t_first > late_window_start_s

  /// The paper's Table 5: RMSE of each quaternion component [w, x, y, z] (unitless; the paper's
  /// table appears scaled ×100) after putting the estimate in the truth's hemisphere.
  Eigen::Vector4d quat_component_rmse_wxyz = Eigen::Vector4d::Zero();
  /// RMSE of each gyro-bias component; set when every truth sample carries the true bias.
  std::optional<Vec3> gyro_bias_rmse_rad_s;

  double total_error_rmse_deg = 0.0;
  double total_error_motion_rmse_deg = 0.0;
  double total_error_late_rmse_deg = 0.0;
  double heading_error_rmse_deg = 0.0;
  double heading_error_motion_rmse_deg = 0.0;
  double heading_error_late_rmse_deg = 0.0;
  double inclination_error_rmse_deg = 0.0;
  double inclination_error_motion_rmse_deg = 0.0;
  double inclination_error_late_rmse_deg = 0.0;
  double total_error_max_deg = 0.0;
  double total_error_final_deg = 0.0;  // at the last sample: did the filter return to rest?

  double yaw_error_rmse_deg = 0.0;    // whole record, wrapped errors
  double pitch_error_rmse_deg = 0.0;  // whole record

  SettlingStatus settling_status = SettlingStatus::kNoMotion;
  std::optional<double> settling_time_s;  // empty unless settled ("never" or no motion)
  double motion_end_time_s = 0.0;         // last in-motion sample (truth clock); NaN without motion

  std::optional<ContainerAccelerationError> container_acceleration;
};

/// All metrics except the container-frame acceleration. Throws std::invalid_argument for empty
/// input, mismatched timestamps or an invalid option (named).
RunMetrics compute_run_metrics(std::span<const TruthSample> truth,
                               std::span<const EstimateSample> estimates,
                               const MetricsOptions& options = {});

/// All metrics including the container-frame acceleration (see container_acceleration_error).
RunMetrics compute_run_metrics(std::span<const TruthSample> truth,
                               std::span<const EstimateSample> estimates,
                               std::span<const TriadSample> acc,
                               std::span<const Vec3> true_acc_world_mps2,
                               const MetricsOptions& options = {});

/// Sets TruthSample::in_motion for every sample inside one of the intervals (inclusive), e.g.
/// from detect_motion() on recordings whose truth has no rate.
void mark_motion(std::span<TruthSample> truth, std::span<const MotionInterval> intervals);

}  // namespace imurig::est
