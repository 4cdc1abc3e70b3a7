// Shared machinery of the ellipse (2-D) and ellipsoid (3-D) magnetometer fits: the model
// ‖L (p − b)‖ = 1 with L symmetric positive definite, refined by Levenberg–Marquardt on the
// radial residuals e_i = ‖L (p_i − b)‖ − 1 in the calibrated frame. Internal to
// estimators/ellipse_fit.cpp and estimators/ellipsoid_fit.cpp.
//
// Why this residual: the calibrated field h = W⁻¹(m − b) = R·L(m − b) must have a constant
// magnitude R, so e_i·R is exactly the error in |h| that the attitude filters see. For a circle
// (L = I/R) it is the geometric distance of Chernov's LM fit; for the mild ellipticity of soft
// iron (a few percent) it equals the geometric distance to first order (Gander, Golub &
// Strebel 1994 discuss the general case). L is parametrised by its upper triangle, so symmetry
// holds by construction; a step that loses positive definiteness is rejected like a step that
// raises the cost.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "estimators/dense_solvers.hpp"

namespace imurig::est::detail {

template <int D>
inline constexpr int kShapeParams = D*(D + 1) / 2;
template <int D>
inline constexpr int kQuadricParams = D + kShapeParams<D>;

template <int D>
using VecD = Eigen::Matrix<double, D, 1>;
template <int D>
using MatD = Eigen::Matrix<double, D, D>;
template <int D>
using ParamVec = Eigen::Matrix<double, kQuadricParams<D>, 1>;
template <int D>
using ParamMat = Eigen::Matrix<double, kQuadricParams<D>, kQuadricParams<D>>;

/// Parameters θ = [b, upper triangle of L row by row]; L symmetric.
template <int D>
ParamVec<D> pack(const VecD<D>& b, const MatD<D>& l) {
  ParamVec<D> theta;
  theta.template head<D>() = b;
  int k = D;
  for (int i = 0; i < D; ++i) {
    for (int j = i; j < D; ++j) theta(k++) = l(i, j);
  }
  return theta;
}

template <int D>
MatD<D> shape_of(const ParamVec<D>& theta) {
  MatD<D> l;
  int k = D;
  for (int i = 0; i < D; ++i) {
    for (int j = i; j < D; ++j) {
      l(i, j) = theta(k);
      l(j, i) = theta(k);
      ++k;
    }
  }
  return l;
}

/// Points mapped to the fit's frame: q = (p − mean) / scale, every coordinate of order one.
template <int D>
struct Frame {
  VecD<D> mean = VecD<D>::Zero();
  double scale = 0.0;  // largest |coordinate| after centring; 0 when all points coincide
};

/// Mean and scale; false when a point is not finite.
template <int D>
bool make_frame(std::span<const VecD<D>> points, Frame<D>& frame) {
  VecD<D> sum = VecD<D>::Zero();
  for (const VecD<D>& p : points) {
    if (!p.allFinite()) return false;
    sum += p;
  }
  frame.mean = sum / static_cast<double>(points.size());
  if (!frame.mean.allFinite()) return false;
  double scale = 0.0;
  for (const VecD<D>& p : points) scale = std::max(scale, (p - frame.mean).cwiseAbs().maxCoeff());
  frame.scale = scale;
  return std::isfinite(scale);
}

/// Eigenvalues (ascending) of the scatter matrix of the scaled points: λmin/λmax measures how
/// far the cloud is from a line (2-D) or a plane (3-D).
template <int D>
VecD<D> scatter_eigenvalues(std::span<const VecD<D>> points, const Frame<D>& frame) {
  MatD<D> s = MatD<D>::Zero();
  for (const VecD<D>& p : points) {
    const VecD<D> q = (p - frame.mean) / frame.scale;
    s.noalias() += q * q.transpose();
  }
  s /= static_cast<double>(points.size());
  return dense::symmetric_eigenvalues(s);
}

template <int D>
struct Normal {
  ParamMat<D> jtj = ParamMat<D>::Zero();
  ParamVec<D> jte = ParamVec<D>::Zero();
  double cost = 0.0;  // Σ e_i²
};

/// JᵀJ, Jᵀe and Σ e² of e_i = ‖L (q_i − b)‖ − 1 over the scaled points.
///   ∂e/∂b = −(L u)ᵀ / r,  ∂e/∂L_jj = u_j d_j / r,  ∂e/∂L_jk = (u_j d_k + u_k d_j) / r  (j < k),
/// with d = q − b, u = L d, r = ‖u‖ (L symmetric).
template <int D>
Normal<D> normal_at(std::span<const VecD<D>> points, const Frame<D>& frame,
                    const ParamVec<D>& theta) {
  Normal<D> n;
  const VecD<D> b = theta.template head<D>();
  const MatD<D> l = shape_of<D>(theta);
  ParamVec<D> row;
  for (const VecD<D>& p : points) {
    const VecD<D> d = (p - frame.mean) / frame.scale - b;
    const VecD<D> u = l * d;
    const double r = u.norm();
    const double e = r - 1.0;
    if (r > 0.0) {
      row.template head<D>() = -(l * u) / r;
      int k = D;
      for (int i = 0; i < D; ++i) {
        for (int j = i; j < D; ++j) {
          row(k++) = (i == j ? u(i) * d(i) : u(i) * d(j) + u(j) * d(i)) / r;
        }
      }
    } else {
      row.setZero();  // a point at the centre: no radial direction (a subgradient is 0)
    }
    n.jtj.noalias() += row * row.transpose();
    n.jte += row * e;
    n.cost += e * e;
  }
  return n;
}

template <int D>
bool positive_definite(const MatD<D>& l) {
  const Eigen::LLT<MatD<D>> llt(l);
  return llt.info() == Eigen::Success && l.allFinite();
}

/// Condition number of JᵀJ after scaling its columns to unit norm (Jacobi equilibration), so it
/// does not depend on the units of the parameters; +inf when singular.
template <int D>
double equilibrated_condition(const ParamMat<D>& jtj) {
  const ParamVec<D> diag = jtj.diagonal();
  if (!(diag.minCoeff() > 0.0)) return std::numeric_limits<double>::infinity();
  const ParamVec<D> s = diag.cwiseSqrt().cwiseInverse();
  const ParamMat<D> scaled = s.asDiagonal() * jtj * s.asDiagonal();
  const Eigen::VectorXd eigenvalues = dense::symmetric_eigenvalues(scaled);
  const double lo = eigenvalues(0);
  if (!(lo > 0.0)) return std::numeric_limits<double>::infinity();
  return eigenvalues(kQuadricParams<D> - 1) / lo;
}

template <int D>
struct Refined {
  ParamVec<D> theta;
  Normal<D> normal;
  int iterations = 0;
  bool converged = false;
};

/// Levenberg–Marquardt (Marquardt's scaling, (JᵀJ + λ diag JᵀJ) δ = −Jᵀe) from theta0. Only
/// steps that keep L positive definite and do not raise Σ e² are taken.
template <int D>
Refined<D> refine(std::span<const VecD<D>> points, const Frame<D>& frame, const ParamVec<D>& theta0,
                  int max_iterations, double step_tolerance) {
  Refined<D> out;
  out.theta = theta0;
  out.normal = normal_at<D>(points, frame, theta0);
  double lambda = 1e-3;
  while (out.iterations < max_iterations) {
    ++out.iterations;
    ParamMat<D> a = out.normal.jtj;
    a.diagonal() *= 1.0 + lambda;
    a.diagonal().array() += 1e-300;  // keeps LDLT defined for an all-zero column
    const ParamVec<D> delta = dense::solve_ldlt(a, -out.normal.jte);
    if (!delta.allFinite()) break;
    const ParamVec<D> trial = out.theta + delta;
    bool accepted = false;
    if (positive_definite<D>(shape_of<D>(trial))) {
      const Normal<D> m = normal_at<D>(points, frame, trial);
      if (std::isfinite(m.cost) && m.cost <= out.normal.cost) {
        out.theta = trial;
        out.normal = m;
        accepted = true;
      }
    }
    if (accepted) {
      lambda = std::max(lambda * 0.1, 1e-12);
      if (delta.norm() <= step_tolerance * (1.0 + out.theta.norm())) {
        out.converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e12) {  // no step lowers the cost: at the minimum to rounding
        out.converged = true;
        break;
      }
    }
  }
  return out;
}

/// Symmetric positive definite square root (and its use: L from A of (p − c)ᵀ A (p − c) = 1).
template <int D>
MatD<D> spd_sqrt(const MatD<D>& a) {
  const dense::SymmetricEigen eig = dense::symmetric_eigen(a);
  return eig.vectors * eig.values.cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.vectors.transpose();
}

/// The calibration in the points' units from the scaled solution: hard iron b, soft iron W
/// (symmetric, det W = 1) and radius R with ‖W⁻¹(p − b)‖ = R on the fitted quadric.
template <int D>
struct Geometry {
  VecD<D> centre;
  MatD<D> soft_iron;
  double radius;
};

template <int D>
Geometry<D> geometry_of(const ParamVec<D>& theta, const Frame<D>& frame) {
  const MatD<D> l = shape_of<D>(theta);
  const double det = l.determinant();
  // L_raw = L/scale; R = det(L_raw)^(−1/D); W = (R·L_raw)⁻¹ = L⁻¹ / det(L)^(−1/D).
  const double radius_scaled = std::pow(det, -1.0 / D);
  Geometry<D> g;
  g.centre = frame.mean + frame.scale * theta.template head<D>();
  g.radius = frame.scale * radius_scaled;
  g.soft_iron = l.inverse() / radius_scaled;
  return g;
}

/// Standard errors of the centre, soft-iron entries and radius: σ̂² (JᵀJ)⁻¹ propagated through
/// geometry_of() with a central-difference Jacobian (the map is smooth and small).
template <int D>
struct Sigmas {
  VecD<D> centre = VecD<D>::Zero();
  MatD<D> soft_iron = MatD<D>::Zero();
  double radius = 0.0;
};

template <int D>
Sigmas<D> sigmas_of(const Refined<D>& r, const Frame<D>& frame, std::size_t n_points) {
  Sigmas<D> s;
  constexpr int kP = kQuadricParams<D>;
  constexpr int kOut = D + D * D + 1;
  if (n_points <= static_cast<std::size_t>(kP)) return s;
  const std::optional<Eigen::MatrixXd> jtj_inverse = dense::inverse_full_pivot(r.normal.jtj);
  if (!jtj_inverse) {
    s.centre.setConstant(std::numeric_limits<double>::infinity());
    s.soft_iron.setConstant(std::numeric_limits<double>::infinity());
    s.radius = std::numeric_limits<double>::infinity();
    return s;
  }
  const double sigma2 = r.normal.cost / static_cast<double>(n_points - kP);
  const ParamMat<D> cov = sigma2 * *jtj_inverse;
  auto outputs = [&frame](const ParamVec<D>& theta) {
    const Geometry<D> g = geometry_of<D>(theta, frame);
    Eigen::Matrix<double, kOut, 1> y;
    y.template head<D>() = g.centre;
    y.template segment<D * D>(D) =
        Eigen::Map<const Eigen::Matrix<double, D * D, 1>>(g.soft_iron.data());
    y(kOut - 1) = g.radius;
    return y;
  };
  Eigen::Matrix<double, kOut, kP> jac;
  for (int k = 0; k < kP; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(r.theta(k)));
    ParamVec<D> plus = r.theta;
    ParamVec<D> minus = r.theta;
    plus(k) += h;
    minus(k) -= h;
    jac.col(k) = (outputs(plus) - outputs(minus)) / (2.0 * h);
  }
  const Eigen::Matrix<double, kOut, 1> var = (jac * cov * jac.transpose()).diagonal();
  const Eigen::Matrix<double, kOut, 1> sd = var.cwiseMax(0.0).cwiseSqrt();
  s.centre = sd.template head<D>();
  for (int j = 0; j < D; ++j) {
    for (int i = 0; i < D; ++i) s.soft_iron(i, j) = sd(D + j * D + i);  // column-major, as mapped
  }
  s.radius = sd(kOut - 1);
  return s;
}

/// RMS of the radial residuals in the points' units: R·e_i = ‖W⁻¹(p_i − b)‖ − R.
template <int D>
double rms_residual_of(const Refined<D>& r, const Frame<D>& frame, std::size_t n_points) {
  const double radius = geometry_of<D>(r.theta, frame).radius;
  return radius * std::sqrt(r.normal.cost / static_cast<double>(n_points));
}

}  // namespace imurig::est::detail
