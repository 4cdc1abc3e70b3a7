#include "estimators/ellipse_fit.hpp"

#include <cmath>
#include <optional>

#include "estimators/circle_fit.hpp"
#include "estimators/quadric_fit_detail.hpp"

namespace imurig::est {
namespace {

using detail::Frame;
using detail::MatD;
using detail::ParamVec;
using detail::VecD;

constexpr std::size_t kMinEllipsePoints = 6;
constexpr double kEllipseCollinearRelTol = 1e-12;  // λmin/λmax of the scatter below: a line

struct EllipseStart {
  Eigen::Vector2d centre;  // scaled frame
  Eigen::Matrix2d shape;   // L with ‖L (q − c)‖ = 1
};

// Halíř & Flusser (1998), "Numerically stable direct least squares fitting of ellipses": the conic
// a x² + b xy + c y² + d x + e y + f = 0 minimising the algebraic distance under 4ac − b² = 1,
// split into its quadratic (D1) and linear (D2) parts so that only a 3×3 eigenproblem remains.
std::optional<EllipseStart> direct_fit(std::span<const Eigen::Vector2d> points,
                                       const Frame<2>& frame) {
  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d s3 = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d q = (p - frame.mean) / frame.scale;
    const Eigen::Vector3d d1(q.x() * q.x(), q.x() * q.y(), q.y() * q.y());
    const Eigen::Vector3d d2(q.x(), q.y(), 1.0);
    s1.noalias() += d1 * d1.transpose();
    s2.noalias() += d1 * d2.transpose();
    s3.noalias() += d2 * d2.transpose();
  }
  const std::optional<Eigen::MatrixXd> s3_solved = dense::solve_full_pivot(s3, s2.transpose());
  if (!s3_solved) return std::nullopt;
  const Eigen::Matrix3d t = -*s3_solved;
  const Eigen::Matrix3d m = s1 + s2 * t;
  // C1⁻¹ M with C1 = [[0, 0, 2], [0, −1, 0], [2, 0, 0]].
  Eigen::Matrix3d reduced;
  reduced.row(0) = m.row(2) / 2.0;
  reduced.row(1) = -m.row(1);
  reduced.row(2) = m.row(0) / 2.0;
  const std::optional<dense::GeneralEigen> eig = dense::general_eigen(reduced);
  if (!eig) return std::nullopt;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d a1 = eig->vectors.col(k).real();
    if (!(4.0 * a1(0) * a1(2) - a1(1) * a1(1) > 0.0)) continue;  // the ellipse's eigenvector
    const Eigen::Vector3d a2 = t * a1;
    // Centre: gradient zero, [[2a, b], [b, 2c]] c = −[d, e]; then (q − c)ᵀ M (q − c) = −conic(c).
    Eigen::Matrix2d quad;
    quad << a1(0), a1(1) / 2.0, a1(1) / 2.0, a1(2);
    const std::optional<Eigen::MatrixXd> centre_solved =
        dense::solve_full_pivot(2.0 * quad, -a2.head<2>());
    if (!centre_solved) continue;
    const Eigen::Vector2d centre = *centre_solved;
    const double at_centre =
        centre.dot(quad * centre) + a2(0) * centre.x() + a2(1) * centre.y() + a2(2);
    const Eigen::Matrix2d a = quad / -at_centre;
    if (!centre.allFinite() || !a.allFinite() || !detail::positive_definite<2>(a)) continue;
    return EllipseStart{centre, detail::spd_sqrt<2>(a)};
  }
  return std::nullopt;
}

}  // namespace

std::string_view to_string(EllipseFitStatus status) {
  switch (status) {
    case EllipseFitStatus::kOk:
      return "ok";
    case EllipseFitStatus::kTooFewPoints:
      return "too few points (an ellipse fit needs at least 6)";
    case EllipseFitStatus::kNonFinite:
      return "a point is NaN or infinite";
    case EllipseFitStatus::kConstant:
      return "all points are equal";
    case EllipseFitStatus::kCollinear:
      return "the points are collinear";
    case EllipseFitStatus::kNotAnEllipse:
      return "the points do not determine a bounded ellipse";
  }
  return "?";
}

EllipseFit fit_ellipse(std::span<const Eigen::Vector2d> points,
                       const EllipseFitOptions& options) noexcept {
  EllipseFit fit;
  fit.points = points.size();
  if (points.size() < kMinEllipsePoints) {
    fit.status = EllipseFitStatus::kTooFewPoints;
    return fit;
  }
  Frame<2> frame;
  if (!detail::make_frame<2>(points, frame)) {
    fit.status = EllipseFitStatus::kNonFinite;
    return fit;
  }
  if (frame.scale == 0.0) {
    fit.status = EllipseFitStatus::kConstant;
    return fit;
  }
  const Eigen::Vector2d scatter = detail::scatter_eigenvalues<2>(points, frame);
  if (!(scatter(0) > kEllipseCollinearRelTol * scatter(1))) {
    fit.status = EllipseFitStatus::kCollinear;
    return fit;
  }

  std::optional<EllipseStart> start = direct_fit(points, frame);
  fit.direct_start = start.has_value();
  if (!start) {
    const CircleFit circle = fit_circle_taubin(points);
    if (circle.status != CircleFitStatus::kOk) {
      fit.status = EllipseFitStatus::kNotAnEllipse;
      return fit;
    }
    start = EllipseStart{(circle.centre - frame.mean) / frame.scale,
                         Eigen::Matrix2d::Identity() * (frame.scale / circle.radius)};
  }
  const detail::Refined<2> refined =
      detail::refine<2>(points, frame, detail::pack<2>(start->centre, start->shape),
                        options.max_iterations, options.step_tolerance);
  const detail::Geometry<2> g = detail::geometry_of<2>(refined.theta, frame);
  if (!g.centre.allFinite() || !g.soft_iron.allFinite() || !std::isfinite(g.radius) ||
      !(g.radius > 0.0)) {
    fit.status = EllipseFitStatus::kNotAnEllipse;
    return fit;
  }
  const detail::Sigmas<2> sigmas = detail::sigmas_of<2>(refined, frame, points.size());
  fit.centre = g.centre;
  fit.soft_iron = g.soft_iron;
  fit.radius = g.radius;
  fit.rms_residual = detail::rms_residual_of<2>(refined, frame, points.size());
  fit.centre_sigma = sigmas.centre;
  fit.soft_iron_sigma = sigmas.soft_iron;
  fit.radius_sigma = sigmas.radius;
  fit.condition_number = detail::equilibrated_condition<2>(refined.normal.jtj);
  fit.iterations = refined.iterations;
  fit.converged = refined.converged;
  fit.status = EllipseFitStatus::kOk;
  return fit;
}

}  // namespace imurig::est
