// What every ESKF shares as an AttitudeEstimator: its Params, its State (nominal state,
// covariance and filter memory, so a checkpoint resumes bit-exactly) and its Diagnostics, with
// the accessors of the interface. The filters (eskf, eskf-adaptive, eskf-lever) add only their
// constructor, reset and measurement updates.
#pragma once

#include <optional>

#include "estimators/diagnostics.hpp"
#include "estimators/eskf_common.hpp"
#include "estimators/estimator.hpp"

namespace imurig::est {

template <int N, typename ParamsT>
class EskfFilter : public AttitudeEstimator {
 public:
  using Params = ParamsT;
  using State = EskfStateT<N>;
  using Covariance = Eigen::Matrix<double, N, N>;

  Quat attitude() const noexcept override { return state_.q_wb; }
  Vec3 gyro_bias() const noexcept override { return state_.gyro_bias; }
  const Diagnostics& diagnostics() const noexcept override { return diag_; }
  std::optional<Mat3> attitude_covariance() const noexcept override {
    return Mat3(state_.covariance.template topLeftCorner<3, 3>());
  }
  std::optional<Mat3> gyro_bias_covariance() const noexcept override {
    return Mat3(state_.covariance.template block<3, 3>(3, 3));
  }

  /// Restarts at q_wb and the bias with the prior covariance; clears memory and diagnostics.
  void reset(const Quat& q_wb, const Vec3& gyro_bias_rad_s) noexcept override {
    state_ = State{};
    state_.q_wb = q_wb.normalized();
    state_.gyro_bias = gyro_bias_rad_s;
    state_.memory.bias_prior = gyro_bias_rad_s;
    state_.covariance = p_init_;
    diag_ = Diagnostics{};
  }

  const Params& params() const noexcept { return params_; }
  State state() const noexcept { return state_; }
  void set_state(const State& s) noexcept { state_ = s; }
  /// Full covariance of the error state [δθ, δb] (N = 6) or [δθ, δb, δr] (N = 9).
  const Covariance& covariance() const noexcept { return state_.covariance; }

 protected:
  /// Validates the parameters (throws std::invalid_argument naming the field).
  explicit EskfFilter(const Params& params) : params_(params) { params_.validate(); }

  Params params_;
  Covariance p_init_;  // covariance after reset(): the priors of Params
  State state_;
  Diagnostics diag_;
};

}  // namespace imurig::est
