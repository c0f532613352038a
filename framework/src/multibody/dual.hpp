// A lightweight forward-mode dual number with a fixed number W of derivative directions, for the
// exact linearization (inverse_dynamics_ad.cpp). Internal header.
//
// Compared with Eigen's AutoDiffScalar it has no expression templates and no hidden temporaries:
// every operation is one pass over a fixed-size, 16-byte aligned array that the compiler unrolls
// and vectorizes (SSE2 is enough), and double operands cost nothing for their derivative part. The
// arithmetic is the same (value, derivative) chain rule, so results agree to rounding.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "model_impl.hpp"  // OSPREY_MB_INLINE

namespace osprey::multibody::detail {

template <int W>
struct alignas(16) Dual {
  double d[W];  // derivatives first: keeps them 16-byte aligned
  double v;

  Dual() = default;                                 // trivial: members are assigned before use
  OSPREY_MB_INLINE Dual(double value) : v(value) {  // NOLINT(google-explicit-constructor): a constant
    for (int k = 0; k < W; ++k) d[k] = 0.0;
  }
  double value() const { return v; }

  OSPREY_MB_INLINE Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int k = 0; k < W; ++k) d[k] += b.d[k];
    return *this;
  }
  OSPREY_MB_INLINE Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int k = 0; k < W; ++k) d[k] -= b.d[k];
    return *this;
  }
  OSPREY_MB_INLINE Dual& operator+=(double b) {
    v += b;
    return *this;
  }
  OSPREY_MB_INLINE Dual& operator-=(double b) {
    v -= b;
    return *this;
  }
  OSPREY_MB_INLINE Dual& operator*=(double b) {
    v *= b;
    for (int k = 0; k < W; ++k) d[k] *= b;
    return *this;
  }
  OSPREY_MB_INLINE Dual& operator*=(const Dual& b) {
    for (int k = 0; k < W; ++k) d[k] = d[k] * b.v + v * b.d[k];
    v *= b.v;
    return *this;
  }
};

template <int W>
OSPREY_MB_INLINE Dual<W> operator+(const Dual<W>& a, const Dual<W>& b) {
  Dual<W> r;
  r.v = a.v + b.v;
  for (int k = 0; k < W; ++k) r.d[k] = a.d[k] + b.d[k];
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator-(const Dual<W>& a, const Dual<W>& b) {
  Dual<W> r;
  r.v = a.v - b.v;
  for (int k = 0; k < W; ++k) r.d[k] = a.d[k] - b.d[k];
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator-(const Dual<W>& a) {
  Dual<W> r;
  r.v = -a.v;
  for (int k = 0; k < W; ++k) r.d[k] = -a.d[k];
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator*(const Dual<W>& a, const Dual<W>& b) {
  Dual<W> r;
  r.v = a.v * b.v;
  for (int k = 0; k < W; ++k) r.d[k] = a.d[k] * b.v + a.v * b.d[k];
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator*(const Dual<W>& a, double b) {
  Dual<W> r;
  r.v = a.v * b;
  for (int k = 0; k < W; ++k) r.d[k] = a.d[k] * b;
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator*(double a, const Dual<W>& b) {
  return b * a;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator+(const Dual<W>& a, double b) {
  Dual<W> r = a;
  r.v += b;
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator+(double a, const Dual<W>& b) {
  return b + a;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator-(const Dual<W>& a, double b) {
  Dual<W> r = a;
  r.v -= b;
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> operator-(double a, const Dual<W>& b) {
  Dual<W> r;
  r.v = a - b.v;
  for (int k = 0; k < W; ++k) r.d[k] = -b.d[k];
  return r;
}

template <int W>
OSPREY_MB_INLINE Dual<W> cos(const Dual<W>& a) {
  const double s = std::sin(a.v);
  Dual<W> r;
  r.v = std::cos(a.v);
  for (int k = 0; k < W; ++k) r.d[k] = -s * a.d[k];
  return r;
}
template <int W>
OSPREY_MB_INLINE Dual<W> sin(const Dual<W>& a) {
  const double c = std::cos(a.v);
  Dual<W> r;
  r.v = std::sin(a.v);
  for (int k = 0; k < W; ++k) r.d[k] = c * a.d[k];
  return r;
}

}  // namespace osprey::multibody::detail

// Eigen needs these to hold Dual in fixed-size matrices (Vec3<Dual>) and to mix it with double.
namespace Eigen {
template <int W>
struct NumTraits<osprey::multibody::detail::Dual<W>> : GenericNumTraits<osprey::multibody::detail::Dual<W>> {
  using Real = osprey::multibody::detail::Dual<W>;
  using NonInteger = osprey::multibody::detail::Dual<W>;
  using Nested = osprey::multibody::detail::Dual<W>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = W + 1,
    AddCost = W + 1,
    MulCost = 2 * W + 1
  };
};
template <int W, typename BinaryOp>
struct ScalarBinaryOpTraits<osprey::multibody::detail::Dual<W>, double, BinaryOp> {
  using ReturnType = osprey::multibody::detail::Dual<W>;
};
template <int W, typename BinaryOp>
struct ScalarBinaryOpTraits<double, osprey::multibody::detail::Dual<W>, BinaryOp> {
  using ReturnType = osprey::multibody::detail::Dual<W>;
};
}  // namespace Eigen
