// Per-sample plausibility and sample timing: what no MEMS IMU can report is not a measurement,
// and what is sampled too slowly or with too long a gap is no input for a strapdown filter
// (docs/robustness.md, "Run-time faults and implausible samples").
//
// The bounds are physical, far beyond any MEMS sensor, and separate from a filter's configured
// gyro range (whose saturation handling clips and keeps the sample):
// - gyro: 100 rad/s (5730 °/s) on any axis. The widest MEMS gyros end at ±4000 °/s ≈ 70 rad/s
//   (the BNO055 at ±2000 °/s ≈ 35 rad/s).
// - accelerometer: 2000 m/s² (204 g) on any axis. High-g MEMS parts end at ±200 g (1961 m/s²),
//   the BNO055 at ±16 g.
// - magnetometer: 5000 µT on any axis. MEMS magnetometers end near ±4900 µT, the BNO055 at
//   ±2500 µT (z); the Earth's field is 25–65 µT.
// Non-finite values are always implausible. Checks are per axis (|v_i| ≤ bound), so a vector of
// huge finite components never overflows a norm.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "estimators/recording.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

inline constexpr double kMaxPlausibleGyrRadS = 100.0;
inline constexpr double kMaxPlausibleAccMps2 = 2000.0;
inline constexpr double kMaxPlausibleMagUt = 5000.0;

/// Sample timing accepted by the estimators (gyro clock). Below kMinSampleRateHz a zero-order
/// hold of the rate over one step is no longer an integration (a 180 °/s² table ramp changes the
/// rate by 18 °/s within one 0.1 s step): refused. Above kMaxSampleRateHz: accepted with a
/// warning (faster than any MEMS gyro's output rate; most likely a unit error in the time column).
inline constexpr double kMinSampleRateHz = 10.0;
inline constexpr double kMaxSampleRateHz = 10000.0;
/// A step longer than this is a gap: nothing is propagated across it and the filter is
/// re-initialised after it (the replay driver, replay.hpp). Matches the complementary filters'
/// max_dt_s.
inline constexpr double kMaxGapS = 1.0;

/// Finite and |v_i| ≤ bound on every axis.
inline bool within_bound(const Vec3& v, double bound) noexcept {
  // Written so that NaN fails every comparison.
  return std::abs(v.x()) <= bound && std::abs(v.y()) <= bound && std::abs(v.z()) <= bound;
}
inline bool plausible_gyr(const Vec3& v) noexcept {
  return within_bound(v, kMaxPlausibleGyrRadS);
}
inline bool plausible_acc(const Vec3& v) noexcept {
  return within_bound(v, kMaxPlausibleAccMps2);
}
inline bool plausible_mag(const Vec3& v) noexcept {
  return within_bound(v, kMaxPlausibleMagUt);
}

/// Implausible samples of one sensor: how many, and the first one's time.
struct ImplausibleCount {
  std::uint64_t count = 0;
  std::int64_t first_t_ns = 0;
};

struct PlausibilityReport {
  ImplausibleCount gyr;  // kept in the recording: the replay driver holds the previous rate
  ImplausibleCount acc;  // removed from the recording
  ImplausibleCount mag;  // removed from the recording
  std::uint64_t total() const { return gyr.count + acc.count + mag.count; }
};

/// The shared screening step before calibration and the estimators: removes implausible
/// accelerometer and magnetometer samples (no output is tied to them), counts the implausible
/// gyro samples but keeps them, so that there is still one estimate per gyro sample (and one per
/// truth sample); the replay driver, the motion detector and the initialisation skip them.
PlausibilityReport screen_recording(ImuRecording& recording);

struct TimingReport {
  double gyr_rate_hz = 0.0;           // 1 / median gyro step (0 with fewer than two samples)
  std::size_t gaps = 0;               // gyro steps longer than kMaxGapS
  double largest_gap_s = 0.0;         // the longest gyro step
  std::int64_t largest_gap_t_ns = 0;  // where it ends
  bool rate_too_low() const { return gyr_rate_hz > 0.0 && gyr_rate_hz < kMinSampleRateHz; }
  bool rate_too_high() const { return gyr_rate_hz > kMaxSampleRateHz; }
};

/// Gyro sample rate and gaps (recording times ascending, as the readers guarantee).
TimingReport check_sample_timing(const ImuRecording& recording);

}  // namespace imurig::est
