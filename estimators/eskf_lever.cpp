#include "estimators/eskf_lever.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace imurig::est {

void EskfLeverParams::validate() const {
  validate_adaptive("eskf-lever");
  const auto fail = [](std::string_view field, std::string_view what) {
    throw std::invalid_argument("eskf-lever parameter '" + std::string(field) + "' " +
                                std::string(what));
  };
  if (!lever0.allFinite()) fail("lever0", "must be finite");
  if (!(std::isfinite(lever_sigma) && lever_sigma > 0.0)) {
    fail("lever_sigma", "must be finite and > 0");
  }
  if (!(std::isfinite(lever_walk) && lever_walk >= 0.0)) {
    fail("lever_walk", "must be finite and >= 0");
  }
  if (!(std::isfinite(omega_dot_tau) && omega_dot_tau > 0.0)) {
    fail("omega_dot_tau", "must be finite and > 0");
  }
}

void bind_params(EskfLeverParams& p, ParamBinder& b) {
  bind_params(static_cast<EskfAdaptiveParams&>(p), b);
  b.bind("lever0", p.lever0, "prior mean of the lever arm, body frame, m");
  b.bind("lever_sigma", p.lever_sigma, "prior sigma of the lever arm per axis, m");
  b.bind("lever_walk", p.lever_walk, "lever-arm random walk, m/sqrt(s)");
  b.bind("omega_dot_tau", p.omega_dot_tau,
         "time constant of each of the two low-passes smoothing the angular acceleration, s");
}

EskfLever::EskfLever(const Params& params) : EskfFilter(params) {
  b0_unit_ = params_.b0.normalized();
  b0_norm_ = params_.b0.norm();
  b0_heading_ = std::atan2(params_.b0.y(), params_.b0.x());
  b0_horizontal_ = std::hypot(params_.b0.x(), params_.b0.y());
  const double n = params_.gyro_noise.maxCoeff();
  gyro_sample_sigma_ = n / std::sqrt(kImuSamplePeriodS);
  // White rate noise of density N through s/(τs + 1)²: var = N² ∫ω²/(1 + ω²τ²)² dω/2π = N²/(4τ³).
  omega_dot_sigma_ = n / (2.0 * std::pow(params_.omega_dot_tau, 1.5));
  acc_cfg_.gain = params_.acc_deweight_gain;
  acc_cfg_.tau_s = params_.acc_deweight_tau;
  acc_cfg_.sigma_max = params_.acc_sigma_max;
  acc_cfg_.omega_dot_tau = params_.omega_dot_tau;
  acc_cfg_.omega_dot_sigma = omega_dot_sigma_;
  p_init_ = eskf_detail::initial_covariance<9>(params_, params_.lever_sigma);
  reset(Quat::Identity(), Vec3::Zero());
}

void EskfLever::reset(const Quat& q_wb, const Vec3& gyro_bias_rad_s) noexcept {
  EskfFilter::reset(q_wb, gyro_bias_rad_s);
  state_.lever_arm = params_.lever0;
}

void EskfLever::update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept {
  eskf_detail::propagate<9>(state_, diag_, params_, gyr_rad_s, dt_s,
                            params_.lever_walk * params_.lever_walk, params_.omega_dot_tau);
}

void EskfLever::update_acc(const Vec3& acc_mps2) noexcept {
  const double r = state_.lever_arm.norm();
  const double a = 2.0 * state_.memory.omega.norm() * r * gyro_sample_sigma_;
  const double b = r * omega_dot_sigma_;
  const double model_var = params_.acc_sigma * params_.acc_sigma + a * a + b * b;
  eskf_detail::robust_acc_update<9>(state_, diag_, params_, b0_unit_, p_init_, acc_cfg_, model_var,
                                    acc_mps2);
}

void EskfLever::update_mag(const Vec3& mag_uT) noexcept {
  eskf_detail::heading_update<9>(state_, diag_, params_, p_init_, b0_norm_, b0_heading_,
                                 b0_horizontal_, params_.mag_norm_gate, mag_uT);
}

Vec3 EskfLever::angular_acceleration() const noexcept {
  return eskf_detail::gated_omega_dot(state_.memory, acc_cfg_);
}

}  // namespace imurig::est
