// Sizing an Eigen::LLT once, outside the loops that factorize with it.
#pragma once

#include <Eigen/Cholesky>
#include <algorithm>
#include <limits>

namespace osprey::ocp {

/// Gives `llt` the storage of an n x n factor, so that later compute() calls on n x n matrices do
/// not allocate. It factorizes the identity rather than constructing Eigen::LLT(n): that
/// constructor leaves the factor's ComputationInfo unset, and copying or moving such a factor
/// reads it (UndefinedBehaviorSanitizer: "not a valid value for type 'ComputationInfo'").
template <typename Matrix>
void size_llt(Eigen::LLT<Matrix>& llt, Eigen::Index n) {
  llt.compute(Matrix::Identity(n, n));
}

/// Factors Q + lambda D into `llt`, D = |diag(Q)| floored at 1e-12 of its largest entry, for
/// lambda = 1e-8, 1e-6, ..., 1 until the factorization succeeds: a regularization relative to Q's
/// own diagonal, so that it means the same for rotor speeds squared and joint torques (their
/// curvatures differ by ~1e11). `work` (Q's size) holds the regularized matrix. False if no lambda
/// up to 1 gives a positive definite matrix. Allocation-free when `llt` and `work` are sized.
inline bool factor_regularized(Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::MatrixXd& Q, Eigen::MatrixXd& work) {
  const double scale = std::max(Q.diagonal().cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  for (double lambda = 1e-8; lambda <= 1.0; lambda *= 100.0) {
    work = Q;
    work.diagonal() += lambda * Q.diagonal().cwiseAbs().cwiseMax(1e-12 * scale);
    llt.compute(work);
    if (llt.info() == Eigen::Success) return true;
  }
  return false;
}

}  // namespace osprey::ocp
