#include "estimators/eskf_common.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "estimators/qmethod.hpp"

namespace imurig::est {

Vec3 eskf_default_gyro_noise() {
  const Vec3 n = paper_noise().gyro_white;
  return (n.array().square() + kGyroLsbRadS * kGyroLsbRadS * kImuSamplePeriodS / 12.0)
      .sqrt()
      .matrix();
}

double eskf_default_acc_sigma() {
  return per_sample_sigma(paper_noise().acc_white, kImuSamplePeriodS, kAccLsbMps2).maxCoeff();
}

double eskf_default_mag_sigma() {
  const double n = paper_noise().mag_white_uT;
  return std::sqrt(n * n + kMagLsbUt * kMagLsbUt / 12.0);
}

namespace {

[[noreturn]] void fail(std::string_view filter, std::string_view field, std::string_view what) {
  throw std::invalid_argument(std::string(filter) + " parameter '" + std::string(field) + "' " +
                              std::string(what));
}

void require_positive(std::string_view filter, std::string_view field, double v) {
  if (!(std::isfinite(v) && v > 0.0)) fail(filter, field, "must be finite and > 0");
}

void require_positive(std::string_view filter, std::string_view field, const Vec3& v) {
  if (!(v.allFinite() && (v.array() > 0.0).all())) {
    fail(filter, field, "must be finite and > 0 on every axis");
  }
}

void require_non_negative(std::string_view filter, std::string_view field, const Vec3& v) {
  if (!(v.allFinite() && (v.array() >= 0.0).all())) {
    fail(filter, field, "must be finite and ≥ 0 on every axis");
  }
}

}  // namespace

void EskfBaseParams::validate_base(std::string_view filter) const {
  require_positive(filter, "gyro_noise", gyro_noise);
  require_non_negative(filter, "gyro_bias_walk", gyro_bias_walk);
  require_positive(filter, "acc_sigma", acc_sigma);
  require_positive(filter, "mag_sigma", mag_sigma);
  if (!b0.allFinite() || b0.norm() <= 0.0) fail(filter, "b0", "must be a finite, non-zero field");
  require_positive(filter, "init_attitude_sigma", init_attitude_sigma);
  require_positive(filter, "init_bias_sigma", init_bias_sigma);
  require_positive(filter, "gyro_bias_max", gyro_bias_max);
  require_positive(filter, "gyro_range", gyro_range);
  if (!(std::isfinite(gyro_saturation_excess) && gyro_saturation_excess >= 0.0)) {
    fail(filter, "gyro_saturation_excess", "must be finite and ≥ 0");
  }
  if (!(std::isfinite(reset_rate) && reset_rate >= 0.0)) {
    fail(filter, "reset_rate", "must be finite and ≥ 0");
  }
  require_positive(filter, "reset_angle", reset_angle);
  require_positive(filter, "reset_time", reset_time);
  if (!(std::isfinite(reset_norm_tol) && reset_norm_tol >= 0.0 && reset_norm_tol < 1.0)) {
    fail(filter, "reset_norm_tol", "must be in [0, 1)");
  }
}

void bind_base_params(EskfBaseParams& p, ParamBinder& b) {
  b.bind("gyro_noise", p.gyro_noise, "gyro white-noise density per axis, rad/s/sqrt(Hz)");
  b.bind("gyro_bias_walk", p.gyro_bias_walk, "gyro bias random walk per axis, rad/s^2/sqrt(Hz)");
  b.bind("acc_sigma", p.acc_sigma, "per-sample accelerometer white-noise sigma, m/s^2");
  b.bind("mag_sigma", p.mag_sigma, "per-sample magnetometer white-noise sigma, uT");
  b.bind("b0", p.b0, "Earth magnetic field in the NED world frame, uT");
  b.bind("init_attitude_sigma", p.init_attitude_sigma, "initial attitude sigma per axis, rad");
  b.bind("init_bias_sigma", p.init_bias_sigma, "initial gyro-bias sigma per axis, rad/s");
  b.bind("gyro_bias_max", p.gyro_bias_max, "largest gyro bias the filter may estimate, rad/s");
  b.bind("gyro_range", p.gyro_range, "gyro range; at or beyond it an axis is saturated, rad/s");
  b.bind("gyro_saturation_excess", p.gyro_saturation_excess,
         "assumed sigma of the unknown rate beyond the range on a saturated axis, rad/s");
  b.bind("reset_rate", p.reset_rate, "re-initialisation only below this rotation rate, rad/s");
  b.bind("reset_angle", p.reset_angle,
         "accelerometer-vs-predicted gravity angle that counts as inconsistent, rad (>= pi: off)");
  b.bind("reset_time", p.reset_time, "inconsistency duration before re-initialisation, s");
  b.bind("reset_norm_tol", p.reset_norm_tol,
         "re-initialisation only with | |a|/g - 1 | below this fraction");
}

namespace eskf_detail {

bool sanitize_gyro(const Vec3& gyr, double dt, const EskfBaseParams& p, Diagnostics& diag,
                   Vec3& clipped, Vec3& saturation_var) noexcept {
  if (!gyr.allFinite()) {
    diag.raise(kFlagNonFinite);
    ++diag.rejected_gyr;
    return false;
  }
  if (!plausible_gyr(gyr)) {
    diag.raise(kFlagImplausible);
    ++diag.rejected_gyr;
    return false;
  }
  if (!(std::isfinite(dt) && dt > 0.0)) {
    diag.raise(kFlagBadTimeStep);
    ++diag.rejected_gyr;
    return false;
  }
  clipped = gyr;
  saturation_var.setZero();
  bool saturated = false;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(gyr[i]) >= p.gyro_range) {
      clipped[i] = std::copysign(p.gyro_range, gyr[i]);
      saturation_var[i] = p.gyro_saturation_excess * p.gyro_saturation_excess;
      saturated = true;
    }
  }
  if (saturated) {
    diag.raise(kFlagGyroSaturated);
    ++diag.saturated_gyr;
  }
  return true;
}

bool check_vector(const Vec3& v, double bound, Diagnostics& diag,
                  std::uint64_t& rejected) noexcept {
  if (!v.allFinite()) {
    diag.raise(kFlagNonFinite);
    ++rejected;
    return false;
  }
  if (!within_bound(v, bound)) {
    diag.raise(kFlagImplausible);
    ++rejected;
    return false;
  }
  // Inputs are m/s² or µT; one register LSB is ≥ 0.01 of either, so 1e-6 is "no vector".
  if (v.norm() < 1e-6) {
    diag.raise(kFlagZeroVector);
    ++rejected;
    return false;
  }
  return true;
}

Quat tilt_to(const Quat& q_wb, const Vec3& acc_dir) noexcept {
  // Want −R'ᵀe3 = â with R' = R Exp(δθ): Exp(−δθ) h = â, so −δθ is the rotation taking h to â.
  const Vec3 h = eskf_models::gravity_direction(q_wb);
  Vec3 axis = h.cross(acc_dir);
  const double s = axis.norm();
  const double angle = std::atan2(s, h.dot(acc_dir));
  if (s < 1e-9) {
    if (angle < 1.0) return q_wb;
    // Antipodal: any axis perpendicular to h; take the body axis least aligned with it.
    Vec3 e = Vec3::Zero();
    int i = 0;
    h.cwiseAbs().minCoeff(&i);
    e[i] = 1.0;
    axis = h.cross(e).normalized();
  } else {
    axis /= s;
  }
  return (q_wb * quat_exp(-angle * axis)).normalized();
}

void record_acc(EskfMemory& m, const Vec3& acc) noexcept {
  m.acc_norm = acc.norm();
  m.acc_dir = acc / m.acc_norm;
  m.acc_time_s = m.time_s;
  m.have_acc = true;
}

void record_mag(EskfMemory& m, const Vec3& mag) noexcept {
  m.mag_dir = mag.normalized();
  m.mag_time_s = m.time_s;
  m.have_mag = true;
}

bool quiet(const EskfMemory& m, const EskfBaseParams& p) noexcept {
  // The measured rate, not the bias-corrected one: a bias estimate corrupted by a wrong attitude
  // (the case this monitor exists for) must not hide that the sensor is at rest.
  return m.have_gyro && m.have_acc && m.rate.norm() < p.reset_rate &&
         std::abs(m.acc_norm / kGravity - 1.0) < p.reset_norm_tol;
}

bool streak_due(InconsistencyStreak& streak, const EskfMemory& m, const EskfBaseParams& p,
                double angle, double angle_var) noexcept {
  const bool far = angle > p.reset_angle && angle * angle > 25.0 * angle_var;
  if (!(far && quiet(m, p))) {
    streak.active = false;
    return false;
  }
  if (!streak.active) {
    streak.active = true;
    streak.since_s = m.time_s;
    return false;
  }
  return m.time_s - streak.since_s >= p.reset_time;
}

bool reinit_attitude(const Quat& q_wb, const EskfMemory& m, const EskfBaseParams& p,
                     const Vec3& b0_unit, Quat& q_new) noexcept {
  constexpr double kMaxAge = 0.5;  // s
  const bool acc_ok = m.have_acc && m.time_s - m.acc_time_s <= kMaxAge;
  const bool mag_ok = m.have_mag && m.time_s - m.mag_time_s <= kMaxAge;
  if (!acc_ok) return false;
  if (mag_ok) {
    const double b0_norm = p.b0.norm();
    const double w_acc = (kGravity / p.acc_sigma) * (kGravity / p.acc_sigma);
    const double w_mag = (b0_norm / p.mag_sigma) * (b0_norm / p.mag_sigma);
    const QMethodResult r = two_vector_attitude(VectorObservation{m.acc_dir, -Vec3::UnitZ(), w_acc},
                                                VectorObservation{m.mag_dir, b0_unit, w_mag});
    if (r.status == QMethodStatus::kOk) {
      q_new = r.q_wb;
      return true;
    }
  }
  q_new = tilt_to(q_wb, m.acc_dir);
  return true;
}

double disturbance_sq(EskfMemory& m, double excess_res, double excess_norm, double tau_s) noexcept {
  // The first sample counts as one time constant old: weight 1 − e⁻¹.
  const double dt = m.have_excess ? std::max(0.0, m.time_s - m.excess_time_s) : tau_s;
  const double a = 1.0 - std::exp(-dt / tau_s);
  m.excess_res += a * (excess_res - m.excess_res);
  m.excess_norm += a * (excess_norm - m.excess_norm);
  m.excess_time_s = m.time_s;
  m.have_excess = true;
  return std::max(0.0, std::max(m.excess_res, m.excess_norm));
}

}  // namespace eskf_detail
}  // namespace imurig::est
