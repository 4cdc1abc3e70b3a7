// 3-D hard and soft iron: the ellipsoid ‖W⁻¹(m − b)‖ = R on which magnetometer samples lie when
// the sensor is turned through (a good part of) all orientations in a constant field.
//
// Model m = W h + b, |h| = R = |B|. As in 2-D only W Wᵀ and the product with R are determined;
// the fit reports the symmetric positive definite W with det W = 1 (volume preserving).
//
// Method: Li & Griffiths (2004), "Least squares ellipsoid specific fitting": the algebraic
// quadric fit under the constraint kJ − I² = 1 with k = 4, which guarantees an ellipsoid whenever
// its shortest axis is at least half its longest (any plausible soft iron), on centred and scaled
// points; Levenberg–Marquardt then minimises the radial residuals e_i = ‖W⁻¹(m_i − b)‖ − R
// (estimators/quadric_fit_detail.hpp). A least-squares sphere is the fallback start.
//
// Refusals: too few points, non-finite, all equal, and planar data: a one-axis table rotation
// traces a plane circle on which infinitely many ellipsoids fit (the z offset and the z column of
// W are not observable; use a flipped pair, estimators/mag_calibration.hpp). Planarity is measured
// as the thickness ratio √(λmin/λmax) of the points' scatter matrix.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

#include "estimators/types.hpp"

namespace imurig::est {

enum class EllipsoidFitStatus {
  kOk,
  kTooFewPoints,    // fewer than 12 points (9 parameters, and a residual)
  kNonFinite,       // NaN or ±inf in a point
  kConstant,        // all points equal
  kPlanar,          // thickness ratio below EllipsoidFitOptions::min_thickness_ratio
  kNotAnEllipsoid,  // no bounded ellipsoid found
};

std::string_view to_string(EllipsoidFitStatus status);

struct EllipsoidFitOptions {
  // √(λmin/λmax) of the centred scatter below which the points count as planar. A turntable
  // circle has the noise as its thickness: 0.3 µT against R/√2 = 6.6 µT (the paper's 9.4 µT
  // horizontal field) is 0.045, so 0.1 refuses it with margin, while points spread over even a
  // quarter of the sphere have ratios above 0.3.
  double min_thickness_ratio = 0.1;
  int max_iterations = 200;
  double step_tolerance = 1e-12;
};

struct EllipsoidFit {
  EllipsoidFitStatus status = EllipsoidFitStatus::kOk;
  std::size_t points = 0;
  Vec3 centre = Vec3::Zero();         // b, the points' unit (µT)
  Mat3 soft_iron = Mat3::Identity();  // W: symmetric, det W = 1
  double radius = 0.0;                // R = |h| after calibration
  double rms_residual = 0.0;          // RMS of ‖W⁻¹(p_i − b)‖ − R
  double thickness_ratio = 0.0;       // √(λmin/λmax) of the scatter (computed before refusing)
  Vec3 centre_sigma = Vec3::Zero();  // standard errors, σ̂² (JᵀJ)⁻¹, σ̂² = Σ e² / (n − 9)
  Mat3 soft_iron_sigma = Mat3::Zero();  // +inf when JᵀJ is singular
  double radius_sigma = 0.0;
  double condition_number = 0.0;  // of JᵀJ with unit-norm columns
  int iterations = 0;
  bool converged = false;
  bool direct_start = false;  // true: started from Li & Griffiths; false: from the sphere

  /// Calibrated point W⁻¹(p − b).
  Vec3 calibrate(const Vec3& p) const { return soft_iron.inverse() * (p - centre); }
};

/// Ellipsoid fit as described above. Never throws; fixed-size memory only.
EllipsoidFit fit_ellipsoid(std::span<const Vec3> points,
                           const EllipsoidFitOptions& options = {}) noexcept;

}  // namespace imurig::est
