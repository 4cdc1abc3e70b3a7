#include "estimators/eskf_adaptive.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imurig::est {

void EskfAdaptiveParams::validate_adaptive(std::string_view filter) const {
  validate_base(filter);
  const auto fail = [&](std::string_view field, std::string_view what) {
    throw std::invalid_argument(std::string(filter) + " parameter '" + std::string(field) + "' " +
                                std::string(what));
  };
  if (!(std::isfinite(acc_deweight_gain) && acc_deweight_gain >= 0.0)) {
    fail("acc_deweight_gain", "must be finite and >= 0");
  }
  if (!(std::isfinite(acc_sigma_max) && acc_sigma_max >= acc_sigma)) {
    fail("acc_sigma_max", "must be finite and >= acc_sigma");
  }
  if (!(std::isfinite(acc_deweight_tau) && acc_deweight_tau > 0.0)) {
    fail("acc_deweight_tau", "must be finite and > 0");
  }
  if (!(std::isfinite(mag_norm_gate) && mag_norm_gate > 0.0)) {
    fail("mag_norm_gate", "must be finite and > 0");
  }
  if (std::hypot(b0.x(), b0.y()) < 1e-3 * b0.norm()) {
    fail("b0", "needs a horizontal component for the heading-only magnetometer update");
  }
}

void bind_params(EskfAdaptiveParams& p, ParamBinder& b) {
  bind_base_params(p, b);
  b.bind("acc_deweight_gain", p.acc_deweight_gain,
         "c in sigma^2 = acc_sigma^2 + (c d)^2, d the acceleration disturbance (dimensionless)");
  b.bind("acc_sigma_max", p.acc_sigma_max, "cap of the inflated accelerometer sigma, m/s^2");
  b.bind("acc_deweight_tau", p.acc_deweight_tau,
         "low-pass time constant of the acceleration disturbance energy, s");
  b.bind("mag_norm_gate", p.mag_norm_gate,
         "magnetometer rejected when | |m| - |B0| | exceeds this fraction of |B0|");
}

EskfAdaptive::EskfAdaptive(const Params& params) : EskfFilter(params) {
  b0_unit_ = params_.b0.normalized();
  b0_norm_ = params_.b0.norm();
  b0_heading_ = std::atan2(params_.b0.y(), params_.b0.x());
  b0_horizontal_ = std::hypot(params_.b0.x(), params_.b0.y());
  acc_cfg_.gain = params_.acc_deweight_gain;
  acc_cfg_.tau_s = params_.acc_deweight_tau;
  acc_cfg_.sigma_max = params_.acc_sigma_max;
  acc_cfg_.omega_dot_tau = 0.0;
  p_init_ = eskf_detail::initial_covariance<6>(params_, 0.0);
  reset(Quat::Identity(), Vec3::Zero());
}

void EskfAdaptive::update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept {
  eskf_detail::propagate<6>(state_, diag_, params_, gyr_rad_s, dt_s, 0.0, 0.0);
}

void EskfAdaptive::update_acc(const Vec3& acc_mps2) noexcept {
  eskf_detail::robust_acc_update<6>(state_, diag_, params_, b0_unit_, p_init_, acc_cfg_,
                                    params_.acc_sigma * params_.acc_sigma, acc_mps2);
}

void EskfAdaptive::update_mag(const Vec3& mag_uT) noexcept {
  eskf_detail::heading_update<6>(state_, diag_, params_, p_init_, b0_norm_, b0_heading_,
                                 b0_horizontal_, params_.mag_norm_gate, mag_uT);
}

double EskfAdaptive::acc_disturbance() const noexcept {
  return std::sqrt(std::max(0.0, std::max(state_.memory.excess_res, state_.memory.excess_norm)));
}

}  // namespace imurig::est
