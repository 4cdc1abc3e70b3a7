#include "estimators/eskf_models.hpp"

#include <cmath>

#include "estimators/quaternion.hpp"

namespace imurig::est::eskf_models {

namespace {

// The four coefficients of a rotation by φ (a = |φ|): cos(a/2), sin(a/2)/a, (1 − cos a)/a²,
// (a − sin a)/a³. Below a = 0.1 rad (573 °/s at 100 Hz, so every gyro step and every correction)
// Taylor series to a⁸: the first omitted terms are below 3e−20 relative, i.e. exact to rounding,
// and they avoid the sin/cos calls of the hot path and the cancellation in a − sin a.
struct RotationCoefficients {
  double w, k, c1, c2;
};

RotationCoefficients rotation_coefficients(double a2) {
  RotationCoefficients r;
  if (a2 < 1e-2) {
    r.w = 1.0 + a2 * (-1.0 / 8 + a2 * (1.0 / 384 + a2 * (-1.0 / 46080 + a2 * (1.0 / 10321920))));
    r.k = 0.5 + a2 * (-1.0 / 48 + a2 * (1.0 / 3840 + a2 * (-1.0 / 645120 + a2 / 185794560)));
    r.c1 = 0.5 + a2 * (-1.0 / 24 + a2 * (1.0 / 720 + a2 * (-1.0 / 40320 + a2 / 3628800)));
    r.c2 = 1.0 / 6 + a2 * (-1.0 / 120 + a2 * (1.0 / 5040 + a2 * (-1.0 / 362880 + a2 / 39916800)));
  } else {
    const double a = std::sqrt(a2);
    const double s_half = std::sin(0.5 * a);
    r.w = std::cos(0.5 * a);
    r.k = s_half / a;
    r.c1 = 2.0 * s_half * s_half / a2;           // 1 − cos a = 2 sin²(a/2): no cancellation
    r.c2 = (a - 2.0 * s_half * r.w) / (a2 * a);  // sin a = 2 sin(a/2) cos(a/2)
  }
  return r;
}

}  // namespace

Quat exp_quat(const Vec3& phi) {
  const RotationCoefficients c = rotation_coefficients(phi.squaredNorm());
  return Quat(c.w, c.k * phi.x(), c.k * phi.y(), c.k * phi.z());
}

RotationStep rotation_step(const Vec3& phi) {
  const double a2 = phi.squaredNorm();
  const RotationCoefficients c = rotation_coefficients(a2);
  RotationStep s;
  s.dq = Quat(c.w, c.k * phi.x(), c.k * phi.y(), c.k * phi.z());
  s.rotation = s.dq.toRotationMatrix();
  // Solà eq. 143: J_r(φ) = I − (1 − cos a)/a² [φ]× + (a − sin a)/a³ [φ]×², [φ]×² = φφᵀ − a² I,
  // written out (this runs at every gyro sample).
  const double x = phi.x(), y = phi.y(), z = phi.z();
  const double d = 1.0 - c.c2 * a2;
  Mat3& j = s.right_jacobian;
  j(0, 0) = d + c.c2 * x * x;
  j(1, 1) = d + c.c2 * y * y;
  j(2, 2) = d + c.c2 * z * z;
  j(0, 1) = c.c2 * x * y + c.c1 * z;
  j(1, 0) = c.c2 * x * y - c.c1 * z;
  j(0, 2) = c.c2 * x * z - c.c1 * y;
  j(2, 0) = c.c2 * x * z + c.c1 * y;
  j(1, 2) = c.c2 * y * z + c.c1 * x;
  j(2, 1) = c.c2 * y * z - c.c1 * x;
  return s;
}

ErrorTransition error_transition(const RotationStep& step, double dt) {
  ErrorTransition f;
  f.theta_theta = step.rotation.transpose();
  f.theta_bias = -dt * step.right_jacobian;
  return f;
}

Quat propagate_attitude(const Quat& q_wb, const RotationStep& step) {
  Quat q = q_wb * step.dq;
  q.normalize();
  return q;
}

Vec3 gravity_direction(const Quat& q_wb) {
  // −Rᵀ e3 is minus the third row of R.
  return -q_wb.toRotationMatrix().row(2).transpose();
}

Mat3 gravity_direction_jacobian(const Quat& q_wb) {
  return skew(gravity_direction(q_wb));
}

Vec3 field_direction(const Quat& q_wb, const Vec3& b0_unit_world) {
  return q_wb.toRotationMatrix().transpose() * b0_unit_world;
}

Mat3 field_direction_jacobian(const Quat& q_wb, const Vec3& b0_unit_world) {
  return skew(field_direction(q_wb, b0_unit_world));
}

double measured_heading(const Quat& q_wb, const Vec3& mag_body) {
  const Vec3 m = q_wb * mag_body;
  return std::atan2(m.y(), m.x());
}

RowVec3 heading_jacobian(const Quat& q_wb) {
  return q_wb.toRotationMatrix().row(2);
}

RowVec3 measured_heading_jacobian(const Quat& q_wb, const Vec3& mag_body) {
  const Mat3 r = q_wb.toRotationMatrix();
  const Vec3 m = r * mag_body;
  const double h2 = m.x() * m.x() + m.y() * m.y();
  const RowVec3 j_world(-m.z() * m.x() / h2, -m.z() * m.y() / h2, 1.0);
  return j_world * r;
}

double wrap_pi(double angle) {
  if (angle > -kPi && angle <= kPi) return angle;
  const double w = std::remainder(angle, 2.0 * kPi);  // in [−π, π]
  return w <= -kPi ? w + 2.0 * kPi : w;
}

Vec3 lever_specific_force(const Quat& q_wb, const Vec3& omega, const Vec3& omega_dot,
                          const Vec3& lever, double gravity) {
  return gravity * gravity_direction(q_wb) + omega.cross(omega.cross(lever)) +
         omega_dot.cross(lever);
}

LeverJacobians lever_jacobians(const Quat& q_wb, const Vec3& omega, const Vec3& omega_dot,
                               const Vec3& lever, double gravity) {
  LeverJacobians j;
  j.theta = skew(gravity * gravity_direction(q_wb));
  // ω × (ω × r) = ω (ω·r) − r (ω·ω); its derivative in ω is ω rᵀ + (ω·r) I − 2 r ωᵀ.
  j.bias = -(omega * lever.transpose() + omega.dot(lever) * Mat3::Identity() -
             2.0 * lever * omega.transpose());
  const Mat3 wx = skew(omega);
  j.lever = wx * wx + skew(omega_dot);
  return j;
}

}  // namespace imurig::est::eskf_models
