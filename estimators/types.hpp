// Fixed-size linear-algebra types shared by every estimator and the simulator.
// Conventions (docs/conventions.md): NED world, Hamilton quaternions, q_wb maps body to world.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imurig {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;  // Hamilton; construct as Quat(w, x, y, z)

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kStandardGravity = 9.80665;  // m/s^2, g0 (ISO 80000-3): the g of "mg"
inline constexpr double kGravity = 9.81;  // m/s^2, the paper's g; g_W = [0, 0, +kGravity] in NED

inline Vec3 gravity_world() {
  return {0.0, 0.0, kGravity};
}

}  // namespace imurig
