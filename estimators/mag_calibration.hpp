// Magnetometer calibration with quality gates: hard iron from a turntable rotation (circle, paper
// Fig. 4), 2-D soft iron (ellipse), the z offset from a pair of runs with the sensor flipped, and
// the full 3-D hard + soft iron (ellipsoid) for data covering the sphere. docs/calibration.md.
//
// Model m = W h + b (b hard iron, W soft iron, h the field in sensor axes); calibrated
// h = W⁻¹(m − b). A one-axis rotation determines only the x-y part; b_z comes from the flipped
// pair, b_z = (level up + level down)/2, or from an ellipsoid fit.
//
// Every calibration returns a status and its quality metrics and never throws on bad data: it
// refuses, with a status and a message naming the gate and the values, whatever cannot determine
// the calibration (too few points, NaN, constant channels, collinear or planar points, a short
// arc, poor sphere coverage, an ill-conditioned or undetermined fit, a poor fit, a radius far
// from the expected field). Metrics are filled as far as they could be computed.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "estimators/types.hpp"

namespace imurig::est {

enum class MagFitModel {
  kCircle,     // hard iron x-y (Taubin + geometric LM); W = I
  kEllipse,    // hard iron x-y and the 2×2 soft iron (direct ellipse fit + LM)
  kEllipsoid,  // 3-D hard iron and 3×3 soft iron (Li & Griffiths + LM)
};

std::string_view to_string(MagFitModel model);                          // "circle", ...
std::optional<MagFitModel> parse_mag_fit_model(std::string_view name);  // nullopt: unknown

enum class MagCalStatus {
  kOk,
  kTooFewPoints,    // fewer points than the model's gate
  kNonFinite,       // a sample is NaN or infinite
  kConstantData,    // a channel the model uses is constant (stuck sensor or not real data)
  kDegenerate,      // collinear points, or no bounded ellipse/ellipsoid
  kPlanar,          // 3-D fit on planar data (one-axis rotation)
  kShortArc,        // 2-D: the covered arc is below the gate
  kPoorCoverage,    // 3-D: too few of the sphere's cells are occupied
  kIllConditioned,  // condition number of JᵀJ above the gate
  kUndetermined,    // a parameter's standard error above the gate
  kPoorFit,         // residual RMS / radius above the gate
  kRadiusMismatch,  // radius differs from the expected field by more than the gate
  kNotConverged,    // Levenberg–Marquardt hit its iteration limit
  kNotFlipped,      // flipped pair: the accelerometer says the sensor was not turned over
};

std::string_view to_string(MagCalStatus status);  // identifier, e.g. "short_arc"

/// Quality gates. Reasons for each threshold: docs/calibration.md "Quality gates".
struct MagGates {
  std::size_t min_points_circle = 20;
  std::size_t min_points_ellipse = 30;
  std::size_t min_points_ellipsoid = 100;
  double min_arc_circle_rad = kPi;  // covered arc around the centre, 2-D
  double min_arc_ellipse_rad = 1.5 * kPi;
  double min_sphere_coverage = 0.5;      // occupied fraction of 72 equal-area cells, 3-D
  double min_thickness_ratio = 0.1;      // 3-D: √(λmin/λmax) of the scatter
  double max_condition = 1e6;            // of JᵀJ (column-equilibrated for the quadrics)
  double max_centre_sigma_ratio = 0.01;  // standard error of b / radius
  double max_soft_iron_sigma = 0.01;     // standard error of any entry of W (det W = 1)
  double max_rms_ratio = 0.1;            // residual RMS / radius
  double max_radius_mismatch = 0.3;      // |R / expected − 1|, when an expected field is given
  double min_flip_acc_z_mps2 = 0.5 * kGravity;  // |mean f_z| of each run of a flipped pair
};

struct MagCalOptions {
  MagGates gates;
  // Expected radius, µT: the horizontal field for the 2-D models, |B| for the ellipsoid; NaN:
  // not known, the radius gate is skipped.
  double expected_radius_uT = std::numeric_limits<double>::quiet_NaN();
};

/// Quality metrics; NaN where a metric does not apply or could not be computed.
struct MagQuality {
  std::size_t points = 0;
  double arc_rad = std::numeric_limits<double>::quiet_NaN();  // 2-D: 2π − largest angular gap
  int cells_occupied = 0;  // 2-D: 30° sectors of 12; 3-D: equal-area cells of 72
  int cells_total = 0;
  double sphere_coverage = std::numeric_limits<double>::quiet_NaN();  // 3-D: occupied fraction
  double thickness_ratio = std::numeric_limits<double>::quiet_NaN();  // 3-D planarity measure
  double condition_number = std::numeric_limits<double>::quiet_NaN();
  double rms_residual_uT = std::numeric_limits<double>::quiet_NaN();
  double rms_ratio = std::numeric_limits<double>::quiet_NaN();  // rms_residual / radius
  double radius_uT = std::numeric_limits<double>::quiet_NaN();
  double radius_sigma_uT = std::numeric_limits<double>::quiet_NaN();
  double expected_radius_uT = std::numeric_limits<double>::quiet_NaN();
  double radius_mismatch = std::numeric_limits<double>::quiet_NaN();  // R / expected − 1
  Vec3 hard_iron_sigma_uT = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  double soft_iron_sigma = std::numeric_limits<double>::quiet_NaN();  // largest entry's σ
  int iterations = 0;
  bool converged = false;
};

/// Flipped-pair result: the z offset from a run in the primary mounting and one turned over.
struct ZOffsetEstimate {
  MagCalStatus status = MagCalStatus::kOk;
  std::string message;
  double z_offset_uT = 0.0;        // b_z = (level_primary + level_flipped) / 2
  double z_offset_sigma_uT = 0.0;  // from the two levels' standard errors
  double level_primary_uT = 0.0;   // mean m_z with the in-plane coupling removed (see .cpp)
  double level_flipped_uT = 0.0;
  double half_difference_uT = 0.0;  // (level_flipped − level_primary)/2: ±S_zz·B_v
  Eigen::Vector2d centre_primary_uT = Eigen::Vector2d::Zero();  // x-y circle centres
  Eigen::Vector2d centre_flipped_uT = Eigen::Vector2d::Zero();
  // centre_flipped − centre_primary: 2·W_xy,z·B_v (z-to-x-y soft iron); zero without it.
  Eigen::Vector2d centre_shift_uT = Eigen::Vector2d::Zero();
  MagQuality primary;  // quality of the two circle fits
  MagQuality flipped;

  bool ok() const { return status == MagCalStatus::kOk; }
};

struct MagCalibration {
  MagCalStatus status = MagCalStatus::kOk;
  std::string message;  // empty when ok; otherwise every failed gate with its values
  MagFitModel model = MagFitModel::kCircle;
  Vec3 hard_iron_uT = Vec3::Zero();   // b; z = 0 unless z_determined
  Mat3 soft_iron = Mat3::Identity();  // W (det 1 over the fitted block; identity elsewhere)
  bool z_determined = false;          // b_z from an ellipsoid or a flipped pair
  double radius_uT = 0.0;             // |h| after calibration (2-D: the horizontal part)
  MagQuality quality;
  std::optional<ZOffsetEstimate> z_pair;  // set by calibrate_mag_turntable with a flipped run

  bool ok() const { return status == MagCalStatus::kOk; }
  /// Calibrated field W⁻¹(m − b).
  Vec3 apply(const Vec3& m_uT) const { return soft_iron.inverse() * (m_uT - hard_iron_uT); }
};

/// Fits `model` to the samples (sensor frame, µT) and applies the gates.
MagCalibration calibrate_mag(std::span<const Vec3> samples, MagFitModel model,
                             const MagCalOptions& options = {});

/// Mean specific force of each run, when the recordings have an accelerometer: the flip check.
struct FlipEvidence {
  std::optional<Vec3> acc_primary_mps2;
  std::optional<Vec3> acc_flipped_mps2;
};

/// z offset from two turntable rotations, the second with the sensor turned over about a
/// horizontal axis (so the table-axis field component changes sign in sensor z):
/// b_z = (level_primary + level_flipped)/2. Each level is the intercept of
/// m_z = level + α cos φ + β sin φ over the run (φ the angle around the run's x-y circle
/// centre), which removes the x-y → z soft-iron coupling even on an incomplete last turn.
/// Refuses when either circle fit is refused, or when `evidence` shows no flip.
ZOffsetEstimate z_offset_from_flipped_pair(std::span<const Vec3> primary,
                                           std::span<const Vec3> flipped,
                                           const FlipEvidence& evidence = {},
                                           const MagCalOptions& options = {});

/// The turntable calibration: `model` (circle or ellipse) on the primary rotation, and with a
/// non-empty `flipped` run the z offset from the pair (hard_iron_uT.z, z_determined). For
/// kEllipsoid the two runs are pooled into one ellipsoid fit. Refused when either part is.
MagCalibration calibrate_mag_turntable(std::span<const Vec3> primary, std::span<const Vec3> flipped,
                                       MagFitModel model, const MagCalOptions& options = {},
                                       const FlipEvidence& evidence = {});

}  // namespace imurig::est
