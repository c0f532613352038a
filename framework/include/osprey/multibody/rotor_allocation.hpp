// Allocation of a thrust and body torques to rotor speeds squared, with saturation priorities.
//
// The rotors' wrench on the base is B_r u (B_r the rotor columns of the model's control matrix B,
// rows (torque, force) in base link axes, paper §II). The controller commands w = (T, tau) with T
// the force along the base z axis; A = [e_z^T B_r(force rows); B_r(torque rows)] (4 x n_rotors)
// and u = A^+ w (A^+ = A^T (A A^T)^-1, the minimum-norm inverse, exact for 4 rotors) reproduces
// w exactly whenever u lies within [min_speed^2, max_speed^2].
//
// When it does not, the command is split u = T a + b + c into thrust (a = A^+ e_T), roll/pitch
// (b) and yaw (c) parts and resolved by priority, roll/pitch first, then thrust, then yaw:
//   1. the largest roll/pitch scale beta in [0, 1] for which some thrust T keeps T a + beta b in
//      the box (bisection; the feasible set is convex), with T as close to the commanded as the
//      box allows at that beta (the thrust shifts before attitude authority is lost);
//   2. the largest yaw scale lambda in [0, 1] that keeps T a + beta b + lambda c in the box.
// Nothing allocates after construction. Shared by the tracking controller (feedback_linearization)
// and the autopilot emulator's mixer (px4_emulator).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "osprey/check.hpp"

namespace osprey::multibody {

class RotorAllocation {
 public:
  struct Result {
    bool saturated = false;
    double roll_pitch_scale = 1.0;  ///< beta
    double yaw_scale = 1.0;         ///< lambda
    double thrust = 0.0;            ///< allocated T [N]
  };

  /// `rotor_block` is the 6 x n rotor block of B; lo/hi the bounds on the speeds squared.
  /// @throws std::invalid_argument when the rotors cannot produce thrust and three independent torques.
  RotorAllocation(const Eigen::MatrixXd& rotor_block, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi)
      : lo_(lo), hi_(hi) {
    const Eigen::Index n = rotor_block.cols();
    OSPREY_DEMAND(rotor_block.rows() == 6 && lo.size() == n && hi.size() == n,
                  "rotor allocation: the rotor block must be 6 x n with n bounds");
    A_.resize(4, n);
    A_.row(0) = rotor_block.row(5);
    A_.bottomRows(3) = rotor_block.topRows(3);
    // Rank 4 iff A A^T (4 x 4) is positive definite; its eigenvalues are the squared singular values.
    const Eigen::Matrix4d AAt = A_ * A_.transpose();
    const Eigen::Vector4d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(AAt).eigenvalues();
    if (n < 4 || !(eigenvalues[0] > 1e-18 * eigenvalues[3]))
      throw std::invalid_argument(
          "the rotors cannot produce a thrust along the base z axis and three independent torques "
          "(the 4 x " +
          std::to_string(n) + " allocation matrix has rank < 4)");
    pinv_ = A_.transpose() * AAt.inverse();
    a_ = pinv_.col(0);
    b_.setZero(n);
    c_.setZero(n);
    u0_.setZero(n);
    double largest = 1.0;
    for (Eigen::Index i = 0; i < n; ++i) largest = std::max(largest, std::abs(a_[i]));
    eps_ = 1e-12 * largest;
  }

  /// 4 x n: (thrust along z, torque x, y, z) per unit speed squared.
  const Eigen::MatrixXd& matrix() const { return A_; }
  const Eigen::MatrixXd& pseudo_inverse() const { return pinv_; }

  /// w = (T, tau_x, tau_y, tau_z) -> u (size n, preallocated by the caller).
  Result allocate(const Eigen::Vector4d& w, Eigen::Ref<Eigen::VectorXd> u) {
    Result result;
    result.thrust = w[0];
    u.noalias() = pinv_ * w;
    if (within_bounds(u)) return result;
    result.saturated = true;
    b_.noalias() = pinv_.col(1) * w[1] + pinv_.col(2) * w[2];
    c_.noalias() = pinv_.col(3) * w[3];
    double lo = 0, hi = 0;
    double beta = 1.0;
    if (!thrust_interval(beta, lo, hi)) {
      beta = 0.0;
      if (thrust_interval(0.0, lo, hi)) {
        double ok = 0.0, bad = 1.0;
        for (int it = 0; it < 50; ++it) {
          const double mid = 0.5 * (ok + bad);
          double l = 0, h = 0;
          if (thrust_interval(mid, l, h))
            ok = mid;
          else
            bad = mid;
        }
        beta = ok;
        thrust_interval(beta, lo, hi);
      } else {
        lo = hi = w[0];  // bounds inconsistent with any thrust: clamp per rotor below
      }
    }
    const double T = std::clamp(w[0], lo, hi);
    u0_ = T * a_ + beta * b_;
    double lambda = 1.0;
    for (Eigen::Index i = 0; i < u0_.size(); ++i) {
      if (c_[i] > eps_)
        lambda = std::min(lambda, (hi_[i] - u0_[i]) / c_[i]);
      else if (c_[i] < -eps_)
        lambda = std::min(lambda, (lo_[i] - u0_[i]) / c_[i]);
    }
    lambda = std::clamp(lambda, 0.0, 1.0);
    u = (u0_ + lambda * c_).cwiseMax(lo_).cwiseMin(hi_);
    result.roll_pitch_scale = beta;
    result.yaw_scale = lambda;
    result.thrust = T;
    return result;
  }

 private:
  bool within_bounds(const Eigen::Ref<const Eigen::VectorXd>& u) const {
    for (Eigen::Index i = 0; i < u.size(); ++i)
      if (!(u[i] >= lo_[i] && u[i] <= hi_[i])) return false;
    return true;
  }
  /// Thrusts T with lo <= T a + beta b <= hi; false if there are none.
  bool thrust_interval(double beta, double& t_lo, double& t_hi) const {
    t_lo = -std::numeric_limits<double>::infinity();
    t_hi = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < a_.size(); ++i) {
      const double l = lo_[i] - beta * b_[i], h = hi_[i] - beta * b_[i];
      if (a_[i] > eps_) {
        t_lo = std::max(t_lo, l / a_[i]);
        t_hi = std::min(t_hi, h / a_[i]);
      } else if (a_[i] < -eps_) {
        t_lo = std::max(t_lo, h / a_[i]);
        t_hi = std::min(t_hi, l / a_[i]);
      } else if (!(l <= 0 && h >= 0)) {
        return false;
      }
    }
    return t_lo <= t_hi;
  }

  Eigen::MatrixXd A_, pinv_;
  Eigen::VectorXd lo_, hi_, a_, b_, c_, u0_;
  double eps_ = 0.0;
};

}  // namespace osprey::multibody
