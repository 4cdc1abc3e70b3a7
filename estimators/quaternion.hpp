// Quaternion and rotation helpers on Hamilton, scalar-first quaternions (Solà 2017, §2–§4).
// q_wb maps body vectors to world vectors: v_W = q_wb ⊗ v_B ⊗ q_wb*.
#pragma once

#include "estimators/types.hpp"

namespace imurig {

/// Skew-symmetric matrix [v]× with [v]× w = v × w.
Mat3 skew(const Vec3& v);

/// Exponential map of a rotation vector (axis · angle, rad) to a unit quaternion (Solà eq. 101).
/// Uses the Taylor series near zero so it is exact to rounding for tiny angles.
Quat quat_exp(const Vec3& rotation_vector);

/// Logarithmic map: the rotation vector of a unit quaternion, angle in [0, π].
Vec3 quat_log(const Quat& q);

/// Rotation matrix exponential Exp(θ) = R{quat_exp(θ)} (Rodrigues).
Mat3 rot_exp(const Vec3& rotation_vector);

/// Right Jacobian of SO(3) (Solà eq. 143): Exp(θ + δθ) ≈ Exp(θ) Exp(J_r(θ) δθ).
Mat3 right_jacobian(const Vec3& rotation_vector);

/// Integrates a body rate over dt: q ⊗ Exp(ω dt), renormalised.
Quat integrate_body_rate(const Quat& q_wb, const Vec3& omega_b, double dt);

/// Same quaternion sign as `reference` (q and −q are the same rotation): ⟨q, ref⟩ ≥ 0.
Quat same_hemisphere(const Quat& q, const Quat& reference);

/// Rotation angle between two attitudes, 2·acos|⟨a, b⟩| in rad, range [0, π].
double attitude_angle(const Quat& a, const Quat& b);

/// ZYX Euler angles [yaw ψ, pitch θ, roll φ] in rad of q_wb (NED, aerospace sequence).
Vec3 euler_zyx(const Quat& q_wb);

/// q_wb from ZYX Euler angles: Rz(yaw)·Ry(pitch)·Rx(roll).
Quat from_euler_zyx(double yaw, double pitch, double roll);

/// True when all four components are finite and the norm is within tol of one.
bool is_unit(const Quat& q, double tol = 1e-9);

/// Quaternion of the rotation that takes NED world vectors to ENU world vectors
/// (x_E = y_N, y_N = x_E, z_U = −z_D): q_enu_ned = [0, 1/√2, 1/√2, 0].
Quat q_enu_ned();

}  // namespace imurig
