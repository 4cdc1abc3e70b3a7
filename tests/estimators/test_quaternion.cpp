#include "estimators/quaternion.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imurig {
namespace {

TEST(Quaternion, ExpLogRoundTrip) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 1000; ++i) {
    Vec3 v(u(rng), u(rng), u(rng));
    if (v.norm() >= kPi) v *= (kPi - 1e-3) / v.norm();
    const Quat q = quat_exp(v);
    EXPECT_TRUE(is_unit(q, 1e-14));
    EXPECT_LT((quat_log(q) - v).norm(), 1e-12);
  }
  EXPECT_LT((quat_log(quat_exp(Vec3(1e-9, -2e-9, 3e-9))) - Vec3(1e-9, -2e-9, 3e-9)).norm(), 1e-22);
}

TEST(Quaternion, HamiltonBodyToWorld) {
  // 90° yaw (about NED down): body x (forward) maps to world east.
  const Quat q_wb = from_euler_zyx(kPi / 2, 0, 0);
  const Vec3 east = q_wb * Vec3::UnitX();
  EXPECT_LT((east - Vec3::UnitY()).norm(), 1e-15);
  // Integrating a body yaw rate increases yaw.
  const Quat q = integrate_body_rate(Quat::Identity(), Vec3(0, 0, 0.5), 1.0);
  EXPECT_NEAR(euler_zyx(q).x(), 0.5, 1e-14);
}

TEST(Quaternion, EulerRoundTrip) {
  const Quat q = from_euler_zyx(0.3, -0.4, 2.9);
  const Vec3 e = euler_zyx(q);
  EXPECT_NEAR(e.x(), 0.3, 1e-14);
  EXPECT_NEAR(e.y(), -0.4, 1e-14);
  EXPECT_NEAR(e.z(), 2.9, 1e-14);
}

TEST(Quaternion, AttitudeAngleIgnoresSign) {
  const Quat a = from_euler_zyx(0.1, 0.2, 0.3);
  const Quat b = a * quat_exp(Vec3(0.0, 0.0, 0.25));
  const Quat minus_b(-b.w(), -b.x(), -b.y(), -b.z());
  EXPECT_NEAR(attitude_angle(a, b), 0.25, 1e-14);
  EXPECT_NEAR(attitude_angle(a, minus_b), 0.25, 1e-14);
}

TEST(Quaternion, RightJacobianMatchesFiniteDifference) {
  const Vec3 theta(0.4, -0.7, 1.1);
  const Mat3 jr = right_jacobian(theta);
  const double h = 1e-7;
  for (int i = 0; i < 3; ++i) {
    Vec3 d = Vec3::Zero();
    d[i] = h;
    const Vec3 num = quat_log(quat_exp(theta).conjugate() * quat_exp(theta + d)) / h;
    EXPECT_LT((num - jr.col(i)).norm(), 1e-6);
  }
}

TEST(Quaternion, EnuConversion) {
  const Vec3 north_in_enu = q_enu_ned() * Vec3::UnitX();
  EXPECT_LT((north_in_enu - Vec3::UnitY()).norm(), 1e-15);
  const Vec3 down_in_enu = q_enu_ned() * Vec3::UnitZ();
  EXPECT_LT((down_in_enu + Vec3::UnitZ()).norm(), 1e-15);
}

}  // namespace
}  // namespace imurig
