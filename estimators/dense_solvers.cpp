#include "estimators/dense_solvers.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace imurig::est::dense {

Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& symmetric) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(symmetric, Eigen::EigenvaluesOnly);
  return eig.eigenvalues();
}

SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& symmetric) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(symmetric);
  return {eig.eigenvalues(), eig.eigenvectors()};
}

std::optional<GeneralEigen> general_eigen(const Eigen::MatrixXd& square) {
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(square);
  if (eig.info() != Eigen::Success) return std::nullopt;
  return GeneralEigen{eig.eigenvalues(), eig.eigenvectors()};
}

std::optional<Eigen::MatrixXd> solve_full_pivot(const Eigen::MatrixXd& a,
                                                const Eigen::MatrixXd& b) {
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (!lu.isInvertible()) return std::nullopt;
  return Eigen::MatrixXd(lu.solve(b));
}

std::optional<Eigen::MatrixXd> inverse_full_pivot(const Eigen::MatrixXd& a) {
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (!lu.isInvertible()) return std::nullopt;
  return Eigen::MatrixXd(lu.inverse());
}

Eigen::VectorXd solve_ldlt(const Eigen::MatrixXd& symmetric, const Eigen::VectorXd& b) {
  return symmetric.ldlt().solve(b);
}

}  // namespace imurig::est::dense
