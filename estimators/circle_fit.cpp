#include "estimators/circle_fit.hpp"

#include <algorithm>
#include <cmath>

namespace imurig::est {
namespace {

constexpr double kCollinearRelTol = 1e-12;  // λmin/λmax of the scatter matrix below: a line
constexpr int kNewtonMaxIterations = 30;
constexpr double kNewtonRelTol = 1e-14;

// Mean and scale of the points: the fit runs on (p − mean) / scale, so that every moment is of
// order one whatever the units and offset (the hard iron can be many times the radius).
struct Frame {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double scale = 0.0;  // largest |coordinate| after centring; 0 when all points coincide
};

// Mean moments of the centred, scaled points (Chernov's notation M_xx ... M_zz), z = x² + y².
struct Moments {
  double xx = 0.0, yy = 0.0, xy = 0.0, xz = 0.0, yz = 0.0, zz = 0.0;
};

bool centre_and_scale(std::span<const Eigen::Vector2d> points, Frame& frame) {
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

Moments moments(std::span<const Eigen::Vector2d> points, const Frame& frame) {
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

}  // namespace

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
  Frame frame;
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
  return fit;
}

}  // namespace imurig::est
