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
  Vec3 offset_uT = Vec3::Zero();  // subtracted from every magnetometer sample (circle: z = 0)
  double radius_uT = 0.0;         // circle: the horizontal field seen by the sensor; ellipsoid: |B|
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

/// Fits an ellipsoid (hard iron in 3-D and the 3×3 soft iron) to every magnetometer sample of a
/// recording whose motion is not about one axis (hand-held, tumbling). Its offset is applied
/// only when the samples cover the sphere (est::MagGates: at least half of 72 equal-area cells,
/// thickness ratio ≥ 0.1), the fit passes every other gate, and the offset is larger than the
/// fit's rms residual; else the samples stay as measured and `reason` says why. The soft iron is
/// recorded, not applied: a hand-held motion's partial coverage determines it poorly (on a real
/// trial, applying it cost the best filter 0.7° of total error).
HardIronEstimate estimate_hard_iron_ellipsoid(const ImuRecording& recording);

/// Subtracts `estimate.offset_uT` from every magnetometer sample when the estimate is applied.
void remove_hard_iron(ImuRecording& recording, const HardIronEstimate& estimate);

}  // namespace imurig::analysis
