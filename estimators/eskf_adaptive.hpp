// `eskf-adaptive`: the paper's outlook ("adapt the accelerometer variance to the measured
// acceleration", Buntkiel et al., summary) as a general-purpose filter for a free-floating
// sensor particle. Nothing in it assumes a turntable: no lever arm, no rotation axis.
//
// Same state, propagation, injection and re-initialisation as `eskf` (eskf.hpp). Differences:
// - Accelerometer, un-normalised: h = −g R(q)ᵀ e3 (m/s²), H_θ = [h]×, R = σ² I with
//     σ² = min(σ0² + (c·d)², σ_max²),
//   d² = the larger of the low-passed excess energies (time constant acc_deweight_tau, 0.2 s)
//     e_norm = (‖a‖ − g)² − σ0²           (norm mismatch: attitude-independent),
//     e_res  = ‖a − h‖² − tr(H P Hᵀ) − 3σ0²  (residual after the predicted gravity),
//   i.e. the disturbance d = max(|‖a‖ − g|, ‖a − g h_a(q)‖), each minus what sensor noise and the
//   filter's own attitude uncertainty already explain. Without the subtraction d ≈ √3 σ0 at rest
//   and σ would double for no reason; without the low-pass, noise alone would de-weight. Noise
//   averages to zero in the low-pass (each sample is floored at −3σ0², so a large start-up P
//   cannot bank "negative disturbance"), while a real disturbance's energy d² passes: a 2.2 m/s²
//   centripetal acceleration gives σ ≈ 2.2 m/s². c = acc_deweight_gain = 1: a disturbance of
//   d m/s² is treated as noise of σ = d (its direction is unknown). The energy, not d, is
//   filtered, so a shock de-weights from its first sample (a step of d gives d²/20 at once).
//   Flagged kFlagAccDeweighted when σ > 1.5 σ0.
// - Feedback risk: a wrong attitude makes ‖a − h‖ large, which would make the filter ignore the
//   accelerometer that should correct it. Three measures: (1) the residual counts only beyond
//   tr(HPHᵀ), so while the filter knows it is uncertain (start-up, after a reset) it keeps
//   listening; (2) σ is capped at acc_sigma_max (3 m/s² ≈ 0.3 g), so even a confident wrong
//   attitude at rest is still pulled back; (3) a persistent large error at rest (> reset_angle
//   for reset_time, ‖a‖ ≈ g, low rate) re-initialises from the q-method. eskf's immediate
//   covariance inflation is not used here: at rest a sudden horizontal acceleration looks
//   exactly like an attitude error and must be de-weighted, not believed.
// - Magnetometer: heading only. Scalar update of the heading of the horizontal projection of
//   R(q) m against B0's horizontal direction, H_θ = e3ᵀ R(q) (eskf_models::heading_jacobian),
//   R = σ_ψ² + leak P_θθ leakᵀ with σ_ψ = σ_m / ‖B0_h‖ and leak the tilt part of the exact
//   Jacobian, so magnetometer errors never tilt the attitude and an uncertain tilt weakens the
//   heading update; gated on |‖m‖ − ‖B0‖| > mag_norm_gate ‖B0‖ (kFlagMagRejected).
// Why: on a turntable at 270 °/s with r = 0.10 m the centripetal ω²r = 2.2 m/s² is constant in the
// body frame; `eskf` explains it by a tilt and by x/y gyro biases (test_eskf.cpp measures the
// motion-phase error of both).
#pragma once

#include <optional>
#include <string_view>

#include "estimators/eskf_common.hpp"
#include "estimators/eskf_filter.hpp"
#include "estimators/estimator.hpp"

namespace imurig::est {

struct EskfAdaptiveParams : EskfBaseParams {
  /// c: σ² = σ0² + (c·d)² with d the disturbance in m/s² (dimensionless).
  double acc_deweight_gain = 1.0;
  /// Cap of the inflated accelerometer σ, m/s² (never ignore the accelerometer completely).
  double acc_sigma_max = 3.0;
  /// Low-pass time constant of the disturbance energy, s.
  double acc_deweight_tau = 0.2;
  /// Magnetometer norm gate, as a fraction of ‖B0‖.
  double mag_norm_gate = 0.2;

  void validate() const { validate_adaptive("eskf-adaptive"); }
  void validate_adaptive(std::string_view filter) const;
};

/// Binds the shared keys plus acc_deweight_gain, acc_sigma_max, acc_deweight_tau,
/// mag_norm_gate.
void bind_params(EskfAdaptiveParams& p, ParamBinder& binder);

class EskfAdaptive final : public EskfFilter<6, EskfAdaptiveParams> {
 public:
  explicit EskfAdaptive(const Params& params = Params{});

  std::string_view name() const noexcept override { return "eskf-adaptive"; }
  void update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept override;
  void update_acc(const Vec3& acc_mps2) noexcept override;
  void update_mag(const Vec3& mag_uT) noexcept override;

  /// Current (low-passed) accelerometer disturbance d, m/s².
  double acc_disturbance() const noexcept;

 private:
  Vec3 b0_unit_;
  double b0_norm_;
  double b0_heading_;     // rad, atan2(B0_y, B0_x)
  double b0_horizontal_;  // ‖B0_h‖, µT
  eskf_detail::RobustAccConfig acc_cfg_;
};

}  // namespace imurig::est
