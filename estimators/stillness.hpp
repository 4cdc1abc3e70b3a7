// Stillness detector: finds the rest phases of a recording from gyro and accelerometer windows,
// for the bias calibration (estimators/bias_calibration.hpp) when the paper's "first 60 s at
// rest" cannot be assumed.
//
// The gyro timeline is cut into consecutive windows of window_s. A window is still when
//   ‖mean ω‖ ≤ max_rate_rad_s         (a turning table: constant rate has a small std, a large
//   mean) max_k std(ω_k) ≤ max_gyro_std_rad_s  (handling, vibration)
// and, when the recording has an accelerometer, for its samples in the same time span,
//   max_k std(f_k) ≤ max_acc_std_mps2,  |‖mean f‖ − g| ≤ max_acc_norm_error_mps2.
// Consecutive still windows merge into intervals; intervals shorter than min_duration_s are
// dropped. The defaults and their reasons are in docs/calibration.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "estimators/recording.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

struct StillnessParams {
  double window_s = 1.0;
  double max_rate_rad_s = 3.0 * kDegToRad;      // BNO055 zero-rate offset ±1 °/s per axis
  double max_gyro_std_rad_s = 1.5 * kDegToRad;  // 3× the paper's noisiest axis (0.46 °/s)
  double max_acc_std_mps2 = 0.3;                // 4× the paper's noisiest axis (0.07 m/s²)
  double max_acc_norm_error_mps2 = 1.5;         // allows the ±80 mg zero-g offset per axis
  double min_duration_s = 2.0;
  std::size_t min_window_samples = 3;  // fewer gyro samples in a window: a gap, not still
};

/// Statistics of one detector window [start_ns, end_ns] (first and last gyro sample in it).
struct StillnessWindow {
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  std::size_t gyr_samples = 0;
  std::size_t acc_samples = 0;
  double mean_rate_rad_s = 0.0;      // ‖mean ω‖
  double gyro_std_rad_s = 0.0;       // largest per-axis std
  double acc_std_mps2 = 0.0;         // largest per-axis std (0 without accelerometer samples)
  double acc_norm_error_mps2 = 0.0;  // ‖mean f‖ − g
  bool still = false;
};

/// A rest phase on the gyro clock: first and last gyro sample of its still windows.
struct StillInterval {
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  double duration_s() const { return ns_to_s(end_ns - start_ns); }
};

struct StillnessResult {
  std::vector<StillnessWindow> windows;
  std::vector<StillInterval> intervals;  // merged, at least min_duration_s long
};

/// Throws std::invalid_argument for a non-positive or non-finite window or threshold (setup
/// error); never for the data: non-finite samples make their window not still.
StillnessResult detect_stillness(const ImuRecording& recording, const StillnessParams& params = {});

}  // namespace imurig::est
