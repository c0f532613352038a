// Sizing an Eigen::LLT once, outside the loops that factorize with it.
#pragma once

#include <Eigen/Cholesky>

namespace osprey::ocp {

/// Gives `llt` the storage of an n x n factor, so that later compute() calls on n x n matrices do
/// not allocate. It factorizes the identity rather than constructing Eigen::LLT(n): that
/// constructor leaves the factor's ComputationInfo unset, and copying or moving such a factor
/// reads it (UndefinedBehaviorSanitizer: "not a valid value for type 'ComputationInfo'").
template <typename Matrix>
void size_llt(Eigen::LLT<Matrix>& llt, Eigen::Index n) {
  llt.compute(Matrix::Identity(n, n));
}

}  // namespace osprey::ocp
