// Algebraic circle fit for the magnetometer hard iron on a one-axis turntable (paper Fig. 4): the
// x-y samples of a rotation trace a circle whose centre is the hard-iron offset and whose radius
// is the horizontal field seen by the sensor.
//
// Taubin's fit (Taubin 1991) minimises Σ P(p_i)², P = A z + B x + C y + D with z = x² + y², under
// the constraint mean ‖∇P‖² = 1, which for centred data is 4A² M_z + B² + C² = 1. It is nearly
// unbiased on arcs, unlike Kåsa's fit, which shrinks the circle on short arcs. Solved as
// in Chernov ("Circular and Linear Regression", 2010; Al-Sharadqah & Chernov 2009, the "Hyper"
// paper, whose TaubinNewton code this follows): centre and scale the data, reduce it to its
// moments, and find the smallest root of the characteristic cubic by Newton's method from x = 0.
// The structure (frame, moments, root, back-transform, residual) is meant to take a geometric
// Levenberg–Marquardt refinement and quality gates on top.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>

namespace imurig::est {

enum class CircleFitStatus {
  kOk,
  kTooFewPoints,  // fewer than 3 points
  kNonFinite,     // NaN or ±inf in a point (or sums that overflow)
  kCollinear,     // points on a line or all equal: no finite circle
};

struct CircleFit {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // same unit as the points (µT)
  double radius = 0.0;
  double rms_residual = 0.0;                      // RMS of ‖p_i − centre‖ − radius
  std::size_t points = 0;                         // number of points given
  CircleFitStatus status = CircleFitStatus::kOk;  // centre/radius/residual are 0 unless kOk
};

/// Taubin's algebraic circle fit. Fixed memory (a few passes over the points, moments only).
CircleFit fit_circle_taubin(std::span<const Eigen::Vector2d> points) noexcept;

/// RMS of the geometric residuals d_i = ‖p_i − centre‖ − radius (0 for no points).
double circle_rms_residual(std::span<const Eigen::Vector2d> points, const Eigen::Vector2d& centre,
                           double radius) noexcept;

}  // namespace imurig::est
