// 2-D soft iron: the ellipse traced by the magnetometer's x-y samples on a one-axis turntable
// when the sensor's soft iron (and scale differences of its axes) distort the circle of Fig. 4.
//
// Model m = W h + b in the plane, |h| = R: the points lie on the ellipse ‖W⁻¹(m − b)‖ = R.
// Only W Wᵀ is determined by the data (a rotation of h is a heading offset, invisible to the
// fit), and only up to the scale that R absorbs; the fit reports the symmetric positive definite
// W with det W = 1, so the calibrated circle keeps the ellipse's area (R = √(a·b), a and b the
// semi-axes).
//
// Method: the numerically stable direct least-squares ellipse fit of Halíř & Flusser (1998), a
// reformulation of Fitzgibbon, Pilu & Fisher (1999), on centred and scaled points, gives the
// start; Levenberg–Marquardt then minimises the radial residuals of the calibrated field,
// e_i = ‖W⁻¹(m_i − b)‖ − R (estimators/quadric_fit_detail.hpp). When the direct fit does not
// return an ellipse (possible on very noisy or short arcs) the Taubin circle is the start.
//
// Low-level fit: refuses only what is degenerate (too few points, non-finite, all equal,
// collinear, no ellipse). Coverage and residual gates: estimators/mag_calibration.hpp.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string_view>

namespace imurig::est {

enum class EllipseFitStatus {
  kOk,
  kTooFewPoints,  // fewer than 6 points (5 parameters and one degree of freedom for the residual)
  kNonFinite,     // NaN or ±inf in a point
  kConstant,      // all points equal
  kCollinear,     // points on a line: no finite ellipse
  kNotAnEllipse,  // neither the direct fit nor the refinement found a bounded ellipse
};

std::string_view to_string(EllipseFitStatus status);

struct EllipseFitOptions {
  int max_iterations = 200;
  double step_tolerance = 1e-12;  // relative Levenberg–Marquardt step at which to stop
};

struct EllipseFit {
  EllipseFitStatus status = EllipseFitStatus::kOk;
  std::size_t points = 0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();         // b, the points' unit (µT)
  Eigen::Matrix2d soft_iron = Eigen::Matrix2d::Identity();  // W: symmetric, det W = 1
  double radius = 0.0;                                      // R = |h| after calibration
  double rms_residual = 0.0;  // RMS of ‖W⁻¹(p_i − b)‖ − R, the points' unit
  // Standard errors from σ̂² (JᵀJ)⁻¹ (σ̂² = Σ e² / (n − 5)); +inf when JᵀJ is singular.
  Eigen::Vector2d centre_sigma = Eigen::Vector2d::Zero();
  Eigen::Matrix2d soft_iron_sigma = Eigen::Matrix2d::Zero();
  double radius_sigma = 0.0;
  double condition_number = 0.0;  // of JᵀJ with unit-norm columns
  int iterations = 0;
  bool converged = false;
  bool direct_start = false;  // true: started from the direct ellipse fit; false: from the circle

  /// Calibrated point W⁻¹(p − b) (|·| = R on the ellipse).
  Eigen::Vector2d calibrate(const Eigen::Vector2d& p) const {
    return soft_iron.inverse() * (p - centre);
  }
};

/// Ellipse fit as described above. Never throws; fixed-size memory only.
EllipseFit fit_ellipse(std::span<const Eigen::Vector2d> points,
                       const EllipseFitOptions& options = {}) noexcept;

}  // namespace imurig::est
