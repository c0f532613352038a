// Central finite differences for tests and conformance suites (header-only; Eigen and the
// dynamics-model interface only): the Jacobian of a function f by columns
//     J e_i = (f(z (+) h e_i) - f(z (+) -h e_i)) / (2 h),
// in a vector space (z + h e_i) or on a dynamics model's state manifold through its integrate, the
// paper's x (+) dx (14) (§III-D). f may return a double (J is then 1 x n: the gradient's
// transpose), an Eigen vector, or an Eigen matrix (flattened column by column).
//
//   const MatrixXd Fx = osprey::testing::central_difference_in_state(model, x, [&](const VectorXd& xp) {
//     return frame_position(xp);
//   });
//   const MatrixXd Fu = osprey::testing::central_difference(u, cost_of_u, 1e-6, Step::Relative);
//
// Allocates (a reference for tests, never for hot paths).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

#include "osprey/families/dynamics_model.hpp"

namespace osprey::testing {

/// How the step h_i of coordinate i is chosen from h.
enum class Step {
  Absolute,  ///< h_i = h
  /// h_i = h max(1, |z_i|): for coordinates of very different magnitudes (rotor inputs are speeds
  /// squared, ~1e5, joint torques ~1).
  Relative,
};

namespace detail {

inline Eigen::VectorXd as_column(double value) { return Eigen::VectorXd::Constant(1, value); }

template <class Derived>
Eigen::VectorXd as_column(const Eigen::MatrixBase<Derived>& value) {
  const Eigen::MatrixXd evaluated = value;
  return Eigen::Map<const Eigen::VectorXd>(evaluated.data(), evaluated.size());
}

}  // namespace detail

/// The core of the functions below, for points of any type (a multibody::State, a pose):
/// column i is (f(at(i, +h_i)) - f(at(i, -h_i))) / (2 h_i) with h_i = step(i), where at(i, s) is
/// the point moved by s along direction i. n = 0 gives a 0 x 0 matrix.
template <class At, class StepOf, class F>
Eigen::MatrixXd central_difference_along(int n, At&& at, StepOf&& step, F&& f) {
  Eigen::MatrixXd J;
  for (int i = 0; i < n; ++i) {
    const double h = step(i);
    const Eigen::VectorXd plus = detail::as_column(f(at(i, h)));
    const Eigen::VectorXd minus = detail::as_column(f(at(i, -h)));
    if (i == 0) J.resize(plus.size(), n);
    J.col(i) = (plus - minus) / (2 * h);
  }
  return J;
}

/// The Jacobian of f at z in a vector space: f(z + h_i e_i) and f(z - h_i e_i).
template <class F>
Eigen::MatrixXd central_difference(const Eigen::VectorXd& z, F&& f, double h = 1e-6, Step step = Step::Absolute) {
  const auto at = [&z](int i, double s) {
    Eigen::VectorXd moved = z;
    moved[i] += s;
    return moved;
  };
  const auto step_of = [&](int i) { return step == Step::Relative ? h * std::max(1.0, std::abs(z[i])) : h; };
  return central_difference_along(static_cast<int>(z.size()), at, step_of, std::forward<F>(f));
}

/// The Jacobian of f at the state x of `model` in trivialized coordinates (ndx columns, ordered
/// as the model's tangent vectors, (omega, nu, r, ...) for a floating base): f(x (+) h e_i) and
/// f(x (+) -h e_i) through model.integrate.
template <class F>
Eigen::MatrixXd central_difference_in_state(const DynamicsModel& model, const Eigen::VectorXd& x, F&& f,
                                            double h = 1e-6) {
  const auto at = [&](int i, double s) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(model.ndx()), moved(model.nx());
    dx[i] = s;
    model.integrate(x, dx, moved);
    return moved;
  };
  return central_difference_along(
      model.ndx(), at, [h](int) { return h; }, std::forward<F>(f));
}

}  // namespace osprey::testing
