// Circle fits for the magnetometer hard iron on a one-axis turntable (paper Fig. 4): the x-y
// samples of a rotation trace a circle whose centre is the hard-iron offset and whose radius is
// the horizontal field seen by the sensor.
//
// Taubin's fit (Taubin 1991) minimises Σ P(p_i)², P = A z + B x + C y + D with z = x² + y², under
// the constraint mean ‖∇P‖² = 1, which for centred data is 4A² M_z + B² + C² = 1. It is nearly
// unbiased on arcs, unlike Kåsa's fit, which shrinks the circle on short arcs. Solved as
// in Chernov ("Circular and Linear Regression", 2010; Al-Sharadqah & Chernov 2009, the "Hyper"
// paper, whose TaubinNewton code this follows): centre and scale the data, reduce it to its
// moments, and find the smallest root of the characteristic cubic by Newton's method from x = 0.
//
// The geometric fit minimises Σ d_i², d_i = ‖p_i − c‖ − R, the maximum-likelihood circle for
// isotropic Gaussian noise, by Levenberg–Marquardt from the Taubin solution (Chernov 2010 §4.5,
// Chernov & Lesort 2005 "Least squares fitting of circles"). Its normal matrix JᵀJ gives the
// parameters' covariance σ̂²(JᵀJ)⁻¹ and a condition number that measures how well the data
// determine the circle (2 for a full circle, growing like θ⁻⁴ on an arc of θ rad).
//
// These are the low-level fits: they refuse only what is algebraically degenerate. Quality gates
// (angular coverage, residual, expected radius) are in estimators/mag_calibration.hpp.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string_view>

namespace imurig::est {

enum class CircleFitStatus {
  kOk,
  kTooFewPoints,  // fewer than 3 points
  kNonFinite,     // NaN or ±inf in a point (or sums that overflow)
  kCollinear,     // points on a line or all equal: no finite circle
};

std::string_view to_string(CircleFitStatus status);

enum class CircleFitMethod {
  kTaubin,     // algebraic (Taubin 1991)
  kGeometric,  // Levenberg–Marquardt on the geometric distances, started from Taubin
};

struct CircleFit {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // same unit as the points (µT)
  double radius = 0.0;
  double rms_residual = 0.0;                      // RMS of ‖p_i − centre‖ − radius
  std::size_t points = 0;                         // number of points given
  CircleFitStatus status = CircleFitStatus::kOk;  // centre/radius/residual are 0 unless kOk
  CircleFitMethod method = CircleFitMethod::kTaubin;
  // Covariance of (centre x, centre y, radius) = σ̂² (JᵀJ)⁻¹ with σ̂² = Σ d_i² / (n − 3), J the
  // Jacobian of the geometric residuals at this circle (zero for n ≤ 3 or an exact fit).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // λmax/λmin of JᵀJ (dimensionless: J's rows are unit vectors and −1); +inf when singular.
  double condition_number = 0.0;
  int iterations = 0;     // Levenberg–Marquardt iterations (0 for kTaubin)
  bool converged = true;  // false: the iteration limit was hit (the best circle is returned)
};

/// Taubin's algebraic circle fit. Fixed memory (a few passes over the points, moments only).
CircleFit fit_circle_taubin(std::span<const Eigen::Vector2d> points) noexcept;

struct CircleRefineOptions {
  int max_iterations = 100;
  double step_tolerance = 1e-12;  // stop when the step is below this, relative to the radius
};

/// Geometric (maximum-likelihood) circle: Levenberg–Marquardt on d_i = ‖p_i − c‖ − R from
/// `start` (normally the Taubin fit of the same points). A step is accepted only if it lowers
/// Σ d_i², so the result is never worse than the start. Returns `start` unchanged when it is not
/// kOk. Fixed memory, no allocation.
CircleFit refine_circle_geometric(std::span<const Eigen::Vector2d> points, const CircleFit& start,
                                  const CircleRefineOptions& options = {}) noexcept;

/// Taubin, then the geometric refinement.
CircleFit fit_circle_geometric(std::span<const Eigen::Vector2d> points,
                               const CircleRefineOptions& options = {}) noexcept;

/// RMS of the geometric residuals d_i = ‖p_i − centre‖ − radius (0 for no points).
double circle_rms_residual(std::span<const Eigen::Vector2d> points, const Eigen::Vector2d& centre,
                           double radius) noexcept;

}  // namespace imurig::est
