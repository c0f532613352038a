// A step of the backward Riccati recursion that solvers share.
#pragma once

#include <Eigen/Core>

namespace osprey::ocp {

/// P = Qxx + Qux^T K + K^T Qux + K^T Quu K, symmetrized: the value Hessian of a stage whose control
/// follows u = K dx, valid for any gain K (a regularized or zeroed one too, not only the optimal
/// -Quu^-1 Qux). `QuuK` (nu x ndx) and `work` (ndx x ndx) are scratch. Allocation-free when sized.
inline void closed_loop_value_hessian(const Eigen::MatrixXd& Qxx, const Eigen::MatrixXd& Qux,
                                      const Eigen::MatrixXd& Quu, const Eigen::MatrixXd& K, Eigen::MatrixXd& P,
                                      Eigen::MatrixXd& QuuK, Eigen::MatrixXd& work) {
  P = Qxx;
  P.noalias() += Qux.transpose() * K;
  P.noalias() += K.transpose() * Qux;
  QuuK.noalias() = Quu * K;
  P.noalias() += K.transpose() * QuuK;
  work = P.transpose();
  P = 0.5 * (P + work);
}

}  // namespace osprey::ocp
