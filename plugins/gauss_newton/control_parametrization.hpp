// u_k = phi_k(xi): the control parametrizations of Gauss-Newton shooting (paper §III-C).
//
// Header-only so that tests can check the parametrization and the shooting Jacobian directly.
//
// The decision vector xi holds `blocks()` blocks of nu entries. Stage k's control is a weighted sum
// of a contiguous run of blocks, u_k = sum_{i = first(k)}^{first(k)+support(k)-1} w_{k,i} xi_i:
//  - controls: xi = (u_0, ..., u_{N-1}), one block per stage with weight 1;
//  - bspline:  xi = the l control points ("knots" in the paper) of a clamped uniform B-spline of
//    degree p sampled at t_k = k / (N - 1): p + 1 weights per stage, nonnegative, summing to one.
//    Hence every u_k is a convex combination of control points (convex-hull property), so
//    control points inside the box [u_min, u_max] give controls inside it.
// The basis matrix (N x blocks) is constant: it is built once in configure_*().
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "osprey/ocp/llt.hpp"

namespace osprey::gauss_newton {

class ControlParametrization {
 public:
  enum class Kind { Controls, BSpline };

  /// xi = (u_0, ..., u_{N-1}).
  void configure_controls(int horizon, int nu) {
    check_sizes(horizon, nu);
    kind_ = Kind::Controls;
    horizon_ = horizon;
    nu_ = nu;
    blocks_ = horizon;
    degree_ = 0;
    first_.resize(static_cast<std::size_t>(horizon));
    for (int k = 0; k < horizon; ++k) first_[static_cast<std::size_t>(k)] = k;
    weights_.setOnes(horizon, 1);
    basis_.setIdentity(horizon, horizon);
    ocp::size_llt(fit_llt_, horizon);
    fit_rhs_.setZero(horizon, nu);
  }

  /// A clamped uniform B-spline of degree `degree` with `points` control points: knot vector
  /// (0 x (p+1), 1/(l-p), ..., (l-p-1)/(l-p), 1 x (p+1)). Needs degree + 1 <= points <= N, so
  /// that the basis matrix has full column rank (a least-squares fit is unique).
  void configure_bspline(int horizon, int nu, int degree, int points) {
    check_sizes(horizon, nu);
    if (degree < 1) throw std::invalid_argument("B-spline degree must be at least 1, got " + std::to_string(degree));
    if (points < degree + 1)
      throw std::invalid_argument("a B-spline of degree " + std::to_string(degree) + " needs at least " +
                                  std::to_string(degree + 1) + " knots, got " + std::to_string(points));
    if (points > horizon)
      throw std::invalid_argument("a B-spline with " + std::to_string(points) + " knots needs a horizon of at least " +
                                  std::to_string(points) + " stages, the problem has N = " + std::to_string(horizon));
    kind_ = Kind::BSpline;
    horizon_ = horizon;
    nu_ = nu;
    blocks_ = points;
    degree_ = degree;
    const int p = degree, l = points;
    std::vector<double> knots(static_cast<std::size_t>(l + p + 1));
    for (int i = 0; i <= l + p; ++i) {
      double t = 0.0;
      if (i > p && i < l)
        t = static_cast<double>(i - p) / (l - p);
      else if (i >= l)
        t = 1.0;
      knots[static_cast<std::size_t>(i)] = t;
    }
    first_.resize(static_cast<std::size_t>(horizon));
    weights_.setZero(horizon, p + 1);
    basis_.setZero(horizon, l);
    std::vector<double> left(static_cast<std::size_t>(p + 1)), right(static_cast<std::size_t>(p + 1)),
        values(static_cast<std::size_t>(p + 1));
    for (int k = 0; k < horizon; ++k) {
      const double t = horizon == 1 ? 0.0 : static_cast<double>(k) / (horizon - 1);
      // The knot span [knots[span], knots[span+1]) holding t; t = 1 uses the last non-empty span.
      int span = p;
      while (span < l - 1 && t >= knots[static_cast<std::size_t>(span) + 1]) ++span;
      // Cox-de Boor, the nonzero basis functions N_{span-p..span, p}(t) (Piegl & Tiller A2.2).
      values[0] = 1.0;
      for (int j = 1; j <= p; ++j) {
        left[static_cast<std::size_t>(j)] = t - knots[static_cast<std::size_t>(span + 1 - j)];
        right[static_cast<std::size_t>(j)] = knots[static_cast<std::size_t>(span + j)] - t;
        double saved = 0.0;
        for (int r = 0; r < j; ++r) {
          const double temp = values[static_cast<std::size_t>(r)] /
                              (right[static_cast<std::size_t>(r) + 1] + left[static_cast<std::size_t>(j - r)]);
          values[static_cast<std::size_t>(r)] = saved + right[static_cast<std::size_t>(r) + 1] * temp;
          saved = left[static_cast<std::size_t>(j - r)] * temp;
        }
        values[static_cast<std::size_t>(j)] = saved;
      }
      first_[static_cast<std::size_t>(k)] = span - p;
      for (int j = 0; j <= p; ++j) {
        weights_(k, j) = values[static_cast<std::size_t>(j)];
        basis_(k, span - p + j) = values[static_cast<std::size_t>(j)];
      }
    }
    const Eigen::MatrixXd normal = basis_.transpose() * basis_;
    fit_llt_.compute(normal);
    if (fit_llt_.info() != Eigen::Success)
      throw std::invalid_argument("the B-spline basis matrix is rank deficient (degree " + std::to_string(p) + ", " +
                                  std::to_string(l) + " knots, N = " + std::to_string(horizon) + ")");
    fit_rhs_.setZero(l, nu);
  }

  /// Back to the unconfigured state (horizon 0).
  void clear() { horizon_ = nu_ = blocks_ = degree_ = 0; }

  Kind kind() const { return kind_; }
  int horizon() const { return horizon_; }
  int nu() const { return nu_; }
  int degree() const { return degree_; }
  /// Number of blocks of nu entries in xi (N or l).
  int blocks() const { return blocks_; }
  int decision_size() const { return blocks_ * nu_; }
  /// First block stage k depends on, and how many consecutive blocks (degree + 1, or 1).
  int first(int k) const { return first_[static_cast<std::size_t>(k)]; }
  int support() const { return static_cast<int>(weights_.cols()); }
  /// Weight of block first(k) + j in u_k.
  double weight(int k, int j) const { return weights_(k, j); }
  /// Number of leading blocks that stages 0..k depend on (nondecreasing in k).
  int blocks_through(int k) const { return std::min(blocks_, first(k) + support()); }
  /// The constant basis matrix (N x blocks): u_k = sum_i basis(k, i) xi_i.
  const Eigen::MatrixXd& basis() const { return basis_; }

  /// u_k = phi_k(xi) into `u` (N controls of nu). Allocation-free.
  void controls(const Eigen::Ref<const Eigen::VectorXd>& xi, std::vector<Eigen::VectorXd>& u) const {
    for (int k = 0; k < horizon_; ++k) {
      Eigen::VectorXd& uk = u[static_cast<std::size_t>(k)];
      uk.setZero();
      for (int j = 0; j < support(); ++j) uk += weights_(k, j) * xi.segment(Eigen::Index{first(k) + j} * nu_, nu_);
    }
  }

  /// xi minimizing sum_k |phi_k(xi) - u_k|^2 (for controls: xi = u). Allocation-free.
  void fit(const std::vector<Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> xi) {
    if (kind_ == Kind::Controls) {
      for (int k = 0; k < horizon_; ++k) xi.segment(Eigen::Index{k} * nu_, nu_) = u[static_cast<std::size_t>(k)];
      return;
    }
    fit_rhs_.setZero();
    for (int k = 0; k < horizon_; ++k)
      for (int j = 0; j < support(); ++j)
        fit_rhs_.row(first(k) + j) += weights_(k, j) * u[static_cast<std::size_t>(k)].transpose();
    fit_llt_.solveInPlace(fit_rhs_);
    for (int i = 0; i < blocks_; ++i) xi.segment(Eigen::Index{i} * nu_, nu_) = fit_rhs_.row(i).transpose();
  }

 private:
  static void check_sizes(int horizon, int nu) {
    if (horizon < 1) throw std::invalid_argument("horizon must be at least 1, got " + std::to_string(horizon));
    if (nu < 1) throw std::invalid_argument("the model has no controls");
  }

  Kind kind_ = Kind::Controls;
  int horizon_ = 0, nu_ = 0, blocks_ = 0, degree_ = 0;
  std::vector<int> first_;
  Eigen::MatrixXd weights_;  ///< N x support
  Eigen::MatrixXd basis_;    ///< N x blocks
  Eigen::LLT<Eigen::MatrixXd> fit_llt_;
  Eigen::MatrixXd fit_rhs_;  ///< blocks x nu
};

}  // namespace osprey::gauss_newton
