#include "estimators/eskf.hpp"

#include <limits>

#include <cmath>
#include <stdexcept>

namespace imurig::est {

void EskfParams::validate() const {
  validate_base("eskf");
  if (!(inflate_nis > 0.0)) {
    throw std::invalid_argument("eskf parameter 'inflate_nis' must be > 0 (+inf: off)");
  }
}

void bind_params(EskfParams& p, ParamBinder& binder) {
  bind_base_params(p, binder);
  binder.bind("inflate_nis", p.inflate_nis,
              "at rest, an innovation NIS above this raises the attitude covariance to match "
              "(inf: off)");
}

Eskf::Eskf(const Params& params) : EskfFilter(params) {
  b0_unit_ = params_.b0.normalized();
  b0_heading_ = std::atan2(params_.b0.y(), params_.b0.x());
  acc_var_ = (params_.acc_sigma / kGravity) * (params_.acc_sigma / kGravity);
  const double b0_norm = params_.b0.norm();
  mag_var_ = (params_.mag_sigma / b0_norm) * (params_.mag_sigma / b0_norm);
  p_init_ = eskf_detail::initial_covariance<6>(params_, 0.0);
  reset(Quat::Identity(), Vec3::Zero());
}

void Eskf::update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept {
  eskf_detail::propagate<6>(state_, diag_, params_, gyr_rad_s, dt_s, 0.0, 0.0);
}

void Eskf::update_acc(const Vec3& acc_mps2) noexcept {
  diag_.last_flags = 0;
  if (!eskf_detail::check_vector(acc_mps2, kMaxPlausibleAccMps2, diag_, diag_.rejected_acc)) return;
  eskf_detail::record_acc(state_.memory, acc_mps2);
  if (eskf_detail::check_reinit_acc<6>(state_, diag_, params_, b0_unit_, p_init_)) {
    ++diag_.acc_samples;
    return;
  }
  // H_θ = [h_a]×, H_b = 0, R = (σ_a/g)² I.
  const Vec3 h = eskf_models::gravity_direction(state_.q_wb);
  const Vec3 y = state_.memory.acc_dir - h;  // â − h_a (record_acc normalised it)
  update_acquisition(y);
  if (eskf_detail::kalman_correct(state_, diag_, params_, p_init_,
                                  eskf_detail::direction_measurement<6>(state_.covariance, h, y),
                                  acc_var_, inflation_threshold())) {
    ++diag_.acc_samples;
  } else {
    diag_.raise(kFlagAccRejected);
    ++diag_.rejected_acc;
  }
}

void Eskf::update_mag(const Vec3& mag_uT) noexcept {
  diag_.last_flags = 0;
  if (!eskf_detail::check_vector(mag_uT, kMaxPlausibleMagUt, diag_, diag_.rejected_mag)) return;
  eskf_detail::record_mag(state_.memory, mag_uT);
  if (eskf_detail::check_reinit_mag<6>(state_, diag_, params_, b0_unit_, b0_heading_, p_init_)) {
    ++diag_.mag_samples;
    return;
  }
  const Vec3 m = state_.memory.mag_dir;
  // H_θ = [h_B]×, R = (σ_m/‖B0‖)² I.
  const Vec3 h = eskf_models::field_direction(state_.q_wb, b0_unit_);
  if (eskf_detail::kalman_correct(
          state_, diag_, params_, p_init_,
          eskf_detail::direction_measurement<6>(state_.covariance, h, Vec3(m - h)), mag_var_,
          inflation_threshold())) {
    ++diag_.mag_samples;
  } else {
    diag_.raise(kFlagMagRejected);
    ++diag_.rejected_mag;
  }
}

void Eskf::update_acquisition(const Vec3& acc_residual) noexcept {
  EskfMemory& m = state_.memory;
  if (m.acquired) return;
  // Consistent: the gravity direction within 3 σ of the prediction.
  if (acc_residual.squaredNorm() < 9.0 * acc_var_) {
    if (m.consistent_since_s < 0.0) m.consistent_since_s = m.time_s;
    m.acquired = m.time_s - m.consistent_since_s >= kAcquisitionHoldS;
  } else {
    m.consistent_since_s = -1.0;
  }
}

double Eskf::inflation_threshold() const noexcept {
  return state_.memory.acquired ? std::numeric_limits<double>::infinity() : params_.inflate_nis;
}

}  // namespace imurig::est
