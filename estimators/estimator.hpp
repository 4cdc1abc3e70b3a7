// The one interface every attitude estimator implements, so a pipeline can run them side by side
// on the same recording (VQF-style per-sensor update calls, ../docs/estimators.md).
#pragma once

#include <optional>
#include <string_view>

#include "estimators/diagnostics.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

class AttitudeEstimator {
 public:
  virtual ~AttitudeEstimator() = default;

  /// Registry name: "dcf", "pcf", "eskf", "eskf-adaptive", "eskf-lever".
  virtual std::string_view name() const noexcept = 0;

  /// Propagates the state over dt seconds with the measured body rate (rad/s, sensor frame)
  /// held constant over the step. dt ≤ 0 or non-finite input is rejected and flagged.
  virtual void update_gyr(const Eigen::Vector3d& gyr_rad_s, double dt_s) noexcept = 0;

  /// Accelerometer specific force (m/s², sensor frame), applied at the current state time.
  virtual void update_acc(const Eigen::Vector3d& acc_mps2) noexcept = 0;

  /// Magnetometer field (µT, sensor frame, hard iron removed), at the current state time.
  virtual void update_mag(const Eigen::Vector3d& mag_uT) noexcept = 0;

  /// Current attitude q_wb (body → NED world), unit norm.
  virtual Quat attitude() const noexcept = 0;

  /// Current gyro-bias estimate (rad/s, sensor frame).
  virtual Eigen::Vector3d gyro_bias() const noexcept = 0;

  /// Restarts from the given attitude and bias (initialisation, replay). Clears diagnostics.
  virtual void reset(const Quat& q_wb, const Eigen::Vector3d& gyro_bias_rad_s) noexcept = 0;

  virtual const Diagnostics& diagnostics() const noexcept = 0;

  /// 3×3 covariance of the local attitude error δθ (rad²) for filters that carry one.
  virtual std::optional<Mat3> attitude_covariance() const noexcept { return std::nullopt; }
  /// 3×3 covariance of the gyro-bias error (rad²/s²) for filters that carry one.
  virtual std::optional<Mat3> gyro_bias_covariance() const noexcept { return std::nullopt; }
};

}  // namespace imurig::est
