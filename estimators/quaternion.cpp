#include "estimators/quaternion.hpp"

#include <algorithm>
#include <cmath>

namespace imurig {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

Quat quat_exp(const Vec3& rotation_vector) {
  const double angle_sq = rotation_vector.squaredNorm();
  double w;
  double k;  // sin(angle/2) / angle
  if (angle_sq < 1e-12) {
    // Taylor series of cos(θ/2) and sin(θ/2)/θ; error below 1e-25 for θ < 1e-6.
    w = 1.0 - angle_sq / 8.0;
    k = 0.5 - angle_sq / 48.0;
  } else {
    const double angle = std::sqrt(angle_sq);
    w = std::cos(0.5 * angle);
    k = std::sin(0.5 * angle) / angle;
  }
  return Quat(w, k * rotation_vector.x(), k * rotation_vector.y(), k * rotation_vector.z());
}

Vec3 quat_log(const Quat& q_in) {
  const Quat q = q_in.w() < 0.0 ? Quat(-q_in.w(), -q_in.x(), -q_in.y(), -q_in.z()) : q_in;
  const Vec3 v = q.vec();
  const double v_norm = v.norm();
  if (v_norm < 1e-12) {
    // θ ≈ 2 v / w near the identity.
    return (2.0 / q.w()) * v;
  }
  const double angle = 2.0 * std::atan2(v_norm, q.w());
  return (angle / v_norm) * v;
}

Mat3 rot_exp(const Vec3& rotation_vector) {
  return quat_exp(rotation_vector).toRotationMatrix();
}

Mat3 right_jacobian(const Vec3& rotation_vector) {
  const double angle = rotation_vector.norm();
  const Mat3 k = skew(rotation_vector);
  if (angle < 1e-6) return Mat3::Identity() - 0.5 * k + (1.0 / 6.0) * k * k;
  const double a2 = angle * angle;
  return Mat3::Identity() - ((1.0 - std::cos(angle)) / a2) * k +
         ((angle - std::sin(angle)) / (a2 * angle)) * k * k;
}

Quat integrate_body_rate(const Quat& q_wb, const Vec3& omega_b, double dt) {
  Quat q = q_wb * quat_exp(omega_b * dt);
  q.normalize();
  return q;
}

Quat same_hemisphere(const Quat& q, const Quat& reference) {
  return q.dot(reference) < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

double attitude_angle(const Quat& a, const Quat& b) {
  // atan2 form keeps full precision near zero, where 2·acos|⟨a,b⟩| loses half the digits.
  const Quat e = a.conjugate() * b;
  return 2.0 * std::atan2(e.vec().norm(), std::abs(e.w()));
}

Vec3 euler_zyx(const Quat& q_wb) {
  const double w = q_wb.w(), x = q_wb.x(), y = q_wb.y(), z = q_wb.z();
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  const double sin_pitch = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
  const double pitch = std::asin(sin_pitch);
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  return {yaw, pitch, roll};
}

Quat from_euler_zyx(double yaw, double pitch, double roll) {
  const Quat qz(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
  const Quat qy(Eigen::AngleAxisd(pitch, Vec3::UnitY()));
  const Quat qx(Eigen::AngleAxisd(roll, Vec3::UnitX()));
  return (qz * qy * qx).normalized();
}

bool is_unit(const Quat& q, double tol) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) &&
         std::isfinite(q.z()) && std::abs(q.norm() - 1.0) <= tol;
}

Quat q_enu_ned() {
  const double s = std::sqrt(0.5);
  return Quat(0.0, s, s, 0.0);
}

}  // namespace imurig
