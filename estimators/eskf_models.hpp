// Propagation and measurement models of the error-state Kalman filters (eskf, eskf-adaptive,
// eskf-lever) with their Jacobians, as free functions so that tests can check every Jacobian
// against finite differences on the manifold (tests/estimators/test_eskf_jacobians.cpp).
//
// Conventions (Solà 2017, "Quaternion kinematics for the error-state Kalman filter"):
// nominal attitude q = q_wb (body → NED world), LOCAL error q_true = q ⊗ Exp(δθ) (Solà §5.3.1,
// δθ in the body frame), true bias b_true = b + δb, true lever arm r_true = r + δr. Jacobians are
// named J_out_in after manif: J_h_theta = ∂h(q ⊗ Exp(δθ))/∂δθ at δθ = 0.
#pragma once

#include "estimators/types.hpp"

namespace imurig::est::eskf_models {

using RowVec3 = Eigen::RowVector3d;

/// The rotation of one gyro step, φ = ω dt, with everything the filters need from it computed
/// from one set of coefficients (Taylor series below 0.1 rad, one sin/cos pair above): the
/// quaternion Exp(φ) (Solà eq. 101), its rotation matrix and the right Jacobian J_r(φ) (Solà eq.
/// 143).
struct RotationStep {
  Quat dq = Quat::Identity();
  Mat3 rotation = Mat3::Identity();
  Mat3 right_jacobian = Mat3::Identity();
};
RotationStep rotation_step(const Vec3& phi);

/// Exp(φ) as a quaternion (Solà eq. 101), sharing rotation_step's series: exact to rounding for
/// every angle, without sin/cos below 0.1 rad (the error-injection hot path).
Quat exp_quat(const Vec3& phi);

/// Discrete error transition of q ← q ⊗ Exp((ω_m − b) dt), b ← b (Solà §5.4.3 / §7.2):
///   δθ' = Exp(ω dt)ᵀ δθ − J_r(ω dt) dt δb,   δb' = δb,
/// with ω = ω_m − b. The paper's continuous error model δθ̇ = −[ω]× δθ − δb discretises to
/// F_θθ = Exp(ω dt)ᵀ exactly (Solà eq. 268) and to F_θb = −J_r(ω dt) dt; the first-order −I dt of
/// Solà eq. 269 is off by ½ |ω dt| relative (2.4 % at 270 °/s and 100 Hz), which the exact form
/// removes at no extra cost (the step's coefficients are shared).
struct ErrorTransition {
  Mat3 theta_theta = Mat3::Identity();  // F_θθ = Exp(ω dt)ᵀ
  Mat3 theta_bias = Mat3::Zero();       // F_θb = −J_r(ω dt) dt
};
ErrorTransition error_transition(const RotationStep& step, double dt);

/// Nominal attitude propagation q ⊗ Exp(ω dt) (paper eq. (1) with zero-order hold), renormalised.
Quat propagate_attitude(const Quat& q_wb, const RotationStep& step);

// ---- accelerometer, normalised (eskf; the paper's model corrected: docs/estimators.md, "ESKF")

/// h_a(q) = −R(q)ᵀ e3: the direction of the specific force at rest, body frame. (The paper prints
/// R{q} e3, which contradicts its own eq. (1); at rest f_B = R(q)ᵀ(0 − g_W) = −g R(q)ᵀ e3.)
Vec3 gravity_direction(const Quat& q_wb);

/// J_h_theta of gravity_direction: R_tᵀ v = Exp(−δθ) Rᵀ v ≈ Rᵀv + [Rᵀv]× δθ, so H_θ = [h_a]×.
Mat3 gravity_direction_jacobian(const Quat& q_wb);

// ---- magnetometer, full vector (eskf) ---------------------------------------------------------

/// h_B(q) = R(q)ᵀ B̂0: the expected magnetometer direction, body frame (B̂0 unit, world frame).
Vec3 field_direction(const Quat& q_wb, const Vec3& b0_unit_world);

/// J_h_theta of field_direction: [h_B]× (same derivation as the accelerometer).
Mat3 field_direction_jacobian(const Quat& q_wb, const Vec3& b0_unit_world);

// ---- magnetometer, heading only (eskf-adaptive, eskf-lever) ------------------------------------

/// Heading (rad, from north towards east, about NED down) of the horizontal projection of the
/// measured field rotated into the world frame with q: atan2((R m)_y, (R m)_x).
double measured_heading(const Quat& q_wb, const Vec3& mag_body);

/// Heading-only Jacobian H_ψ = e3ᵀ R(q) (1×3). Derivation: R(q ⊗ Exp(δθ)) = Exp(R δθ) R(q), i.e. a
/// world-frame rotation φ = R δθ of the measured field; a rotation about the world vertical by
/// φ_z turns the horizontal projection by exactly +φ_z, so H_ψ is the exact derivative of
/// measured_heading along the vertical. Along horizontal φ the exact derivative is
/// −m_z (m_x φ_x + m_y φ_y)/(m_x² + m_y²) (m = R m_B, see measured_heading_jacobian); H_ψ drops
/// that term on purpose, so a magnetometer error (soft iron, disturbance, dip error) can never
/// tilt the attitude. (No function of q has e3ᵀR as its exact gradient everywhere: the world
/// x and y rotations do not commute, so the projection is a design choice, not an approximation
/// error that a better heading formula would remove.)
RowVec3 heading_jacobian(const Quat& q_wb);

/// The exact derivative of measured_heading(q ⊗ Exp(δθ), m_B) at δθ = 0, tilt leakage included.
/// Only for tests and documentation: the filters use heading_jacobian.
RowVec3 measured_heading_jacobian(const Quat& q_wb, const Vec3& mag_body);

/// Wraps an angle (rad) into (−π, π].
double wrap_pi(double angle);

// ---- accelerometer, un-normalised with lever arm (eskf-adaptive with r = 0, eskf-lever) ------

/// Specific force at a point r_B (body frame, m) of a body rotating with ω and ω̇ (body frame)
/// about a point that is itself at rest: f_B = −g R(q)ᵀ e3 + ω × (ω × r) + ω̇ × r.
Vec3 lever_specific_force(const Quat& q_wb, const Vec3& omega, const Vec3& omega_dot,
                          const Vec3& lever, double gravity);

/// Jacobians of lever_specific_force with ω = ω_m − b (the bias enters through ω; ω̇ is a
/// difference of bias-corrected samples, in which a constant bias cancels):
///   H_θ = [−g Rᵀ e3]×,
///   H_b = −∂(ω×(ω×r))/∂ω = −(ω rᵀ + (ω·r) I − 2 r ωᵀ),
///   H_r = [ω]×[ω]× + [ω̇]×.
struct LeverJacobians {
  Mat3 theta = Mat3::Zero();
  Mat3 bias = Mat3::Zero();
  Mat3 lever = Mat3::Zero();
};
LeverJacobians lever_jacobians(const Quat& q_wb, const Vec3& omega, const Vec3& omega_dot,
                               const Vec3& lever, double gravity);

}  // namespace imurig::est::eskf_models
