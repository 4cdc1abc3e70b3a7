// Magnetometer hard and soft iron from the recording itself, removed before the estimators run
// (docs/calibration.md):
//  - one-axis rotation (a turntable, the paper's Fig. 4): the samples of the motion phase trace a
//    circle in a plane perpendicular to the rotation axis. The plane is fitted to the samples
//    themselves (not assumed to be the sensor x-y plane: a sensor mounted 1.5° off the table axis
//    would otherwise see B_v·sin 1.5° of its vertical field taken for hard iron), checked against
//    the gyro's rotation axis and the gravity the accelerometer sees at rest, and the circle, or
//    the ellipse of an in-plane soft iron, is fitted in it. The offset along the axis cannot be
//    observed from one axis: it stays in the samples;
//  - any other motion: the gated ellipsoid over the whole recording (estimate_hard_iron_ellipsoid).
// A fit that the gates of estimators/mag_calibration.hpp refuse leaves the samples as measured
// and says why.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "estimators/mag_calibration.hpp"
#include "estimators/recording.hpp"
#include "estimators/types.hpp"

namespace imurig::analysis {

struct HardIronEstimate {
  /// Subtracted from every magnetometer sample: in-plane only for a one-axis rotation.
  Vec3 offset_uT = Vec3::Zero();
  /// Applied after the offset, m' = correction · (m − offset): the in-plane soft iron W⁻¹ of an
  /// ellipse fit (identity along the axis), identity for a circle or an ellipsoid.
  Mat3 correction = Mat3::Identity();
  double radius_uT = 0.0;  // circle: the field perpendicular to the axis; ellipsoid: |B|
  double rms_residual_uT = 0.0;
  std::size_t points = 0;
  bool applied = false;             // false: no usable fit, samples left as measured (see `reason`)
  std::string reason;               // why not applied
  est::MagCalibration calibration;  // the fit with its status and quality metrics

  // One-axis rotation: the plane of the magnetometer's circle and its checks.
  Vec3 plane_normal_s = Vec3::Zero();  // unit, sensor axes, along the gyro's rotation axis
  double plane_tilt_sigma_deg = std::numeric_limits<double>::quiet_NaN();  // its standard error
  double normal_to_gyro_axis_deg = std::numeric_limits<double>::quiet_NaN();
  double normal_to_gravity_deg = std::numeric_limits<double>::quiet_NaN();  // NaN: no rest
  /// The plane disagrees with the gyro axis or gravity beyond PlaneTolerances (a disturbed field,
  /// a loose mounting, a table that is not level): applied, but the record says so.
  std::string plane_warning;
};

/// How far the magnetometer circle's plane may tilt from the gyro's rotation axis and from the
/// gravity at rest before the fit is flagged. Noise tilts the fitted plane by about
/// σ_m/(R·√(N/2)) (0.03° for 0.3 µT on a 9.4 µT circle of 10,000 samples); what a healthy sensor
/// adds is larger: a soft iron's cross terms of 1–2 % tilt the plane by as much (1.3° on the
/// `realistic` profile), the gyro's cross-axis sensitivity is ±1 % (BNO055 datasheet, Table 0-2),
/// and the accelerometer's zero-g offset of up to ±80 mg turns gravity by up to 4.6°. Beyond
/// these the plane is not the rotation's (a field that moves, a mounting that slipped).
struct PlaneTolerances {
  double max_normal_to_gyro_axis_deg = 3.0;
  double max_normal_to_gravity_deg = 5.0;
};

/// One-axis rotation: the plane, then the ellipse (in-plane soft iron and offset) fitted to the
/// magnetometer samples in [start_ns, end_ns], or the circle when the ellipse's gates refuse it
/// (too short an arc, too few samples, an undetermined soft iron). `gyro_axis_s`: the main axis
/// of the rotation, the gyro bias removed (sensor axes, any sign); `gravity_s`: the specific
/// force at rest (sensor axes), or nullopt without a rest.
HardIronEstimate estimate_hard_iron_in_plane(const ImuRecording& recording, std::int64_t start_ns,
                                             std::int64_t end_ns, const Vec3& gyro_axis_s,
                                             const std::optional<Vec3>& gravity_s,
                                             const PlaneTolerances& tolerances = {});

/// Fits an ellipsoid (hard iron in 3-D and the 3×3 soft iron) to every magnetometer sample of a
/// recording whose motion is not about one axis (hand-held, tumbling). Its offset is applied
/// only when the samples cover the sphere (est::MagGates: at least half of 72 equal-area cells,
/// thickness ratio ≥ 0.1), the fit passes every other gate, and the offset is larger than the
/// fit's rms residual; else the samples stay as measured and `reason` says why. The soft iron is
/// recorded, not applied: a hand-held motion's partial coverage determines it poorly (on a real
/// trial, applying it cost the best filter 0.7° of total error).
HardIronEstimate estimate_hard_iron_ellipsoid(const ImuRecording& recording);

/// m' = correction · (m − offset) for every magnetometer sample when the estimate is applied.
void remove_hard_iron(ImuRecording& recording, const HardIronEstimate& estimate);

}  // namespace imurig::analysis
