// The dense Cholesky factorization of the mass matrix and its solves (cholesky.hpp).
//
// Right-looking / axpy forms: the inner loops are independent updates over contiguous columns, not
// one long dependency chain. The sizes of the shipped models (6 + n <= 14) get instantiations with
// a compile-time size, completely unrolled by unroll<> below (straight-line code, constant
// offsets); larger models use plain loops with run-time n. The factor keeps 1 / L_jj so that the
// solves multiply instead of divide. Multi-column solves work on two columns at a time in one
// SSE2 register (GCC/Clang vector extension; SSE2 is part of x86-64, no -march needed).
#include "cholesky.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "model_impl.hpp"

namespace osprey::multibody {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

/// f(integral_constant<int, B>), ..., f(integral_constant<int, E - 1>), inlined.
template <int B, int E, class F>
OSPREY_MB_INLINE void unroll(F&& f) {
  if constexpr (B < E) {
    f(std::integral_constant<int, B>{});
    unroll<B + 1, E>(f);
  }
}

template <int kN>
bool cholesky_factor_fixed(const double* M, double* L, double* inv_diag) {
  constexpr int n = kN;
  bool ok = true;
  std::memcpy(L, M, sizeof(double) * n * n);
  unroll<0, n>([&](auto J) OSPREY_MB_LAMBDA_INLINE {
    constexpr int j = decltype(J)::value;
    double* col_j = L + std::ptrdiff_t{j} * n;
    const double d = col_j[j];
    if (!(d > 0.0)) ok = false;
    const double ljj = std::sqrt(d);
    const double inv = 1.0 / ljj;
    col_j[j] = ljj;
    inv_diag[j] = inv;
    unroll<j + 1, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE { col_j[decltype(I)::value] *= inv; });
    unroll<j + 1, n>([&](auto K) OSPREY_MB_LAMBDA_INLINE {
      constexpr int k = decltype(K)::value;
      double* col_k = L + std::ptrdiff_t{k} * n;
      const double f = col_j[k];
      unroll<k, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE {
        constexpr int i = decltype(I)::value;
        col_k[i] -= col_j[i] * f;
      });
    });
  });
  return ok;
}

bool cholesky_factor_dynamic(const double* M, double* L, double* inv_diag, Eigen::Index n) {
  for (Eigen::Index k = 0; k < n * n; ++k) L[k] = M[k];
  for (Eigen::Index j = 0; j < n; ++j) {
    double* col_j = L + j * n;
    const double d = col_j[j];
    if (!(d > 0.0)) return false;
    const double ljj = std::sqrt(d);
    const double inv = 1.0 / ljj;
    col_j[j] = ljj;
    inv_diag[j] = inv;
    for (Eigen::Index i = j + 1; i < n; ++i) col_j[i] *= inv;
    for (Eigen::Index k = j + 1; k < n; ++k) {  // trailing update, lower triangle only
      double* col_k = L + k * n;
      const double f = col_j[k];
      for (Eigen::Index i = k; i < n; ++i) col_k[i] -= col_j[i] * f;
    }
  }
  return true;
}

/// Solves L L^T x = b in place; T is double (one column) or a two-column SIMD pair.
template <int kN, class T>
OSPREY_MB_INLINE void cholesky_solve_fixed(const double* L, const double* inv_diag, T* x) {
  constexpr int n = kN;
  unroll<0, n>([&](auto J) OSPREY_MB_LAMBDA_INLINE {  // L y = b, column by column
    constexpr int j = decltype(J)::value;
    const double* col = L + std::ptrdiff_t{j} * n;
    const T xj = x[j] * inv_diag[j];
    x[j] = xj;
    unroll<j + 1, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE {
      constexpr int i = decltype(I)::value;
      x[i] -= col[i] * xj;
    });
  });
  unroll<0, n>([&](auto JR) OSPREY_MB_LAMBDA_INLINE {  // L^T x = y: column j of L is row j of L^T
    constexpr int j = n - 1 - decltype(JR)::value;
    const double* col = L + std::ptrdiff_t{j} * n;
    T s = x[j];
    unroll<j + 1, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE {
      constexpr int i = decltype(I)::value;
      s -= col[i] * x[i];
    });
    x[j] = s * inv_diag[j];
  });
}

void cholesky_solve_dynamic(const double* L, const double* inv_diag, double* x, Eigen::Index n) {
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* col = L + j * n;
    x[j] *= inv_diag[j];
    const double xj = x[j];
    for (Eigen::Index i = j + 1; i < n; ++i) x[i] -= col[i] * xj;
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* col = L + j * n;
    double s = x[j];
    for (Eigen::Index i = j + 1; i < n; ++i) s -= col[i] * x[i];
    x[j] = s * inv_diag[j];
  }
}

#if defined(__GNUC__)
using Pair = double __attribute__((vector_size(16)));
#endif

template <int kN>
void cholesky_solve_columns(const double* L, const double* inv_diag, double* B, Eigen::Index cols,
                            Eigen::Index stride) {
  Eigen::Index c = 0;
#if defined(__GNUC__)
  for (; c + 1 < cols; c += 2) {
    double* b0 = B + c * stride;
    double* b1 = b0 + stride;
    Pair x[kN];
    for (int i = 0; i < kN; ++i) x[i] = Pair{b0[i], b1[i]};
    cholesky_solve_fixed<kN>(L, inv_diag, x);
    for (int i = 0; i < kN; ++i) {
      b0[i] = x[i][0];
      b1[i] = x[i][1];
    }
  }
#endif
  for (; c < cols; ++c) cholesky_solve_fixed<kN>(L, inv_diag, B + c * stride);
}

template <class F>
decltype(auto) dispatch_size(Eigen::Index n, F&& f) {
  switch (n) {
    case 6: return f(std::integral_constant<int, 6>{});
    case 7: return f(std::integral_constant<int, 7>{});
    case 8: return f(std::integral_constant<int, 8>{});
    case 9: return f(std::integral_constant<int, 9>{});
    case 10: return f(std::integral_constant<int, 10>{});
    case 11: return f(std::integral_constant<int, 11>{});
    case 12: return f(std::integral_constant<int, 12>{});
    case 13: return f(std::integral_constant<int, 13>{});
    case 14: return f(std::integral_constant<int, 14>{});
    default: return f(std::integral_constant<int, 0>{});
  }
}

}  // namespace

bool detail::cholesky_factor(const MatrixXd& M, MatrixXd& L, VectorXd& inv_diag) {
  return dispatch_size(M.rows(), [&](auto size) {
    constexpr int k = decltype(size)::value;
    if constexpr (k > 0) {
      return cholesky_factor_fixed<k>(M.data(), L.data(), inv_diag.data());
    } else {
      return cholesky_factor_dynamic(M.data(), L.data(), inv_diag.data(), M.rows());
    }
  });
}

void detail::cholesky_solve(const MatrixXd& L, const VectorXd& inv_diag, Eigen::Ref<MatrixXd> B) {
  dispatch_size(L.rows(), [&](auto size) {
    constexpr int k = decltype(size)::value;
    if constexpr (k > 0) {
      cholesky_solve_columns<k>(L.data(), inv_diag.data(), B.data(), B.cols(), B.outerStride());
    } else {
      for (Eigen::Index c = 0; c < B.cols(); ++c) {
        cholesky_solve_dynamic(L.data(), inv_diag.data(), B.col(c).data(), L.rows());
      }
    }
  });
}

namespace {

#if defined(__GNUC__)
/// Unaligned loads and stores of a Pair (compile to movupd).
inline Pair load_pair(const double* p) {
  Pair x;
  std::memcpy(&x, p, sizeof(Pair));
  return x;
}
inline void store_pair(double* p, Pair x) { std::memcpy(p, &x, sizeof(Pair)); }

/// Eight consecutive doubles of one row of BT, held in four registers.
struct Block8 {
  Pair a0, a1, a2, a3;
  explicit Block8(const double* x)
      : a0(load_pair(x)), a1(load_pair(x + 2)), a2(load_pair(x + 4)), a3(load_pair(x + 6)) {}
  /// this -= f * x[0..8)
  void subtract(double f, const double* x) {
    a0 -= f * load_pair(x);
    a1 -= f * load_pair(x + 2);
    a2 -= f * load_pair(x + 4);
    a3 -= f * load_pair(x + 6);
  }
  /// x[0..8) = s * this
  void store_scaled(double* x, double s) const {
    store_pair(x, a0 * s);
    store_pair(x + 2, a1 * s);
    store_pair(x + 4, a2 * s);
    store_pair(x + 6, a3 * s);
  }
};
#endif

/// The row solve on rows [r0, r0 + 8) of BT: the 8 entries of the column being solved stay in
/// four registers while the earlier columns are subtracted.
void cholesky_solve_rows_block8(const double* l, const double* inv_diag, double* X, Eigen::Index n, Eigen::Index ld) {
#if defined(__GNUC__)
  for (Eigen::Index j = 0; j < n; ++j) {  // Y L^T = BT
    Block8 x(X + j * ld);
    for (Eigen::Index i = 0; i < j; ++i) x.subtract(l[i * n + j], X + i * ld);
    x.store_scaled(X + j * ld, inv_diag[j]);
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {  // X L = Y
    const double* col = l + j * n;
    Block8 x(X + j * ld);
    for (Eigen::Index i = j + 1; i < n; ++i) x.subtract(col[i], X + i * ld);
    x.store_scaled(X + j * ld, inv_diag[j]);
  }
#else
  for (Eigen::Index j = 0; j < n; ++j) {
    double* xj = X + j * ld;
    for (Eigen::Index i = 0; i < j; ++i) {
      const double f = l[i * n + j];
      for (int k = 0; k < 8; ++k) xj[k] -= f * X[i * ld + k];
    }
    for (int k = 0; k < 8; ++k) xj[k] *= inv_diag[j];
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    double* xj = X + j * ld;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double f = l[j * n + i];
      for (int k = 0; k < 8; ++k) xj[k] -= f * X[i * ld + k];
    }
    for (int k = 0; k < 8; ++k) xj[k] *= inv_diag[j];
  }
#endif
}

}  // namespace

void detail::cholesky_solve_rows(const MatrixXd& L, const VectorXd& inv_diag, MatrixXd& BT) {
  const Eigen::Index n = L.rows(), rows = BT.rows();
  // Rows come in blocks of 8 (the caller pads BT); a remainder, if any, row by row.
  Eigen::Index r0 = 0;
  for (; r0 + 8 <= rows; r0 += 8) cholesky_solve_rows_block8(L.data(), inv_diag.data(), BT.data() + r0, n, rows);
  for (; r0 < rows; ++r0) {
    double* X = BT.data() + r0;
    for (Eigen::Index j = 0; j < n; ++j) {
      double s = X[j * rows];
      for (Eigen::Index i = 0; i < j; ++i) s -= L(j, i) * X[i * rows];
      X[j * rows] = s * inv_diag[j];
    }
    for (Eigen::Index j = n - 1; j >= 0; --j) {
      double s = X[j * rows];
      for (Eigen::Index i = j + 1; i < n; ++i) s -= L(i, j) * X[i * rows];
      X[j * rows] = s * inv_diag[j];
    }
  }
}

}  // namespace osprey::multibody
