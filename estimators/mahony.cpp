#include "estimators/mahony.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

#include "estimators/plausibility.hpp"
#include "estimators/qmethod.hpp"
#include "estimators/quaternion.hpp"

namespace imurig::est {
namespace {

constexpr double kMahonyZeroRelTol =
    1e-12;  // a measurement below 1e-12 × its expected norm is zero
constexpr double kMahonyParallelSinTol = 1e-6;  // as in the q-method

void require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("MahonyParams.") + field + ": " + what);
}

bool positive_finite(double v) {
  return std::isfinite(v) && v > 0.0;
}

// Shortest rotation q with R(q) u = v for unit u, v: q ∝ [1 + u·v, u × v] (half-angle form,
// continuous up to the antiparallel case). For u ≈ −v any axis ⊥ u is optimal: the rotation by π
// about it gives 2 q_w q_v = 0, i.e. no correction, which is the honest answer at that singular
// point (only noise lets the filter escape it; docs/estimators.md, "Initialisation").
Quat shortest_rotation(const Vec3& u, const Vec3& v) {
  const Eigen::Vector4d q(1.0 + u.dot(v), u.cross(v).x(), u.cross(v).y(), u.cross(v).z());
  const double n = q.norm();
  if (n > 1e-9) return Quat(q(0) / n, q(1) / n, q(2) / n, q(3) / n);
  Eigen::Index k = 0;
  u.cwiseAbs().minCoeff(&k);
  const Vec3 axis = u.cross(Vec3::Unit(k)).normalized();
  return Quat(0.0, axis.x(), axis.y(), axis.z());
}

std::uint32_t flag_for(QMethodStatus s) {
  switch (s) {
    case QMethodStatus::kNonFinite:
      return kFlagNonFinite;
    case QMethodStatus::kZeroVector:
      return kFlagZeroVector;
    default:
      return kFlagDegenerateVectors;
  }
}

}  // namespace

void MahonyParams::validate() const {
  require(positive_finite(kp), "kp", "must be finite and > 0");
  require(std::isfinite(ki) && ki >= 0.0, "ki", "must be finite and >= 0");
  require(b0_world_uT.allFinite() && b0_world_uT.norm() > 0.0, "b0_world_uT",
          "must be finite and non-zero");
  require(b0_world_uT.normalized().cross(Vec3::UnitZ()).norm() >= kMahonyParallelSinTol,
          "b0_world_uT", "is parallel to gravity: heading would be unobservable");
  require(positive_finite(acc_sigma_mps2), "acc_sigma_mps2", "must be finite and > 0");
  require(positive_finite(mag_sigma_uT), "mag_sigma_uT", "must be finite and > 0");
  require(positive_finite(gyro_range_rad_s), "gyro_range_rad_s", "must be finite and > 0");
  require(positive_finite(mag_timeout_s), "mag_timeout_s", "must be finite and > 0");
  require(positive_finite(max_dt_s), "max_dt_s", "must be finite and > 0");
}

void bind_params(MahonyParams& params, ParamBinder& binder) {
  binder.bind("kp", params.kp, "proportional gain k_p, 1/s (paper: 3.6)");
  binder.bind("ki", params.ki, "integral (gyro-bias) gain k_I, 1/s^2 (paper: 0.2)");
  binder.bind("b0", params.b0_world_uT, "Earth magnetic field in NED x,y,z, uT (direction used)");
  binder.bind("acc_sigma", params.acc_sigma_mps2,
              "per-sample accelerometer sigma, m/s^2 (q-method weight 1/(sigma/g)^2)");
  binder.bind("mag_sigma", params.mag_sigma_uT,
              "per-sample magnetometer sigma, uT (q-method weight 1/(sigma/|B0|)^2)");
  binder.bind("gyro_range", params.gyro_range_rad_s,
              "gyro range, rad/s: axes at or beyond it are clipped and flagged");
  binder.bind("mag_timeout", params.mag_timeout_s,
              "seconds without magnetometer before the tilt-only accelerometer correction");
  binder.bind("max_dt", params.max_dt_s, "longest accepted gyro step, s");
}

MahonyFilter::MahonyFilter(MahonyVariant variant, const MahonyParams& params)
    : variant_(variant), params_(params) {
  params_.validate();
  r_mag_ = params_.b0_world_uT.normalized();
  // Weights a_i = 1/σ_i² of the NORMALISED vectors (docs/estimators.md, "q-method"): σ/g and
  // σ/‖B0‖.
  const double s_acc = params_.acc_sigma_mps2 / kGravity;
  const double s_mag = params_.mag_sigma_uT / params_.b0_world_uT.norm();
  w_acc_ = 1.0 / (s_acc * s_acc);
  w_mag_ = 1.0 / (s_mag * s_mag);
}

std::string_view MahonyFilter::name() const noexcept {
  return variant_ == MahonyVariant::kDirect ? "dcf" : "pcf";
}

Vec3 MahonyFilter::correction_rate() const noexcept {
  return 2.0 * params_.kp * state_.q_err.w() * state_.q_err.vec();
}

void MahonyFilter::hold_correction(const Quat& q_err) noexcept {
  state_.q_err = q_err.normalized();
  state_.correction_age_s = 0.0;
}

void MahonyFilter::update_gyr(const Eigen::Vector3d& gyr_rad_s, double dt_s) noexcept {
  diag_.last_flags = 0;
  if (!gyr_rad_s.allFinite()) {
    diag_.raise(kFlagNonFinite);
    ++diag_.rejected_gyr;
    return;
  }
  if (!plausible_gyr(gyr_rad_s)) {
    diag_.raise(kFlagImplausible);
    ++diag_.rejected_gyr;
    return;
  }
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || dt_s > params_.max_dt_s) {
    diag_.raise(kFlagBadTimeStep);
    ++diag_.rejected_gyr;
    return;
  }
  // A saturated axis reads the range, not the true rate: clip (the register does the same) and
  // keep integrating, since dropping the step would lose even more of the rotation.
  Vec3 gyr = gyr_rad_s;
  bool saturated = false;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(gyr[i]) >= params_.gyro_range_rad_s) {
      gyr[i] = std::copysign(params_.gyro_range_rad_s, gyr[i]);
      saturated = true;
    }
  }
  if (saturated) {
    diag_.raise(kFlagGyroSaturated);
    ++diag_.saturated_gyr;
  }

  const Quat& q_err = state_.q_err;
  const Vec3 rate = gyr - state_.gyro_bias;
  // DCF: the rate rotated by R(q̃) (body form of Mahony's R_y-rotated rate); PCF: as measured.
  Vec3 omega = variant_ == MahonyVariant::kDirect ? Vec3(q_err * rate) : rate;
  omega += correction_rate();
  state_.q_wb = integrate_body_rate(state_.q_wb, omega, dt_s);  // q̂ ⊗ Exp(ω dt), renormalised
  state_.gyro_bias -= (2.0 * params_.ki * q_err.w() * dt_s) * q_err.vec();
  state_.gyro_bias =
      state_.gyro_bias.cwiseMax(-params_.gyro_range_rad_s).cwiseMin(params_.gyro_range_rad_s);

  state_.correction_age_s += dt_s;
  state_.time_since_mag_s += dt_s;
  if (state_.correction_age_s > params_.mag_timeout_s) {
    // Neither sensor has refreshed the correction: stop applying a stale error.
    state_.q_err = Quat::Identity();
  }
  ++diag_.gyr_samples;
}

void MahonyFilter::update_acc(const Eigen::Vector3d& acc_mps2) noexcept {
  diag_.last_flags = 0;
  if (!acc_mps2.allFinite()) {
    diag_.raise(kFlagNonFinite);
    ++diag_.rejected_acc;
    return;
  }
  if (!plausible_acc(acc_mps2)) {
    diag_.raise(kFlagImplausible);
    ++diag_.rejected_acc;
    return;
  }
  const double norm = acc_mps2.norm();
  if (!(norm > kMahonyZeroRelTol * kGravity)) {
    diag_.raise(kFlagZeroVector);
    ++diag_.rejected_acc;
    return;
  }
  state_.last_acc = acc_mps2;
  state_.has_acc = true;
  ++diag_.acc_samples;
  if (state_.time_since_mag_s <= params_.mag_timeout_s) return;  // used at the next mag sample

  // Tilt-only correction: q̃ takes the measured direction â onto the predicted −R̂ᵀe3, so that
  // q_m = q̂ ⊗ q̃ predicts the measured gravity (−R(q_m)ᵀe3 = R(q̃)ᵀ(−R̂ᵀe3) = â).
  const Vec3 measured = acc_mps2 / norm;
  const Vec3 predicted = -(state_.q_wb.conjugate() * Vec3::UnitZ());
  hold_correction(shortest_rotation(measured, predicted));
}

void MahonyFilter::update_mag(const Eigen::Vector3d& mag_uT) noexcept {
  diag_.last_flags = 0;
  if (!mag_uT.allFinite()) {
    diag_.raise(kFlagNonFinite);
    ++diag_.rejected_mag;
    return;
  }
  if (!plausible_mag(mag_uT)) {
    diag_.raise(kFlagImplausible);
    ++diag_.rejected_mag;
    return;
  }
  if (!(mag_uT.norm() > kMahonyZeroRelTol * params_.b0_world_uT.norm())) {
    diag_.raise(kFlagZeroVector);
    ++diag_.rejected_mag;
    return;
  }
  if (!state_.has_acc) {
    diag_.raise(kFlagNoAccelerometer);
    ++diag_.rejected_mag;
    return;
  }
  // q_m from the two-vector q-method, b_i = R_bw r_i with r_acc = −e3 and r_mag = B0/‖B0‖.
  const QMethodResult qm =
      two_vector_attitude({state_.last_acc, -Vec3::UnitZ(), w_acc_}, {mag_uT, r_mag_, w_mag_});
  if (qm.status != QMethodStatus::kOk) {
    diag_.raise(flag_for(qm.status));
    ++diag_.rejected_mag;
    return;
  }
  hold_correction(state_.q_wb.conjugate() * qm.q_wb);  // q̃ = q̂⁻¹ ⊗ q_m
  state_.time_since_mag_s = 0.0;
  ++diag_.mag_samples;
}

void MahonyFilter::reset(const Quat& q_wb, const Eigen::Vector3d& gyro_bias_rad_s) noexcept {
  state_ = MahonyState{};
  diag_ = Diagnostics{};
  if (q_wb.coeffs().allFinite() && q_wb.norm() > 0.0) {
    state_.q_wb = q_wb.normalized();
  } else {
    diag_.raise(kFlagNonFinite);  // keeps the identity
  }
  if (gyro_bias_rad_s.allFinite()) {
    state_.gyro_bias = gyro_bias_rad_s;
  } else {
    diag_.raise(kFlagNonFinite);  // keeps zero
  }
}

void MahonyFilter::set_state(const MahonyState& state) {
  auto check_quat = [](const Quat& q, const char* field) {
    if (!q.coeffs().allFinite() || q.norm() == 0.0) {
      throw std::invalid_argument(std::string("MahonyState.") + field +
                                  ": must be finite and non-zero");
    }
  };
  check_quat(state.q_wb, "q_wb");
  check_quat(state.q_err, "q_err");
  if (!state.gyro_bias.allFinite()) {
    throw std::invalid_argument("MahonyState.gyro_bias: must be finite");
  }
  if (!state.last_acc.allFinite()) {
    throw std::invalid_argument("MahonyState.last_acc: must be finite");
  }
  if (!std::isfinite(state.correction_age_s) || state.correction_age_s < 0.0) {
    throw std::invalid_argument("MahonyState.correction_age_s: must be finite and >= 0");
  }
  if (std::isnan(state.time_since_mag_s) || state.time_since_mag_s < 0.0) {
    throw std::invalid_argument("MahonyState.time_since_mag_s: must be >= 0 (infinity allowed)");
  }
  state_ = state;
  state_.q_wb.normalize();
  state_.q_err.normalize();
}

}  // namespace imurig::est
