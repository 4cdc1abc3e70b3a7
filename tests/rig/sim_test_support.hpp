// Helpers shared by the simulator tests.
#pragma once

#include "rig/sim/sim_profiles.hpp"

namespace imurig::sim::test {

/// The table acceleration the simulator tests use, 180 °/s² (docs/conventions.md).
inline constexpr double kTableAccel = 180.0 * kDegToRad;

/// `c` with every stochastic error source switched off (white noise, bias walk, bias
/// instability, magnetometer noise): what is left is the truth rounded to the registers.
inline SimConfig noise_free(SimConfig c) {
  for (TriadErrorConfig* t : {&c.imu.gyro, &c.imu.acc}) {
    t->white_density.setZero();
    t->bias_walk_density.setZero();
    t->bias_instability_sigma.setZero();
  }
  c.imu.mag.white_sigma_uT = 0.0;
  return c;
}

}  // namespace imurig::sim::test
