#include "estimators/ellipsoid_fit.hpp"

#include <cmath>
#include <optional>

#include "estimators/quadric_fit_detail.hpp"

namespace imurig::est {
namespace {

using detail::Frame;

constexpr std::size_t kMinEllipsoidPoints = 12;

struct EllipsoidStart {
  Vec3 centre;  // scaled frame
  Mat3 shape;   // L with ‖L (q − c)‖ = 1
};

using Vec10 = Eigen::Matrix<double, 10, 1>;
using Mat10 = Eigen::Matrix<double, 10, 10>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat4 = Eigen::Matrix4d;

// Quadric a x² + b y² + c z² + 2f yz + 2g xz + 2h xy + 2p x + 2q y + 2r z + d = 0 as the
// centre c and the A of (q − c)ᵀ A (q − c) = 1; nullopt unless it is a bounded ellipsoid.
std::optional<EllipsoidStart> ellipsoid_of(const Vec10& v) {
  Mat3 m;
  m << v(0), v(5), v(4),  //
      v(5), v(1), v(3),   //
      v(4), v(3), v(2);
  const Vec3 lin(v(6), v(7), v(8));
  const std::optional<Eigen::MatrixXd> centre_solved = dense::solve_full_pivot(m, -lin);
  if (!centre_solved) return std::nullopt;  // a singular M is no ellipsoid
  const Vec3 centre = *centre_solved;
  const double at_centre = v(9) - centre.dot(m * centre);  // d − cᵀMc, since M c = −lin
  const Mat3 a = m / -at_centre;
  if (!centre.allFinite() || !a.allFinite() || !detail::positive_definite<3>(a)) {
    return std::nullopt;
  }
  return EllipsoidStart{centre, detail::spd_sqrt<3>(a)};
}

// Li & Griffiths (2004): minimise ‖D v‖² subject to vᵀ C v = 1 (k = 4). With S = DᵀD split into
// the quadratic (6) and linear (4) parts, v1 is the eigenvector of C1⁻¹(S11 − S12 S22⁻¹ S21) of
// the largest eigenvalue and v2 = −S22⁻¹ S21 v1.
std::optional<EllipsoidStart> direct_fit(std::span<const Vec3> points, const Frame<3>& frame) {
  Mat10 s = Mat10::Zero();
  for (const Vec3& p : points) {
    const Vec3 q = (p - frame.mean) / frame.scale;
    Vec10 d;
    d << q.x() * q.x(), q.y() * q.y(), q.z() * q.z(), 2.0 * q.y() * q.z(), 2.0 * q.x() * q.z(),
        2.0 * q.x() * q.y(), 2.0 * q.x(), 2.0 * q.y(), 2.0 * q.z(), 1.0;
    s.noalias() += d * d.transpose();
  }
  const Mat6 s11 = s.topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 4> s12 = s.topRightCorner<6, 4>();
  const Mat4 s22 = s.bottomRightCorner<4, 4>();
  const std::optional<Eigen::MatrixXd> s22_solved = dense::solve_full_pivot(s22, s12.transpose());
  if (!s22_solved) return std::nullopt;
  const Eigen::Matrix<double, 4, 6> t = -*s22_solved;
  const Mat6 reduced = s11 + s12 * t;
  constexpr double k = 4.0;
  Mat6 c = Mat6::Zero();
  c.topLeftCorner<3, 3>().setConstant(k / 2.0 - 1.0);
  c.topLeftCorner<3, 3>().diagonal().setConstant(-1.0);
  c.bottomRightCorner<3, 3>().diagonal().setConstant(-k);
  const std::optional<Eigen::MatrixXd> c_inverse = dense::inverse_full_pivot(c);
  if (!c_inverse) return std::nullopt;
  const std::optional<dense::GeneralEigen> eig = dense::general_eigen(*c_inverse * reduced);
  if (!eig) return std::nullopt;
  // The ellipsoid's eigenvalue is the one positive eigenvalue; for points exactly on an ellipsoid
  // it is zero (M v = 0), and rounding, whose sign and size depend on the compiler's operation
  // order, may leave it slightly negative or with a tiny imaginary part. Both are judged against
  // the largest |λ|; ellipsoid_of() then checks that the quadric really is an ellipsoid.
  const double scale = eig->values.cwiseAbs().maxCoeff();
  const double rounding = 1e-9 * scale;
  int best = -1;
  for (int i = 0; i < 6; ++i) {
    if (std::abs(eig->values(i).imag()) > rounding) continue;
    if (best < 0 || eig->values(i).real() > eig->values(best).real()) best = i;
  }
  if (best < 0 || !(eig->values(best).real() > -rounding)) return std::nullopt;
  Vec10 v;
  v.head<6>() = eig->vectors.col(best).real();
  v.tail<4>() = t * v.head<6>();
  return ellipsoid_of(v);
}

// Fallback: least-squares sphere, ‖q‖² = 2 qᵀc + k (linear in c, k), R² = k + ‖c‖².
std::optional<EllipsoidStart> sphere_fit(std::span<const Vec3> points, const Frame<3>& frame) {
  Mat4 ata = Mat4::Zero();
  Eigen::Vector4d atb = Eigen::Vector4d::Zero();
  for (const Vec3& p : points) {
    const Vec3 q = (p - frame.mean) / frame.scale;
    const Eigen::Vector4d row(2.0 * q.x(), 2.0 * q.y(), 2.0 * q.z(), 1.0);
    ata.noalias() += row * row.transpose();
    atb += row * q.squaredNorm();
  }
  const std::optional<Eigen::MatrixXd> solved = dense::solve_full_pivot(ata, atb);
  if (!solved) return std::nullopt;
  const Eigen::Vector4d x = *solved;
  const Vec3 centre = x.head<3>();
  const double r2 = x(3) + centre.squaredNorm();
  if (!(r2 > 0.0) || !centre.allFinite()) return std::nullopt;
  return EllipsoidStart{centre, Mat3::Identity() / std::sqrt(r2)};
}

}  // namespace

std::string_view to_string(EllipsoidFitStatus status) {
  switch (status) {
    case EllipsoidFitStatus::kOk:
      return "ok";
    case EllipsoidFitStatus::kTooFewPoints:
      return "too few points (an ellipsoid fit needs at least 12)";
    case EllipsoidFitStatus::kNonFinite:
      return "a point is NaN or infinite";
    case EllipsoidFitStatus::kConstant:
      return "all points are equal";
    case EllipsoidFitStatus::kPlanar:
      return "the points are planar (one-axis rotation): the third axis is not determined";
    case EllipsoidFitStatus::kNotAnEllipsoid:
      return "the points do not determine a bounded ellipsoid";
  }
  return "?";
}

EllipsoidFit fit_ellipsoid(std::span<const Vec3> points,
                           const EllipsoidFitOptions& options) noexcept {
  EllipsoidFit fit;
  fit.points = points.size();
  if (points.size() < kMinEllipsoidPoints) {
    fit.status = EllipsoidFitStatus::kTooFewPoints;
    return fit;
  }
  Frame<3> frame;
  if (!detail::make_frame<3>(points, frame)) {
    fit.status = EllipsoidFitStatus::kNonFinite;
    return fit;
  }
  if (frame.scale == 0.0) {
    fit.status = EllipsoidFitStatus::kConstant;
    return fit;
  }
  const Vec3 scatter = detail::scatter_eigenvalues<3>(points, frame);
  fit.thickness_ratio = scatter(2) > 0.0 ? std::sqrt(std::max(scatter(0), 0.0) / scatter(2)) : 0.0;
  if (!(fit.thickness_ratio >= options.min_thickness_ratio) || !(scatter(0) > 0.0)) {
    fit.status = EllipsoidFitStatus::kPlanar;
    return fit;
  }

  std::optional<EllipsoidStart> start = direct_fit(points, frame);
  fit.direct_start = start.has_value();
  if (!start) start = sphere_fit(points, frame);
  if (!start) {
    fit.status = EllipsoidFitStatus::kNotAnEllipsoid;
    return fit;
  }
  const detail::Refined<3> refined =
      detail::refine<3>(points, frame, detail::pack<3>(start->centre, start->shape),
                        options.max_iterations, options.step_tolerance);
  const detail::Geometry<3> g = detail::geometry_of<3>(refined.theta, frame);
  if (!g.centre.allFinite() || !g.soft_iron.allFinite() || !std::isfinite(g.radius) ||
      !(g.radius > 0.0)) {
    fit.status = EllipsoidFitStatus::kNotAnEllipsoid;
    return fit;
  }
  const detail::Sigmas<3> sigmas = detail::sigmas_of<3>(refined, frame, points.size());
  fit.centre = g.centre;
  fit.soft_iron = g.soft_iron;
  fit.radius = g.radius;
  fit.rms_residual = detail::rms_residual_of<3>(refined, frame, points.size());
  fit.centre_sigma = sigmas.centre;
  fit.soft_iron_sigma = sigmas.soft_iron;
  fit.radius_sigma = sigmas.radius;
  fit.condition_number = detail::equilibrated_condition<3>(refined.normal.jtj);
  fit.iterations = refined.iterations;
  fit.converged = refined.converged;
  fit.status = EllipsoidFitStatus::kOk;
  return fit;
}

}  // namespace imurig::est
