// `rig estimate`'s work on a recording made elsewhere, as a library function so that the command
// line and the Python module (python/, docs/python.md) give the same estimates bit for bit: the
// calibration of `rig analyze` (rest window or quietest still window, gyro bias, hard iron when the
// motion is about one axis, b0), then one estimator in one init mode.
#pragma once

#include <optional>
#include <string>

#include "estimators/registry.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/analysis/run_estimators.hpp"

namespace imurig::analysis {

struct EstimateRequest {
  std::string estimator;
  est::InitMode init = est::InitMode::kAligned;
  /// Parameter overrides in order (a noise model's first, then the user's); the gyro range goes
  /// before them, so an explicit gyro_range override wins.
  est::ParamOverrides overrides;
  /// The gyro's configured range, °/s: samples beyond it count as saturated. Unknown (a CSV from
  /// elsewhere): nothing is clipped; the plausibility screen still refuses impossible rates.
  std::optional<double> gyro_range_dps;
  std::optional<Vec3> b0_world_uT;  // default: from the rest (or first) samples
  double init_window_s = 60.0;
  double motion_threshold_dps = 5.0;
  bool hard_iron = true;  // the circle fit when the motion is about one axis
  est::GyroTiming gyro_timing = est::GyroTiming::kIntervalEndingAtSample;
};

struct EstimateOutcome {
  CalibrationResult calibration;
  est::EstimatorSetup setup;  // as the estimator was built (b0 and every override)
  EstimatorRun run;
};

/// Calibrates `recording` in place (hard iron removed when fitted) and runs the estimator. Throws
/// std::invalid_argument for an unknown estimator or parameter (before any work), PipelineError
/// or std::runtime_error for a recording that cannot be used.
EstimateOutcome estimate_recording(ImuRecording& recording, const EstimateRequest& request);

}  // namespace imurig::analysis
