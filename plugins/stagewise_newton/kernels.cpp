// Small dense products of the Riccati sweep (kernels.hpp). The AVX2 + FMA versions are compiled
// for that target only (function attributes) and chosen once from the CPU, so the plugin still
// runs on any x86-64; they use intrinsics on raw column-major arrays, no Eigen code, so nothing
// compiled for AVX2 can be shared with (or replace) the code compiled for the baseline.
#include "kernels.hpp"

#include <cstdlib>
#include <cstring>
#include <stdexcept>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define OSPREY_STAGEWISE_AVX2 1
#endif

namespace osprey::stagewise_newton::kernels {

namespace {

using Index = Eigen::Index;

#ifdef OSPREY_STAGEWISE_AVX2

bool cpu_has_avx2_fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

/// C (m x n) = A (m x k) B (k x n), column-major with leading dimensions.
/// Register blocks of 8 rows x 2 columns (4 accumulators: 2 loads and 2 broadcasts per 4 FMAs).
__attribute__((target("avx2,fma"))) void multiply_avx2(Index m, Index n, Index k, const double* A, Index lda,
                                                       const double* B, Index ldb, double* C, Index ldc) {
  Index j = 0;
  for (; j + 2 <= n; j += 2) {
    const double* b0 = B + j * ldb;
    const double* b1 = b0 + ldb;
    double* c0 = C + j * ldc;
    double* c1 = c0 + ldc;
    Index i = 0;
    for (; i + 8 <= m; i += 8) {
      __m256d x00 = _mm256_setzero_pd(), x01 = x00, x10 = x00, x11 = x00;
      for (Index p = 0; p < k; ++p) {
        const double* a = A + i + p * lda;
        const __m256d a0 = _mm256_loadu_pd(a), a1 = _mm256_loadu_pd(a + 4);
        const __m256d s0 = _mm256_broadcast_sd(b0 + p), s1 = _mm256_broadcast_sd(b1 + p);
        x00 = _mm256_fmadd_pd(a0, s0, x00);
        x01 = _mm256_fmadd_pd(a1, s0, x01);
        x10 = _mm256_fmadd_pd(a0, s1, x10);
        x11 = _mm256_fmadd_pd(a1, s1, x11);
      }
      _mm256_storeu_pd(c0 + i, x00);
      _mm256_storeu_pd(c0 + i + 4, x01);
      _mm256_storeu_pd(c1 + i, x10);
      _mm256_storeu_pd(c1 + i + 4, x11);
    }
    for (; i + 4 <= m; i += 4) {
      __m256d x0 = _mm256_setzero_pd(), x1 = x0;
      for (Index p = 0; p < k; ++p) {
        const __m256d a = _mm256_loadu_pd(A + i + p * lda);
        x0 = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b0 + p), x0);
        x1 = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b1 + p), x1);
      }
      _mm256_storeu_pd(c0 + i, x0);
      _mm256_storeu_pd(c1 + i, x1);
    }
    for (; i < m; ++i) {
      double s0 = 0.0, s1 = 0.0;
      for (Index p = 0; p < k; ++p) {
        s0 += A[i + p * lda] * b0[p];
        s1 += A[i + p * lda] * b1[p];
      }
      c0[i] = s0;
      c1[i] = s1;
    }
  }
  for (; j < n; ++j) {
    const double* b = B + j * ldb;
    double* c = C + j * ldc;
    Index i = 0;
    for (; i + 4 <= m; i += 4) {
      __m256d x = _mm256_setzero_pd();
      for (Index p = 0; p < k; ++p)
        x = _mm256_fmadd_pd(_mm256_loadu_pd(A + i + p * lda), _mm256_broadcast_sd(b + p), x);
      _mm256_storeu_pd(c + i, x);
    }
    for (; i < m; ++i) {
      double s = 0.0;
      for (Index p = 0; p < k; ++p) s += A[i + p * lda] * b[p];
      c[i] = s;
    }
  }
}

/// At (n4 x k, leading dimension n4, rows n .. n4 - 1 zero) = A^T for A (k x n, leading
/// dimension lda): 4 x 4 blocks through registers, the edges one by one.
__attribute__((target("avx2,fma"))) void transpose_avx2(Index k, Index n, Index n4, const double* A, Index lda,
                                                        double* At) {
  Index p = 0;
  for (; p + 4 <= k; p += 4) {
    Index i = 0;
    for (; i + 4 <= n; i += 4) {
      // Rows: column i + l of A, entries p .. p + 3.
      const __m256d r0 = _mm256_loadu_pd(A + p + i * lda), r1 = _mm256_loadu_pd(A + p + (i + 1) * lda);
      const __m256d r2 = _mm256_loadu_pd(A + p + (i + 2) * lda), r3 = _mm256_loadu_pd(A + p + (i + 3) * lda);
      const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
      const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
      _mm256_storeu_pd(At + i + p * n4, _mm256_permute2f128_pd(t0, t2, 0x20));
      _mm256_storeu_pd(At + i + (p + 1) * n4, _mm256_permute2f128_pd(t1, t3, 0x20));
      _mm256_storeu_pd(At + i + (p + 2) * n4, _mm256_permute2f128_pd(t0, t2, 0x31));
      _mm256_storeu_pd(At + i + (p + 3) * n4, _mm256_permute2f128_pd(t1, t3, 0x31));
    }
    for (; i < n; ++i)
      for (Index q = p; q < p + 4; ++q) At[i + q * n4] = A[q + i * lda];
  }
  for (; p < k; ++p)
    for (Index i = 0; i < n; ++i) At[i + p * n4] = A[p + i * lda];
  for (p = 0; p < k; ++p)
    for (Index i = n; i < n4; ++i) At[i + p * n4] = 0.0;
}

/// Lanes l of rows row + l with lo <= row + l < hi, as a mask for maskload / maskstore.
__attribute__((target("avx2,fma"))) inline __m256i lane_mask(Index row, Index lo, Index hi) {
  const __m256i lanes = _mm256_setr_epi64x(row, row + 1, row + 2, row + 3);
  const __m256i above = _mm256_cmpgt_epi64(lanes, _mm256_set1_epi64x(lo - 1));
  const __m256i below = _mm256_cmpgt_epi64(_mm256_set1_epi64x(hi), lanes);
  return _mm256_and_si256(above, below);
}

/// Columns j .. j + Cols - 1 of the lower triangle of C (n x n) += alpha At B, with At (A^T,
/// n4 x k with n4 = n rounded up to 4, rows n.. zero) and B (k x n). Rows from the 4-block
/// holding the diagonal down; that block and a last partial one are updated through lane masks,
/// so nothing above the diagonal (or past the last row) is read or written.
template <int Cols>
__attribute__((target("avx2,fma"))) void add_lower_columns(double alpha, Index j, Index n, Index n4, Index k,
                                                           const double* At, const double* B, Index ldb, double* C,
                                                           Index ldc) {
  static_assert(Cols == 1 || Cols == 2);
  const __m256d va = _mm256_set1_pd(alpha);
  const double* b0 = B + j * ldb;
  const double* b1 = Cols == 2 ? b0 + ldb : b0;
  double* c0 = C + j * ldc;
  double* c1 = Cols == 2 ? c0 + ldc : c0;
  const auto masked_block = [&](Index i) __attribute__((target("avx2,fma"))) {
    __m256d x0 = _mm256_setzero_pd(), x1 = x0;
    for (Index p = 0; p < k; ++p) {
      const __m256d a = _mm256_loadu_pd(At + i + p * n4);
      x0 = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b0 + p), x0);
      if constexpr (Cols == 2) x1 = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b1 + p), x1);
    }
    const __m256i m0 = lane_mask(i, j, n);
    _mm256_maskstore_pd(c0 + i, m0, _mm256_fmadd_pd(va, x0, _mm256_maskload_pd(c0 + i, m0)));
    if constexpr (Cols == 2) {
      const __m256i m1 = lane_mask(i, j + 1, n);
      _mm256_maskstore_pd(c1 + i, m1, _mm256_fmadd_pd(va, x1, _mm256_maskload_pd(c1 + i, m1)));
    }
  };
  Index i = j - j % 4;
  masked_block(i);  // crosses the diagonal
  for (i += 4; i + 8 <= n; i += 8) {
    __m256d x00 = _mm256_setzero_pd(), x01 = x00, x10 = x00, x11 = x00;
    for (Index p = 0; p < k; ++p) {
      const double* a = At + i + p * n4;
      const __m256d a0 = _mm256_loadu_pd(a), a1 = _mm256_loadu_pd(a + 4);
      const __m256d s0 = _mm256_broadcast_sd(b0 + p);
      x00 = _mm256_fmadd_pd(a0, s0, x00);
      x01 = _mm256_fmadd_pd(a1, s0, x01);
      if constexpr (Cols == 2) {
        const __m256d s1 = _mm256_broadcast_sd(b1 + p);
        x10 = _mm256_fmadd_pd(a0, s1, x10);
        x11 = _mm256_fmadd_pd(a1, s1, x11);
      }
    }
    _mm256_storeu_pd(c0 + i, _mm256_fmadd_pd(va, x00, _mm256_loadu_pd(c0 + i)));
    _mm256_storeu_pd(c0 + i + 4, _mm256_fmadd_pd(va, x01, _mm256_loadu_pd(c0 + i + 4)));
    if constexpr (Cols == 2) {
      _mm256_storeu_pd(c1 + i, _mm256_fmadd_pd(va, x10, _mm256_loadu_pd(c1 + i)));
      _mm256_storeu_pd(c1 + i + 4, _mm256_fmadd_pd(va, x11, _mm256_loadu_pd(c1 + i + 4)));
    }
  }
  for (; i < n; i += 4) masked_block(i);  // one full block or the partial last one
}

__attribute__((target("avx2,fma"))) void add_lower_avx2(double alpha, Index n, Index n4, Index k, const double* At,
                                                        const double* B, Index ldb, double* C, Index ldc) {
  Index j = 0;
  for (; j + 2 <= n; j += 2) add_lower_columns<2>(alpha, j, n, n4, k, At, B, ldb, C, ldc);
  if (j < n) add_lower_columns<1>(alpha, j, n, n4, k, At, B, ldb, C, ldc);
}

/// y (n) += A^T x for A (k x n, leading dimension lda), x (k): a dot product per column, four
/// columns at a time, reduced across lanes at the end.
__attribute__((target("avx2,fma"))) void add_transpose_times_avx2(Index k, Index n, const double* A, Index lda,
                                                                  const double* x, double* y) {
  const Index k4 = k - k % 4;
  Index i = 0;
  for (; i + 4 <= n; i += 4) {
    const double* a0 = A + i * lda;
    const double* a1 = a0 + lda;
    const double* a2 = a1 + lda;
    const double* a3 = a2 + lda;
    __m256d s0 = _mm256_setzero_pd(), s1 = s0, s2 = s0, s3 = s0;
    for (Index p = 0; p < k4; p += 4) {
      const __m256d v = _mm256_loadu_pd(x + p);
      s0 = _mm256_fmadd_pd(_mm256_loadu_pd(a0 + p), v, s0);
      s1 = _mm256_fmadd_pd(_mm256_loadu_pd(a1 + p), v, s1);
      s2 = _mm256_fmadd_pd(_mm256_loadu_pd(a2 + p), v, s2);
      s3 = _mm256_fmadd_pd(_mm256_loadu_pd(a3 + p), v, s3);
    }
    // (s0, s1, s2, s3) -> their four horizontal sums, in order.
    const __m256d h01 = _mm256_hadd_pd(s0, s1), h23 = _mm256_hadd_pd(s2, s3);
    __m256d sums = _mm256_add_pd(_mm256_permute2f128_pd(h01, h23, 0x20), _mm256_permute2f128_pd(h01, h23, 0x31));
    alignas(32) double out[4];
    _mm256_store_pd(out, sums);
    for (Index p = k4; p < k; ++p) {
      out[0] += a0[p] * x[p];
      out[1] += a1[p] * x[p];
      out[2] += a2[p] * x[p];
      out[3] += a3[p] * x[p];
    }
    sums = _mm256_load_pd(out);
    _mm256_storeu_pd(y + i, _mm256_add_pd(_mm256_loadu_pd(y + i), sums));
  }
  for (; i < n; ++i) {
    const double* a = A + i * lda;
    double s = 0.0;
    for (Index p = 0; p < k; ++p) s += a[p] * x[p];
    y[i] += s;
  }
}

#endif  // OSPREY_STAGEWISE_AVX2

bool detect() {
  // OSPREY_DISABLE_AVX2 (any non-empty value but "0") forces the baseline products, e.g. to
  // reproduce the numbers of a machine without AVX2 or to test that path.
  if (const char* off = std::getenv("OSPREY_DISABLE_AVX2");
      off != nullptr && *off != '\0' && std::strcmp(off, "0") != 0)
    return false;
#ifdef OSPREY_STAGEWISE_AVX2
  return cpu_has_avx2_fma();
#else
  return false;
#endif
}

}  // namespace

bool vectorized() {
  static const bool on = detect();  // once, whatever the order of static initialization
  return on;
}

void multiply(const ConstMatrixRef& A, const ConstMatrixRef& B, MatrixRef C) {
  if (A.cols() != B.rows() || C.rows() != A.rows() || C.cols() != B.cols())
    throw std::invalid_argument("stagewise_newton::kernels::multiply: size mismatch");
#ifdef OSPREY_STAGEWISE_AVX2
  if (vectorized()) {
    multiply_avx2(A.rows(), B.cols(), A.cols(), A.data(), A.outerStride(), B.data(), B.outerStride(), C.data(),
                  C.outerStride());
    return;
  }
#endif
  C.noalias() = A * B;
}

void add_transpose_times(const ConstMatrixRef& A, const Eigen::Ref<const Eigen::VectorXd>& x,
                         Eigen::Ref<Eigen::VectorXd> y) {
  if (x.size() != A.rows() || y.size() != A.cols())
    throw std::invalid_argument("stagewise_newton::kernels::add_transpose_times: size mismatch");
#ifdef OSPREY_STAGEWISE_AVX2
  if (vectorized()) {
    add_transpose_times_avx2(A.rows(), A.cols(), A.data(), A.outerStride(), x.data(), y.data());
    return;
  }
#endif
  y.noalias() += A.transpose() * x;
}

void add_lower_transpose_product(double alpha, const ConstMatrixRef& A, const ConstMatrixRef& B, MatrixRef C,
                                 Eigen::MatrixXd& scratch) {
  const Index k = A.rows(), n = A.cols();
  if (B.rows() != k || B.cols() != n || C.rows() != n || C.cols() != n)
    throw std::invalid_argument("stagewise_newton::kernels::add_lower_transpose_product: size mismatch");
#ifdef OSPREY_STAGEWISE_AVX2
  if (vectorized()) {
    const Index n4 = (n + 3) / 4 * 4;
    if (scratch.size() < n4 * k)
      throw std::invalid_argument("stagewise_newton::kernels::add_lower_transpose_product: scratch too small");
    // A^T into scratch (n4 x k, rows n.. zero), so that rows of C are contiguous in it.
    double* At = scratch.data();
    transpose_avx2(k, n, n4, A.data(), A.outerStride(), At);
    add_lower_avx2(alpha, n, n4, k, At, B.data(), B.outerStride(), C.data(), C.outerStride());
    return;
  }
#endif
  (void)scratch;
  if (alpha == 1.0)
    C.triangularView<Eigen::Lower>() += A.transpose() * B;
  else if (alpha == -1.0)
    C.triangularView<Eigen::Lower>() -= A.transpose() * B;
  else
    C.triangularView<Eigen::Lower>() += alpha * (A.transpose() * B);
}

}  // namespace osprey::stagewise_newton::kernels
