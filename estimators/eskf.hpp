// `eskf`: the paper's error-state Kalman filter (Buntkiel et al., eqs. (1)–(2) and the error model;
// Solà 2017 §5–§7), with the paper's measurement models corrected (docs/estimators.md, "ESKF").
//
// Nominal state (q_wb, b_g); error state (δθ, δb_g) with the LOCAL error q_true = q ⊗ Exp(δθ);
// P is 6×6.
// - Gyro step: ω = ω_m − b, q ← q ⊗ Exp(ω dt); F = [[Exp(ω dt)ᵀ, −J_r(ω dt) dt], [0, I]]
//   (eskf_models::error_transition), Q = diag(N² dt, K² dt) per axis.
// - Accelerometer: â = a/‖a‖ against h_a(q) = −R(q)ᵀ e3, H_θ = [h_a]×, H_b = 0,
//   R = (σ_a/g)² I.
// - Magnetometer: m̂ = m/‖m‖ against h_B(q) = R(q)ᵀ B0/‖B0‖, H_θ = [h_B]×, R = (σ_m/‖B0‖)² I.
//   Each sensor updates at its own rate, whenever a sample arrives.
// - Injection and reset: q ← q ⊗ Exp(δθ), b ← b + δb, P ← G P Gᵀ, G = blkdiag(I − ½[δθ]×, I)
//   (Solà eq. 287). P is updated in the standard form and symmetrised (eskf_common.hpp says
//   why); a lost positive diagonal is repaired and flagged kFlagCovarianceRepaired.
// - Saturated gyro axis: clipped to the range, flagged and counted, and the attitude variance of
//   that axis grows by (gyro_saturation_excess · dt)² for the step.
// - Non-finite, zero or dt ≤ 0 input: ignored, flagged, counted as rejected.
// - Re-initialisation (kFlagReinitialised). Near 180° the accelerometer update is singular
//   (H_θᵀ y → 0 as â → −h_a): the first updates shrink P to a few accelerometer σ while the error
//   is still near 180°, after which the gain is 1/n and the filter creeps out over minutes (the
//   test Eskf.PlainFilterStuckNear180WithoutReinit measures it). So when, nearly at rest (rate
//   < reset_rate, ‖a‖ ≈ g), the measured gravity direction stays further than reset_angle and 5 σ
//   from the prediction for reset_time, the attitude is reset from the q-method (accelerometer +
//   the latest magnetometer direction, Markley & Mortari 2000) and its variance re-opened. The
//   test is general (no turntable assumption) and never fires while rotating fast.
#pragma once

#include <optional>
#include <string_view>

#include "estimators/eskf_common.hpp"
#include "estimators/eskf_filter.hpp"
#include "estimators/estimator.hpp"

namespace imurig::est {

struct EskfParams : EskfBaseParams {
  /// Attitude-covariance inflation (eskf_detail::kalman_correct): when quiet and the NIS of an
  /// accelerometer or magnetometer innovation exceeds this, P_θθ is raised to match it.
  /// 25: a 5 σ innovation (χ²₃ tail 2e−5). +inf disables it.
  double inflate_nis = 25.0;

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Binds every EskfParams field (the keys of bind_base_params plus inflate_nis).
void bind_params(EskfParams& p, ParamBinder& binder);

class Eskf final : public EskfFilter<6, EskfParams> {
 public:
  /// Validates the parameters (throws std::invalid_argument) and starts at identity, zero bias.
  explicit Eskf(const Params& params = Params{});

  std::string_view name() const noexcept override { return "eskf"; }
  void update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept override;
  void update_acc(const Vec3& acc_mps2) noexcept override;
  void update_mag(const Vec3& mag_uT) noexcept override;

  /// Full 6×6 covariance of [δθ, δb].

 private:
  // Seconds the gravity residual must stay within 3σ before acquisition ends (see EskfMemory).
  static constexpr double kAcquisitionHoldS = 2.0;
  void update_acquisition(const Vec3& acc_residual) noexcept;
  double inflation_threshold() const noexcept;

  Vec3 b0_unit_;
  double b0_heading_;  // rad, atan2(B0_y, B0_x), for the re-initialisation monitor
  double acc_var_;     // (σ_a/g)²
  double mag_var_;     // (σ_m/‖B0‖)²
};

}  // namespace imurig::est
