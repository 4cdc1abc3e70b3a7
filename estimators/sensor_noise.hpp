// Sensor noise densities shared by the simulator and the filters' default tuning.
// The paper's Tables 2–3 read as in docs/conventions.md: gyro N in °/√s and K in °/s/√s,
// accelerometer N in m/s/√s; the printed quantization and rate-ramp values fit no unit reading
// and are not used (register rounding is simulated instead).
#pragma once

#include "estimators/types.hpp"

namespace imurig {

struct NoiseDensities {
  Vec3 gyro_white = Vec3::Zero();      // angle random walk N, rad/s/√Hz (= rad/√s)
  Vec3 gyro_bias_walk = Vec3::Zero();  // rate random walk K, rad/s²/√Hz
  Vec3 acc_white = Vec3::Zero();       // velocity random walk N, m/s²/√Hz (= m/s/√s)
  Vec3 acc_bias_walk = Vec3::Zero();   // m/s³/√Hz (zero in the paper)
  double mag_white_uT = 0.0;  // per-sample white σ, µT (not in the paper: our assumption)
};

/// Register resolution of the BNO055 at the paper's settings (datasheet; Table 1 misprints 1/64).
inline constexpr double kGyroLsbRadS = (1.0 / 16.0) * kDegToRad;  // 1/16 °/s
inline constexpr double kAccLsbMps2 = 0.01;                       // 0.01 m/s²
inline constexpr double kMagLsbUt = 1.0 / 16.0;                   // 1/16 µT
inline constexpr double kImuSamplePeriodS = 0.01;                 // gyro and accelerometer, 100 Hz
inline constexpr double kMagReadPeriodS = 0.025;                  // firmware reads the mag at 40 Hz
inline constexpr double kGyroRangeRadS = 500.0 * kDegToRad;       // ±500 °/s
inline constexpr double kAccRangeMps2 = 4.0 * 9.80665;            // ±4 g

/// The `paper` noise: Tables 2–3 (as read above) and 0.3 µT magnetometer white noise.
inline NoiseDensities paper_noise() {
  NoiseDensities n;
  n.gyro_white = Vec3(0.025, 0.046, 0.007) * kDegToRad;
  n.gyro_bias_walk = Vec3(0.001, 0.004, 0.005) * kDegToRad;
  n.acc_white = Vec3(0.002, 0.007, 0.004);
  n.acc_bias_walk = Vec3::Zero();
  n.mag_white_uT = 0.3;
  return n;
}

/// Per-sample standard deviation of white noise of density `density` sampled every `period_s`,
/// plus the rounding noise LSB/√12 of the register: σ² = N²/Δt + LSB²/12.
inline Vec3 per_sample_sigma(const Vec3& density, double period_s, double lsb) {
  return (density.array().square() / period_s + lsb * lsb / 12.0).sqrt().matrix();
}

}  // namespace imurig
