#include "estimators/hard_iron_tracker.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

namespace imurig::est {

void HardIronTracker::add(const Vec3& m, double dt_s) noexcept {
  if (dt_s != cached_dt_) {
    cached_dt_ = dt_s;
    cached_lambda_ = std::exp(-dt_s / params_.tau_s);
  }
  const double l = cached_lambda_;
  const double y = m.squaredNorm();
  w_ = l * w_ + 1.0;
  s1_ = l * s1_ + m;
  s2_ = l * s2_ + m * m.transpose();
  sy_ = l * sy_ + y * m;
  sy1_ = l * sy1_ + y;
  syy_ = l * syy_ + y * y;
  since_fit_s_ += dt_s;
  if (since_fit_s_ >= params_.update_interval_s) {
    since_fit_s_ = 0.0;
    fit();
  }
}

void HardIronTracker::fit() noexcept {
  if (w_ < 10.0) return;
  // Coverage: the scatter of the samples about their mean.
  const Vec3 mean = s1_ / w_;
  const Mat3 scatter = s2_ / w_ - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter, Eigen::EigenvaluesOnly);
  const Vec3 ev = eig.eigenvalues();  // ascending
  coverage_ = ev(2) > 0.0 ? ev(0) / ev(2) : 0.0;
  if (!(coverage_ >= params_.min_coverage)) return;
  // Normal equations of y = [2mᵀ, 1] θ, θ = (o, c).
  Eigen::Matrix4d a;
  a.topLeftCorner<3, 3>() = 4.0 * s2_;
  a.topRightCorner<3, 1>() = 2.0 * s1_;
  a.bottomLeftCorner<1, 3>() = 2.0 * s1_.transpose();
  a(3, 3) = w_;
  Eigen::Vector4d b;
  b.head<3>() = 2.0 * sy_;
  b(3) = sy1_;
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(a);
  if (ldlt.info() != Eigen::Success) return;
  const Eigen::Vector4d theta = ldlt.solve(b);
  const Vec3 o = theta.head<3>();
  const double r2 = theta(3) + o.squaredNorm();
  if (!theta.allFinite() || !(r2 > params_.min_radius_uT * params_.min_radius_uT)) return;
  radius_ = std::sqrt(r2);
  // Σw (y − rowθ)² = Σw y² − 2θᵀb + θᵀAθ; the algebraic residual ≈ 2r × the geometric one.
  const double sse = std::max(0.0, syy_ - 2.0 * theta.dot(b) + theta.dot(a * theta));
  residual_ = std::sqrt(sse / w_) / (2.0 * r2);
  if (residual_ > params_.max_residual) return;
  offset_ = o;
  accepted_ = true;
}

}  // namespace imurig::est
