// Gyro and accelerometer bias from rest phases: the paper's initial gyro bias is the mean of the
// first 60 s (no motion); `kAuto` takes every rest phase the stillness detector finds instead.
//
// Gyro: at rest ω_m = b_g + noise, so b_g = mean ω_m over the rest samples (the Earth's rate,
// 15 °/h ≈ 0.004 °/s, is below the BNO055's resolution of 1/16 °/s and is ignored).
//
// Accelerometer: at rest f_m = −Rᵀ g_W + b_a + noise. From one orientation only the sum is seen:
// with the attitude R unknown, b_a is not identifiable (three equations, three unknowns of b_a
// plus the two of the tilt); only its component along gravity shows in ‖mean f‖ − g, to first
// order. With a known mounting (default: chip up on a level table, f_rest = [0, 0, +g]) the bias
// is b_a = mean f − f_rest. That b_a then also contains everything else that looks the same from
// this one orientation: the table's tilt (g·sin θ: 0.034 m/s² per 0.2°), the scale factor on
// the vertical axis and the cross-axis terms ((I + S + M − I)·f_rest). Separating them needs
// several orientations (a six-position test), which a one-axis turntable does not give.
//
// Every result carries a status and a message; bad data (no samples, NaN, a constant channel, a
// too-short record, motion in the window, no rest found, a mounting that does not match) is
// refused, never thrown.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "estimators/recording.hpp"
#include "estimators/stillness.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

enum class BiasWindowMode {
  kFirst,  // the first first_window_s seconds (the paper: 60 s), checked for stillness
  kAuto,   // every rest phase of the stillness detector, trimmed by edge_margin_s
};

struct BiasCalibrationOptions {
  BiasWindowMode mode = BiasWindowMode::kFirst;
  double first_window_s = 60.0;    // the paper's "first 60 s"
  bool check_first_window = true;  // kFirst: refuse when the detector sees motion in the window
  StillnessParams stillness;
  double edge_margin_s = 1.0;     // kAuto: cut from both ends of each rest phase (ramps, handling)
  double min_rest_s = 5.0;        // kAuto: total rest needed
  std::size_t min_samples = 100;  // per sensor
  // Specific force at rest in the sensor frame for the assumed mounting: chip up on a level
  // table reads +g on z (f = −Rᵀ g_W with a 180° roll). Zero: no mounting assumed; then only
  // the gravity-aligned part of the accelerometer bias (acc_norm_error_mps2) is reported.
  Vec3 expected_rest_specific_force = Vec3(0.0, 0.0, kGravity);
  double max_mounting_angle_rad = 10.0 * kDegToRad;  // mean f against the expected direction
};

enum class BiasStatus {
  kOk,
  kNoGyro,            // no gyro samples at all
  kTooShort,          // kFirst: the record is shorter than the window
  kTooFewSamples,     // fewer than min_samples in the window
  kNonFinite,         // a sample in the window is NaN or infinite
  kConstantChannel,   // an axis is exactly constant over the window (stuck sensor)
  kNotAtRest,         // kFirst: the detector finds motion in the window
  kNoRest,            // kAuto: less than min_rest_s of rest found
  kMountingMismatch,  // the mean specific force is far from the assumed mounting's
};

std::string_view to_string(BiasStatus status);  // identifier, e.g. "not_at_rest"

/// One rest span that went into the estimate, with its own gyro mean (drift check).
struct BiasInterval {
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  std::size_t gyr_samples = 0;
  Vec3 gyro_mean_rad_s = Vec3::Zero();
};

struct BiasCalibration {
  BiasStatus status = BiasStatus::kOk;
  std::string message;  // empty when ok
  BiasWindowMode mode = BiasWindowMode::kFirst;

  Vec3 gyro_bias_rad_s = Vec3::Zero();
  Vec3 gyro_bias_sigma_rad_s = Vec3::Zero();  // std/√n: white noise only (not the drift)
  Vec3 gyro_std_rad_s = Vec3::Zero();         // per-sample std
  std::size_t gyr_samples = 0;

  bool has_acc = false;
  bool acc_bias_determined = false;  // false without a mounting assumption
  Vec3 acc_mean_mps2 = Vec3::Zero();
  Vec3 acc_bias_mps2 = Vec3::Zero();  // mean − expected_rest_specific_force
  Vec3 acc_bias_sigma_mps2 = Vec3::Zero();
  Vec3 acc_std_mps2 = Vec3::Zero();
  double acc_norm_error_mps2 = 0.0;  // ‖mean f‖ − g: identifiable without the mounting
  double mounting_angle_rad = 0.0;   // between mean f and expected_rest_specific_force
  std::size_t acc_samples = 0;

  std::vector<BiasInterval> intervals;  // the spans used
  double rest_s = 0.0;                  // their total length
  // Largest per-axis difference between the gyro means of the spans (0 for one span): a bias
  // that moves between the rest before and after a run shows here.
  double gyro_interval_spread_rad_s = 0.0;

  bool ok() const { return status == BiasStatus::kOk; }
};

/// Bias calibration as described above. Throws std::invalid_argument only for invalid options.
BiasCalibration calibrate_bias(const ImuRecording& recording,
                               const BiasCalibrationOptions& options = {});

}  // namespace imurig::est
