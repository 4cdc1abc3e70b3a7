// Mahony's nonlinear complementary filters on SO(3) in quaternion form (paper eq. (3) and the PCF
// below it; Mahony, Hamel, Pflimlin 2008), with the correction from the two-vector q-method.
//
//   DCF (direct):  q̂̇ = ½ q̂ ⊗ p{R(q̃)(ω_m − b̂) + 2k_p q̃_w q̃_v},   b̂̇ = −2k_I q̃_w q̃_v
//   PCF (passive): q̂̇ = ½ q̂ ⊗ p{ω_m − b̂ + 2k_p q̃_w q̃_v},          b̂̇ = −2k_I q̃_w q̃_v
//   q̃ = q̂⁻¹ ⊗ q_m,  q_m from two_vector_attitude(accelerometer, magnetometer).
//
// Two corrections of the paper's text (docs/estimators.md, "DCF" and "PCF"): the paper prints R̂ in
// the DCF, but Mahony's direct filter, Ṙ̂ = (R_y Ω_y + k_P R̂ ω)_× R̂ (Mahony 2008, direct
// complementary filter), rotates the measured rate by the MEASURED attitude R_y; written in the
// body frame of q̂ that is R(q̃) = R̂ᵀ R_y. This is why the DCF breaks at high rates: the error μ
// of q_m enters the DCF's error dynamics as the extra forcing μ × ω (|ω|·ε: 12° at 270 °/s is ≈
// 57 °/s), so q_m's tilt noise reaches the estimate amplified by √(1 + (|ω|/k_p)²) (derivation in
// test_mahony.cpp). The PCF's printed factor "1/1" is a typo for ½.
//
// Sample timing: update_acc stores the latest accelerometer sample; update_mag computes q_m and
// q̃ and HOLDS the correction (ω_c = 2k_p q̃_w q̃_v, the bias rate −2k_I q̃_w q̃_v and, for the
// DCF, R(q̃)) until the next magnetometer sample. Each update_gyr integrates
//   q̂ ← q̂ ⊗ Exp(ω_total dt),  ω_total = (DCF: R(q̃)(ω − b̂) | PCF: ω − b̂) + ω_c,
//   b̂ ← b̂ + bias_rate · dt.
// 2 q̃_w q̃_v (= sin θ̃ · axis) and R(q̃) are invariant to the sign of q̃, so q_m's sign is free.
//
// No magnetometer: when no magnetometer sample was accepted within mag_timeout_s of integrated
// time (or none ever), update_acc computes a tilt-only q̃, the shortest rotation taking the
// measured accelerometer direction onto the predicted one −R̂ᵀe3 (so q_m = q̂ ⊗ q̃ explains the
// measured gravity and keeps q̂'s heading), and holds it the same way: the heading then only
// integrates the gyro. A held correction older than mag_timeout_s (neither sensor arriving) is
// dropped, so a stale error is never applied indefinitely.
//
// Robustness: update_* never throw and never allocate. Rejected samples are counted and flagged
// (diagnostics.hpp). Each bias axis is kept within ±gyro_range (a bias beyond the range cannot be
// observed; Mahony 2008 bounds b̂ by a projection for the same reason), so with clipped gyro
// input and dt ≤ max_dt_s the state stays finite whatever the input.
#pragma once

#include <cmath>
#include <limits>
#include <string_view>

#include "estimators/diagnostics.hpp"
#include "estimators/estimator.hpp"
#include "estimators/param_binder.hpp"
#include "estimators/sensor_noise.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

enum class MahonyVariant { kDirect, kPassive };

struct MahonyParams {
  double kp = 3.6;                          // proportional gain k_p, 1/s (paper)
  double ki = 0.2;                          // integral gain k_I, 1/s² (paper)
  Vec3 b0_world_uT = Vec3(5.0, 8.0, 18.5);  // Earth field in NED, µT (only its direction is used)
  // Per-sample σ of the accelerometer, m/s²: the paper's white noise at 100 Hz plus rounding.
  double acc_sigma_mps2 =
      per_sample_sigma(paper_noise().acc_white, kImuSamplePeriodS, kAccLsbMps2).maxCoeff();
  // Per-sample σ of the magnetometer, µT: 0.3 µT white plus rounding to 1/16 µT.
  double mag_sigma_uT = std::sqrt(0.3 * 0.3 + kMagLsbUt * kMagLsbUt / 12.0);
  double gyro_range_rad_s = kGyroRangeRadS;  // |ω_i| at or beyond this is clipped and flagged
  double mag_timeout_s = 0.5;  // no magnetometer for this long: tilt-only accelerometer correction
  double max_dt_s = 1.0;       // longer gyro steps are rejected: a rate held that long is no data

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Binds every field to a `--param` key: kp, ki, b0, acc_sigma, mag_sigma, gyro_range,
/// mag_timeout, max_dt.
void bind_params(MahonyParams& params, ParamBinder& binder);

/// Everything the filter evolves: reading it and setting it back reproduces the run exactly.
struct MahonyState {
  Quat q_wb = Quat::Identity();   // attitude estimate q̂
  Vec3 gyro_bias = Vec3::Zero();  // b̂, rad/s
  Quat q_err = Quat::Identity();  // held correction q̃ = q̂⁻¹ ⊗ q_m; identity = no correction
  double correction_age_s = 0.0;  // integrated time since q_err was computed
  double time_since_mag_s = std::numeric_limits<double>::infinity();  // ∞: no magnetometer yet
  Vec3 last_acc = Vec3::Zero();  // latest accepted accelerometer sample, m/s²
  bool has_acc = false;
};

class MahonyFilter final : public AttitudeEstimator {
 public:
  /// Validates params (throws std::invalid_argument); starts at q0 = identity, b̂ = 0 (paper).
  explicit MahonyFilter(MahonyVariant variant, const MahonyParams& params = {});

  std::string_view name() const noexcept override;
  void update_gyr(const Eigen::Vector3d& gyr_rad_s, double dt_s) noexcept override;
  void update_acc(const Eigen::Vector3d& acc_mps2) noexcept override;
  void update_mag(const Eigen::Vector3d& mag_uT) noexcept override;
  Quat attitude() const noexcept override { return state_.q_wb; }
  Eigen::Vector3d gyro_bias() const noexcept override { return state_.gyro_bias; }
  void reset(const Quat& q_wb, const Eigen::Vector3d& gyro_bias_rad_s) noexcept override;
  const Diagnostics& diagnostics() const noexcept override { return diag_; }

  const MahonyState& state() const noexcept { return state_; }
  /// Throws std::invalid_argument when a quaternion is not finite and non-zero or a number is
  /// not finite (setup-time call, not the hot path). Quaternions are normalised.
  void set_state(const MahonyState& state);

  const MahonyParams& params() const noexcept { return params_; }
  MahonyVariant variant() const noexcept { return variant_; }

  /// The correction rate ω_c = 2k_p q̃_w q̃_v currently held, rad/s (body frame).
  Vec3 correction_rate() const noexcept;

 private:
  void hold_correction(const Quat& q_err) noexcept;

  MahonyVariant variant_;
  MahonyParams params_;
  // Derived once from params_.
  Vec3 r_mag_ = Vec3::UnitX();  // B0 / ‖B0‖
  double w_acc_ = 1.0;          // q-method weights a_i = 1/σ_i² of the normalised vectors
  double w_mag_ = 1.0;
  MahonyState state_;
  Diagnostics diag_;
};

}  // namespace imurig::est
