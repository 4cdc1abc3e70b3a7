// Magnetometer hard-iron removal from a turntable rotation, as the paper does before running the
// estimators (its Fig. 4): the x-y samples of the motion phase trace a circle whose centre is the
// hard-iron offset. Only x and y are determined by one-axis rotation; z stays as measured.
// The fit is the gated geometric circle fit of estimators/mag_calibration.hpp: a motion phase
// that cannot determine the circle (short arc, too few samples, not a circle) leaves the samples
// as measured and says why.
#pragma once

#include <cstdint>
#include <string>

#include "estimators/mag_calibration.hpp"
#include "estimators/recording.hpp"
#include "estimators/types.hpp"

namespace imurig::analysis {

struct HardIronEstimate {
  Vec3 offset_uT = Vec3::Zero();  // subtracted from every magnetometer sample (z = 0)
  double radius_uT = 0.0;         // circle radius: the horizontal field seen by the sensor
  double rms_residual_uT = 0.0;
  std::size_t points = 0;
  bool applied = false;             // false: no usable fit, samples left as measured (see `reason`)
  std::string reason;               // why not applied
  est::MagCalibration calibration;  // the fit with its status and quality metrics
};

/// Fits the circle to the magnetometer x-y samples in [start_ns, end_ns] (Taubin + geometric
/// Levenberg–Marquardt, with the default quality gates of est::MagGates).
HardIronEstimate estimate_hard_iron_xy(const ImuRecording& recording, std::int64_t start_ns,
                                       std::int64_t end_ns);

/// Subtracts `estimate.offset_uT` from every magnetometer sample when the estimate is applied.
void remove_hard_iron(ImuRecording& recording, const HardIronEstimate& estimate);

}  // namespace imurig::analysis
