#include "estimators/circle_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace imurig::est {
namespace {

constexpr double kCollinearRelTol = 1e-12;  // λmin/λmax of the scatter matrix below: a line
constexpr int kNewtonMaxIterations = 30;
constexpr double kNewtonRelTol = 1e-14;

// Mean and scale of the points: the fit runs on (p − mean) / scale, so that every moment is of
// order one whatever the units and offset (the hard iron can be many times the radius).
struct CircleFrame {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double scale = 0.0;  // largest |coordinate| after centring; 0 when all points coincide
};

// Mean moments of the centred, scaled points (Chernov's notation M_xx ... M_zz), z = x² + y².
struct Moments {
  double xx = 0.0, yy = 0.0, xy = 0.0, xz = 0.0, yz = 0.0, zz = 0.0;
};

bool centre_and_scale(std::span<const Eigen::Vector2d> points, CircleFrame& frame) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) return false;
    sum += p;
  }
  frame.mean = sum / static_cast<double>(points.size());
  if (!frame.mean.allFinite()) return false;
  double scale = 0.0;
  for (const Eigen::Vector2d& p : points) {
    scale = std::max(scale, (p - frame.mean).cwiseAbs().maxCoeff());
  }
  frame.scale = scale;
  return std::isfinite(scale);
}

Moments moments(std::span<const Eigen::Vector2d> points, const CircleFrame& frame) {
  Moments m;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d q = (p - frame.mean) / frame.scale;
    const double z = q.squaredNorm();
    m.xx += q.x() * q.x();
    m.yy += q.y() * q.y();
    m.xy += q.x() * q.y();
    m.xz += q.x() * z;
    m.yz += q.y() * z;
    m.zz += z * z;
  }
  const double n = static_cast<double>(points.size());
  m.xx /= n;
  m.yy /= n;
  m.xy /= n;
  m.xz /= n;
  m.yz /= n;
  m.zz /= n;
  return m;
}

// Smallest non-negative root of Taubin's characteristic polynomial
//   P(x) = A0 + A1 x + A2 x² + A3 x³  (Chernov's TaubinNewton),
// by Newton's method from x = 0, where P is monotone up to the root. The guards fall back to
// x = 0, which is Kåsa's fit: still a circle, only the arc bias correction is lost.
double taubin_root(const Moments& m) {
  const double mz = m.xx + m.yy;
  const double cov_xy = m.xx * m.yy - m.xy * m.xy;
  const double a3 = 4.0 * mz;
  const double a2 = -3.0 * mz * mz - m.zz;
  const double a1 = m.zz * mz + 4.0 * cov_xy * mz - m.xz * m.xz - m.yz * m.yz - mz * mz * mz;
  const double a0 = m.xz * m.xz * m.yy + m.yz * m.yz * m.xx - m.zz * cov_xy -
                    2.0 * m.xz * m.yz * m.xy + mz * mz * cov_xy;
  double x = 0.0;
  double y = a0;
  for (int i = 0; i < kNewtonMaxIterations; ++i) {
    if (y == 0.0) return x;
    const double dy = a1 + x * (2.0 * a2 + x * 3.0 * a3);
    const double x_new = x - y / dy;
    // A negative step from 0 means the root is 0 to rounding (exact data) or the cubic is not in
    // its usual shape: either way Kåsa's x = 0 is the answer.
    if (!std::isfinite(x_new) || x_new < 0.0) return 0.0;
    const double step = std::abs(x_new - x);
    if (step <= kNewtonRelTol * x_new) return x_new;
    const double y_new = a0 + x_new * (a1 + x_new * (a2 + x_new * a3));
    if (std::abs(y_new) > std::abs(y)) {
      // |P| grew: at rounding level near the root this is noise (keep x); otherwise Newton went
      // the wrong way (Chernov's guard) and Kåsa's x = 0 is the safe answer.
      return step <= 1e-8 * x_new ? x : 0.0;
    }
    x = x_new;
    y = y_new;
  }
  return x;  // Newton from a monotone start converges in a handful of steps; 30 is a backstop
}

// Geometric residuals d_i = ‖q_i − c‖ − R of the scaled points q_i at the scaled circle (c, R):
// JᵀJ, Jᵀd and Σ d². Row i of J is [−u_iᵀ, −1], u_i the unit vector from c to q_i.
struct GeometricNormal {
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  Eigen::Vector3d jtd = Eigen::Vector3d::Zero();
  double cost = 0.0;
};

GeometricNormal geometric_normal(std::span<const Eigen::Vector2d> points, const CircleFrame& frame,
                                 const Eigen::Vector3d& theta) {
  GeometricNormal n;
  const Eigen::Vector2d c = theta.head<2>();
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d q = (p - frame.mean) / frame.scale - c;
    const double r = q.norm();
    // A point exactly at the centre has no radial direction; any unit vector is a subgradient
    // and its row contributes only through the −1 of the radius.
    const Eigen::Vector2d u = r > 0.0 ? Eigen::Vector2d(q / r) : Eigen::Vector2d::Zero();
    const Eigen::Vector3d row(-u.x(), -u.y(), -1.0);
    const double d = r - theta.z();
    n.jtj.noalias() += row * row.transpose();
    n.jtd += row * d;
    n.cost += d * d;
  }
  return n;
}

double condition_of(const Eigen::Matrix3d& jtj) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(jtj, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues()(0);
  const double hi = eig.eigenvalues()(2);
  if (!(lo > 0.0)) return std::numeric_limits<double>::infinity();
  return hi / lo;
}

// Covariance and condition number of a circle that is kOk, from the normal matrix at it.
void add_statistics(std::span<const Eigen::Vector2d> points, const CircleFrame& frame,
                    CircleFit& fit) {
  const Eigen::Vector3d theta((fit.centre.x() - frame.mean.x()) / frame.scale,
                              (fit.centre.y() - frame.mean.y()) / frame.scale,
                              fit.radius / frame.scale);
  const GeometricNormal n = geometric_normal(points, frame, theta);
  fit.condition_number = condition_of(n.jtj);
  fit.covariance.setZero();
  if (points.size() > 3 && std::isfinite(fit.condition_number)) {
    // J is dimensionless, so σ̂² in µT² times (JᵀJ)⁻¹ is the covariance in µT².
    const double sigma2 =
        n.cost * frame.scale * frame.scale / static_cast<double>(points.size() - 3);
    fit.covariance = sigma2 * n.jtj.inverse();
  }
}

}  // namespace

std::string_view to_string(CircleFitStatus status) {
  switch (status) {
    case CircleFitStatus::kOk:
      return "ok";
    case CircleFitStatus::kTooFewPoints:
      return "too few points (a circle needs at least 3)";
    case CircleFitStatus::kNonFinite:
      return "a point is NaN or infinite";
    case CircleFitStatus::kCollinear:
      return "the points are collinear or all equal";
  }
  return "?";
}

double circle_rms_residual(std::span<const Eigen::Vector2d> points, const Eigen::Vector2d& centre,
                           double radius) noexcept {
  if (points.empty()) return 0.0;
  double sum_sq = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const double d = (p - centre).norm() - radius;
    sum_sq += d * d;
  }
  return std::sqrt(sum_sq / static_cast<double>(points.size()));
}

CircleFit fit_circle_taubin(std::span<const Eigen::Vector2d> points) noexcept {
  CircleFit fit;
  fit.points = points.size();
  if (points.size() < 3) {
    fit.status = CircleFitStatus::kTooFewPoints;
    return fit;
  }
  CircleFrame frame;
  if (!centre_and_scale(points, frame)) {
    fit.status = CircleFitStatus::kNonFinite;
    return fit;
  }
  if (frame.scale == 0.0) {  // all points equal
    fit.status = CircleFitStatus::kCollinear;
    return fit;
  }
  const Moments m = moments(points, frame);
  const double mz = m.xx + m.yy;
  const double cov_xy = m.xx * m.yy - m.xy * m.xy;  // det of the scatter matrix = λmin·λmax
  if (!(cov_xy > kCollinearRelTol * mz * mz)) {
    fit.status = CircleFitStatus::kCollinear;
    return fit;
  }

  // With the root x, the centre in the scaled frame (Chernov's TaubinNewton):
  //   c = [M_xz (M_yy − x) − M_yz M_xy,  M_yz (M_xx − x) − M_xz M_xy] / (2 det),
  //   det = x² − x M_z + Cov_xy,   R² = ‖c‖² + M_z.
  const double x = taubin_root(m);
  const double det = x * x - x * mz + cov_xy;
  const Eigen::Vector2d c(m.xz * (m.yy - x) - m.yz * m.xy, m.yz * (m.xx - x) - m.xz * m.xy);
  const Eigen::Vector2d centre_scaled = c / (2.0 * det);
  const double radius_scaled = std::sqrt(centre_scaled.squaredNorm() + mz);
  const Eigen::Vector2d centre = frame.mean + frame.scale * centre_scaled;
  const double radius = frame.scale * radius_scaled;
  if (det == 0.0 || !centre.allFinite() || !std::isfinite(radius)) {
    fit.status = CircleFitStatus::kCollinear;  // a circle of infinite radius: a line
    return fit;
  }
  fit.centre = centre;
  fit.radius = radius;
  fit.rms_residual = circle_rms_residual(points, centre, radius);
  fit.status = CircleFitStatus::kOk;
  add_statistics(points, frame, fit);
  return fit;
}

CircleFit refine_circle_geometric(std::span<const Eigen::Vector2d> points, const CircleFit& start,
                                  const CircleRefineOptions& options) noexcept {
  if (start.status != CircleFitStatus::kOk || points.size() < 3) return start;
  CircleFrame frame;
  if (!centre_and_scale(points, frame) || frame.scale == 0.0) return start;

  // Levenberg–Marquardt with Marquardt's diagonal scaling (JᵀJ + λ diag JᵀJ) δ = −Jᵀd, in the
  // centred, scaled frame where every parameter is of order one.
  Eigen::Vector3d theta((start.centre.x() - frame.mean.x()) / frame.scale,
                        (start.centre.y() - frame.mean.y()) / frame.scale,
                        start.radius / frame.scale);
  GeometricNormal n = geometric_normal(points, frame, theta);
  double lambda = 1e-3;
  int iterations = 0;
  bool converged = false;
  while (iterations < options.max_iterations) {
    ++iterations;
    Eigen::Matrix3d a = n.jtj;
    a.diagonal() *= 1.0 + lambda;
    const Eigen::Vector3d delta = a.ldlt().solve(-n.jtd);
    if (!delta.allFinite()) break;
    const Eigen::Vector3d trial = theta + delta;
    const GeometricNormal m =
        trial.z() > 0.0 ? geometric_normal(points, frame, trial) : GeometricNormal{};
    if (trial.z() > 0.0 && std::isfinite(m.cost) && m.cost <= n.cost) {
      theta = trial;
      n = m;
      lambda = std::max(lambda * 0.1, 1e-12);
      if (delta.norm() <= options.step_tolerance * theta.z()) {
        converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      // No step, however short, lowers the cost: the start is the minimum to rounding.
      if (lambda > 1e12) {
        converged = true;
        break;
      }
    }
  }

  CircleFit fit = start;
  fit.method = CircleFitMethod::kGeometric;
  fit.iterations = iterations;
  fit.converged = converged;
  fit.centre = frame.mean + frame.scale * theta.head<2>();
  fit.radius = frame.scale * theta.z();
  fit.rms_residual = circle_rms_residual(points, fit.centre, fit.radius);
  add_statistics(points, frame, fit);
  return fit;
}

CircleFit fit_circle_geometric(std::span<const Eigen::Vector2d> points,
                               const CircleRefineOptions& options) noexcept {
  const CircleFit start = fit_circle_taubin(points);
  CircleFit fit = refine_circle_geometric(points, start, options);
  fit.method = CircleFitMethod::kGeometric;  // also for a refused start: the method asked for
  return fit;
}

}  // namespace imurig::est
