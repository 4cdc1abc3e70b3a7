// `eskf-lever`: the rig's reference filter. An ESKF that also estimates the lever arm r_B (body
// frame, m) from the rotation axis to the sensor, so that the centripetal and tangential
// acceleration of a turntable are modelled instead of being mistaken for gravity.
//
// Error state [δθ, δb, δr] (P 9×9). Propagation as `eskf` plus r ← r, Q_r = lever_walk² dt.
// Accelerometer, un-normalised (m/s²):
//   h(q, b, r) = −g R(q)ᵀ e3 + ω × (ω × r) + ω̇ × r,   ω = ω_m − b (latest gyro sample),
//   H_θ = [−g Rᵀe3]×, H_b = −(ω rᵀ + (ω·r) I − 2 r ωᵀ), H_r = [ω]×[ω]× + [ω̇]×
// (eskf_models::lever_jacobians, checked numerically).
// ω̇: the derivative of ω_m smoothed by two cascaded first-order low-passes with time constant
// τ = omega_dot_tau (transfer s/(τs + 1)², solved exactly for the zero-order-held rate, so
// sub-stepping does not change it). A raw difference of 100 Hz samples has ≈ 1.1 rad/s² of noise
// (0.11 m/s² at r = 0.1 m); the smoothed one N/(2 τ^{3/2}) ≈ 0.08 rad/s² at τ = 30 ms, for a lag
// of 2τ = 60 ms. A constant bias cancels in the derivative, so H_b has no ω̇ term. At noise level
// ω̇ is gated to zero (eskf_detail::gated_omega_dot): a noisy regressor would make r look
// observable at rest. The rate ω is the latest sample held by the replay driver, half a sample
// old on average; in a ramp of α that is an error of ≈ |ω| α dt ‖r‖, covered by the de-weighting.
// R_acc = (σ_a² + (2 ‖ω‖ ‖r‖ σ_g)² + (‖r‖ σ_ω̇)²) I: sensor noise plus the noise the model takes
// from the noisy ω (∂h/∂ω ≈ 2‖ω‖‖r‖, σ_g the per-sample gyro σ at 100 Hz) and from ω̇; then the
// same robust de-weighting as eskf-adaptive (eskf_adaptive.hpp) on the residual after the full
// model: only residual energy beyond tr(HPHᵀ + R) counts as disturbance, so an unknown lever arm
// (large P_rr) is learnt, not de-weighted away.
// Magnetometer heading-only, as in eskf-adaptive. Re-initialisation as in eskf.
// Observability: on a turntable a tilt error stays fixed in the world frame while the lever-arm
// term turns with the body, so both are observable during rotation (r along the rotation axis is
// not: it wanders within its prior σ without affecting the attitude). At rest r is unobservable
// and stays at its prior (mean lever0, σ lever_sigma).
#pragma once

#include <optional>
#include <string_view>

#include "estimators/eskf_adaptive.hpp"
#include "estimators/eskf_common.hpp"
#include "estimators/eskf_filter.hpp"
#include "estimators/estimator.hpp"

namespace imurig::est {

struct EskfLeverParams : EskfAdaptiveParams {
  /// Prior mean of the lever arm, body frame, m.
  Vec3 lever0 = Vec3::Zero();
  /// Prior σ of the lever arm per axis, m.
  double lever_sigma = 0.3;
  /// Random walk of the lever arm, m/√s (lets the estimate follow a slowly shifting mount).
  double lever_walk = 1e-4;
  /// Time constant of each of the two low-passes that smooth ω̇, s.
  double omega_dot_tau = 0.03;

  void validate() const;
};

/// Binds the eskf-adaptive keys plus lever0, lever_sigma, lever_walk, omega_dot_tau.
void bind_params(EskfLeverParams& p, ParamBinder& binder);

class EskfLever final : public EskfFilter<9, EskfLeverParams> {
 public:
  explicit EskfLever(const Params& params = Params{});

  std::string_view name() const noexcept override { return "eskf-lever"; }
  void update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept override;
  void update_acc(const Vec3& acc_mps2) noexcept override;
  void update_mag(const Vec3& mag_uT) noexcept override;
  /// Restarts at q_wb and the bias; the lever arm goes back to its prior lever0.
  void reset(const Quat& q_wb, const Vec3& gyro_bias_rad_s) noexcept override;

  /// Lever-arm estimate, body frame, m, and its 3×3 covariance (m²).
  Vec3 lever_arm() const noexcept { return state_.lever_arm; }
  Mat3 lever_arm_covariance() const noexcept { return state_.covariance.bottomRightCorner<3, 3>(); }
  /// Smoothed (and at noise level gated) angular acceleration ω̇ used by the model, rad/s².
  Vec3 angular_acceleration() const noexcept;

 private:
  Vec3 b0_unit_;
  double b0_norm_;
  double b0_heading_;
  double b0_horizontal_;
  double gyro_sample_sigma_;  // per-sample gyro σ at 100 Hz, rad/s (largest axis)
  double omega_dot_sigma_;    // σ of the smoothed ω̇, rad/s²
  eskf_detail::RobustAccConfig acc_cfg_;
};

}  // namespace imurig::est
