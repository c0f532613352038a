// The dense products of every Riccati stage (paper (18): q = l + F^T Vx, Q = L + F^T Vxx F), at the sizes of
// DDP stages (ndx + nu ~ 10..40), where a general-purpose GEMM spends about as much on packing and
// blocking as on arithmetic. Where the CPU has AVX2 and FMA (checked once at run time; the
// project builds for plain x86-64) register-blocked kernels do them; elsewhere Eigen's products.
// Both are deterministic on one machine; they differ from each other by rounding only (FMA).
// Nothing allocates.
#pragma once

#include <Eigen/Core>

namespace osprey::stagewise_newton::kernels {

using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXd>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

/// True when the AVX2 + FMA kernels are used (the CPU has both and the environment variable
/// OSPREY_DISABLE_AVX2 is unset, empty or "0" when the plugin is loaded).
bool vectorized();

/// C = A B with A (m x k), B (k x n), C (m x n). C must not alias A or B.
void multiply(const ConstMatrixRef& A, const ConstMatrixRef& B, MatrixRef C);

/// y += A^T x with A (k x n), x (k), y (n). y must not alias A or x.
void add_transpose_times(const ConstMatrixRef& A, const Eigen::Ref<const Eigen::VectorXd>& x,
                         Eigen::Ref<Eigen::VectorXd> y);

/// The lower triangle (diagonal included) of C += alpha A^T B, with A and B (k x n) and C
/// (n x n); the strict upper triangle of C is not touched. `scratch` holds A^T: at least
/// scratch_size(n, k) entries. C must not alias A, B or scratch.
void add_lower_transpose_product(double alpha, const ConstMatrixRef& A, const ConstMatrixRef& B, MatrixRef C,
                                 Eigen::MatrixXd& scratch);
/// Entries the scratch of add_lower_transpose_product needs: (n rounded up to 4) x k.
inline Eigen::Index scratch_size(Eigen::Index n, Eigen::Index k) { return (n + 3) / 4 * 4 * k; }

}  // namespace osprey::stagewise_newton::kernels
