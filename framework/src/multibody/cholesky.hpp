// The dense Cholesky factorization of the mass matrix and its solves (internal header): the sizes
// of the shipped models (6 + n <= 14) get straight-line code unrolled at compile time, larger ones
// plain loops; the factor keeps 1 / L_jj so that the solves multiply instead of divide.
#pragma once

#include <Eigen/Core>

namespace osprey::multibody::detail {

/// Cholesky factorization M = L L^T of a small SPD matrix into the lower triangle of L (same
/// size, preallocated) and 1 / L_jj into inv_diag (size n); false if M is not positive definite.
/// Unrolled straight-line code for the sizes here (6 + n <= 14), plain loops beyond: several
/// times faster than Eigen's dynamic-size LLT.
bool cholesky_factor(const Eigen::MatrixXd& M, Eigen::MatrixXd& L, Eigen::VectorXd& inv_diag);
/// Solves L L^T X = B in place for every column of B (inv_diag from cholesky_factor).
void cholesky_solve(const Eigen::MatrixXd& L, const Eigen::VectorXd& inv_diag, Eigen::Ref<Eigen::MatrixXd> B);
/// Solves X L L^T = BT in place for every row of BT (BT has n columns), i.e. BT <- BT M^-1 =
/// (M^-1 BT^T)^T: the same solve on many right-hand sides at once, as contiguous column updates.
void cholesky_solve_rows(const Eigen::MatrixXd& L, const Eigen::VectorXd& inv_diag, Eigen::MatrixXd& BT);

}  // namespace osprey::multibody::detail
