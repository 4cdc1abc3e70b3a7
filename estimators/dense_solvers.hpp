// Dense decompositions of the small, once-per-run problems (ellipse and ellipsoid fits, their
// covariances), on dynamic-size matrices and compiled once, in dense_solvers.cpp.
//
// Why not fixed-size Eigen types: Eigen unrolls EigenSolver, FullPivLU and SelfAdjointEigenSolver
// for every fixed size it meets, and GCC then spends one to two minutes per translation unit on
// code that runs once per calibration (docs/development.md, "What the build spends its time
// on"). The filters' per-sample 3×3 and 4×4 algebra stays fixed-size: there the unrolling pays.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <optional>

namespace imurig::est::dense {

/// Eigenvalues (ascending) of a symmetric matrix.
Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& symmetric);

struct SymmetricEigen {
  Eigen::VectorXd values;   // ascending
  Eigen::MatrixXd vectors;  // column k belongs to values(k)
};
/// Eigenvalues and orthonormal eigenvectors of a symmetric matrix.
SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& symmetric);

struct GeneralEigen {
  Eigen::VectorXcd values;
  Eigen::MatrixXcd vectors;
};
/// Eigen-decomposition of a general real square matrix; nullopt when the QR iteration fails.
std::optional<GeneralEigen> general_eigen(const Eigen::MatrixXd& square);

/// Solution x of a x = b by a full-pivot LU; nullopt when a is singular.
std::optional<Eigen::MatrixXd> solve_full_pivot(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// Inverse by a full-pivot LU; nullopt when singular.
std::optional<Eigen::MatrixXd> inverse_full_pivot(const Eigen::MatrixXd& a);

/// Solution of a symmetric (semi-)definite system by LDLᵀ with pivoting.
Eigen::VectorXd solve_ldlt(const Eigen::MatrixXd& symmetric, const Eigen::VectorXd& b);

}  // namespace imurig::est::dense
