// The least-squares form of single shooting (paper §III-C): residual h(xi), its Jacobian dh/dxi and
// the Gauss-Newton normal equations, all in preallocated storage.
//
// Header-only so that tests can check the Jacobian against finite differences of full rollouts.
//
// h stacks ProblemEvaluator::stage_residual for k = 0..N at x_k = psi_k(xi), u_k = phi_k(xi). Row
// block k of J = dh/dxi is
//     J_k = Rx_k dX_k + Ru_k dU_k,    dX_k = dx_k/dxi (ndx x dim xi),  dU_k = du_k/dxi,
// with the state sensitivities propagated forward through the stage linearizations (15):
//     dX_0 = 0,  dX_{k+1} = A_k dX_k + B_k dU_k,
// i.e. dx_{k+1}/du_j = A_k dx_k/du_j and dx_{j+1}/du_j = B_j for the controls parametrization; for
// the B-spline dU_k = (basis row k) (x) I_nu, the chain rule through the constant basis matrix.
// x_k and u_k depend only on the first blocks_through(k) blocks of xi, so J is block lower
// triangular: every product below runs over those leading columns only (the zero blocks are never
// touched after allocation), and J^T J is accumulated over groups of stages on its leading corner.
//
// Stabilized shooting (controls parametrization). Open-loop single shooting through an unstable
// plant (a multirotor, an arm held up against gravity) makes h(xi) violently nonlinear: a change
// of u_0 is amplified by every later A_k, the Jacobian's entries grow like e^{lambda t} and the
// Gauss-Newton model is trusted only in a tiny region. The stabilized variant rolls out with a
// time-varying feedback around the current trajectory xbar:
//     u_k = v_k + K_k (x_k (-) xbar_k),
// and takes the Gauss-Newton step in v. At v = ubar the rollout reproduces xbar exactly, the map
// v -> u is a local bijection, and a linear reparametrization leaves the undamped Gauss-Newton step
// unchanged: the method is still Gauss-Newton shooting on the same least-squares problem with the
// same optimum, only the trial points follow the stabilized flow (as DDP's forward pass does).
// Its Jacobian is the one above with the closed-loop matrices
//     dX_{k+1} = (A_k + B_k K_k) dX_k + B_k dV_k,   J_k = (Rx_k + Ru_k K_k) dX_k + Ru_k dV_k.
// The gains are the LQR gains of the cost's own Gauss-Newton model along xbar (a backward Riccati
// recursion on Rx^T Rx, Ru^T Ru, Ru^T Rx and A_k, B_k); rows of controls at a bound are zeroed so
// that the active set stays in open loop.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "control_parametrization.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/llt.hpp"
#include "osprey/ocp/riccati.hpp"

namespace osprey::gauss_newton {

class ShootingLeastSquares {
 public:
  /// Sizes the workspace for `evaluator`'s problem shape and `param`; allocates only when the
  /// shape differs from the last call.
  void resize(const ocp::ProblemEvaluator& evaluator, const ControlParametrization& param) {
    const int N = evaluator.horizon(), ndx = evaluator.ndx(), nu = evaluator.nu(), n = param.decision_size();
    bool same = N == N_ && ndx == ndx_ && nu == nu_ && n == n_ && param.blocks() == blocks_;
    for (int k = 0; same && k <= N; ++k) same = evaluator.stage_residual_size(k) == size_[static_cast<std::size_t>(k)];
    if (same) return;
    N_ = N;
    ndx_ = ndx;
    nu_ = nu;
    n_ = n;
    blocks_ = param.blocks();
    offset_.assign(static_cast<std::size_t>(N) + 2, 0);
    size_.assign(static_cast<std::size_t>(N) + 1, 0);
    int max_rows = 0;
    for (int k = 0; k <= N; ++k) {
      const int nr = evaluator.stage_residual_size(k);
      size_[static_cast<std::size_t>(k)] = nr;
      offset_[static_cast<std::size_t>(k) + 1] = offset_[static_cast<std::size_t>(k)] + nr;
      max_rows = std::max(max_rows, nr);
    }
    m_ = offset_[static_cast<std::size_t>(N) + 1];
    h_.setZero(m_);
    J_.setZero(m_, n_);
    G_.setZero(n_, n_);
    g_.setZero(n_);
    Rx_.resize(static_cast<std::size_t>(N) + 1);
    Ru_.resize(static_cast<std::size_t>(N) + 1);
    for (int k = 0; k <= N; ++k) {
      Rx_[static_cast<std::size_t>(k)].setZero(size_[static_cast<std::size_t>(k)], ndx);
      Ru_[static_cast<std::size_t>(k)].setZero(size_[static_cast<std::size_t>(k)], nu);
    }
    A_.assign(static_cast<std::size_t>(N), Eigen::MatrixXd::Zero(ndx, ndx));
    B_.assign(static_cast<std::size_t>(N), Eigen::MatrixXd::Zero(ndx, nu));
    K_.assign(static_cast<std::size_t>(N), Eigen::MatrixXd::Zero(nu, ndx));
    Acl_.setZero(ndx, ndx);
    Rcl_.setZero(std::max(max_rows, 1), ndx);
    P_.setZero(ndx, ndx);
    PA_.setZero(ndx, ndx);
    PB_.setZero(ndx, nu);
    Qxx_.setZero(ndx, ndx);
    Quu_.setZero(nu, nu);
    Qux_.setZero(nu, ndx);
    QuuK_.setZero(nu, ndx);
    Quu_reg_.setZero(nu, nu);
    ocp::size_llt(quu_llt_, nu);
    dx_.setZero(ndx);
    dX_.setZero(ndx, n_);
    dX_next_.setZero(ndx, n_);
  }

  int residual_size() const { return m_; }
  int decision_size() const { return n_; }
  /// First row of stage k's residual in h.
  int offset(int k) const { return offset_[static_cast<std::size_t>(k)]; }

  /// u = phi(xi) clamped into the bounds (a convex combination may leave the box by an ulp), then
  /// the rollout; returns the cost 1/2 |h|^2, or +infinity if the rollout is not finite.
  static double rollout(ocp::ProblemEvaluator& evaluator, const ControlParametrization& param,
                        const Eigen::Ref<const Eigen::VectorXd>& xi, Trajectory& traj) {
    evaluator.shape(traj);
    param.controls(xi, traj.u);
    for (auto& u : traj.u) evaluator.clamp_controls(u);
    return evaluator.rollout(traj);
  }

  /// The stabilized rollout (controls parametrization only): u_k = clamp(v_k + K_k (x_k (-) xbar_k))
  /// with the gains of the last linearize(..., stabilize = true) and xbar = `reference`, the
  /// trajectory it linearized. The controls actually applied are written to traj.u. Returns the
  /// cost, or +infinity if the rollout is not finite. Allocation-free after resize().
  double rollout_stabilized(ocp::ProblemEvaluator& evaluator, const Eigen::Ref<const Eigen::VectorXd>& v,
                            const Trajectory& reference, Trajectory& traj) {
    evaluator.shape(traj);
    const DynamicsModel& model = evaluator.model();
    const double dt = evaluator.problem().dt;
    traj.x[0] = evaluator.problem().x0;
    for (int k = 0; k < N_; ++k) {
      const auto i = static_cast<std::size_t>(k);
      model.difference(reference.x[i], traj.x[i], dx_);
      Eigen::VectorXd& u = traj.u[i];
      u = v.segment(Eigen::Index{k} * nu_, nu_);
      u.noalias() += K_[i] * dx_;
      evaluator.clamp_controls(u);
      model.step(traj.x[i], u, dt, traj.x[i + 1], evaluator.model_data());
      if (!traj.x[i + 1].allFinite()) return std::numeric_limits<double>::infinity();
    }
    const double cost = evaluator.total_cost(traj);
    return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
  }

  /// Feedback gain K_k (nu x ndx) of the last stabilized linearization.
  const Eigen::MatrixXd& gain(int k) const { return K_[static_cast<std::size_t>(k)]; }

  /// h at a rolled-out trajectory (no linearization of the dynamics).
  void residual(ocp::ProblemEvaluator& evaluator, const Trajectory& traj) {
    for (int k = 0; k <= N_; ++k) stage_residual(evaluator, traj, k);
  }

  /// h and J = dh/dxi at a rolled-out trajectory (see the file comment). With `stabilize` (the
  /// controls parametrization only) J is the Jacobian with respect to v of the stabilized rollout
  /// around `traj`, and the gains for rollout_stabilized() are computed. Allocation-free.
  void linearize(ocp::ProblemEvaluator& evaluator, const ControlParametrization& param, const Trajectory& traj,
                 bool stabilize = false, bool hold_free_modes = false) {
    const DynamicsModel& model = evaluator.model();
    const double dt = evaluator.problem().dt;
    for (int k = 0; k <= N_; ++k) {
      stage_residual(evaluator, traj, k);
      if (k < N_)
        model.linearize(traj.x[static_cast<std::size_t>(k)], traj.u[static_cast<std::size_t>(k)], dt,
                        A_[static_cast<std::size_t>(k)], B_[static_cast<std::size_t>(k)], evaluator.model_data());
    }
    if (stabilize) compute_gains(evaluator, traj, hold_free_modes);

    const int support = param.support();
    int active = 0;  // leading columns of dX_k that can be nonzero: nu * blocks_through(k - 1)
    for (int k = 0; k <= N_; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const int nr = size_[i];
      const int cols = k < N_ ? nu_ * param.blocks_through(k) : active;
      const Eigen::MatrixXd* Rx = &Rx_[i];
      const Eigen::MatrixXd* A = k < N_ ? &A_[i] : nullptr;
      if (stabilize && k < N_) {
        // Closed loop: the state variation also moves u_k through the feedback.
        Rcl_.topRows(nr) = Rx_[i];
        Rcl_.topRows(nr).noalias() += Ru_[i] * K_[i];
        Acl_ = A_[i];
        Acl_.noalias() += B_[i] * K_[i];
        A = &Acl_;
      }
      if (nr > 0) {
        auto Jk = J_.block(offset(k), 0, nr, cols);
        if (active > 0) {
          if (stabilize && k < N_)
            Jk.leftCols(active).noalias() = Rcl_.topRows(nr) * dX_.leftCols(active);
          else
            Jk.leftCols(active).noalias() = *Rx * dX_.leftCols(active);
        }
        Jk.rightCols(cols - active).setZero();
        if (k < N_)
          for (int j = 0; j < support; ++j)
            Jk.middleCols(Eigen::Index{param.first(k) + j} * nu_, nu_) += param.weight(k, j) * Ru_[i];
      }
      if (k == N_ || A == nullptr) break;
      if (active > 0) dX_next_.leftCols(active).noalias() = *A * dX_.leftCols(active);
      dX_next_.middleCols(active, cols - active).setZero();
      for (int j = 0; j < support; ++j)
        dX_next_.middleCols(Eigen::Index{param.first(k) + j} * nu_, nu_) += param.weight(k, j) * B_[i];
      dX_.swap(dX_next_);
      active = cols;
    }
  }

  /// After linearize(): G = J^T J and g = J^T h, accumulated over the nonzero leading columns of
  /// each stage's row block. Allocation-free.
  void normal_equations(const ControlParametrization& param) {
    G_.setZero();
    g_.setZero();
    // Consecutive stages are stacked into one product of at least kMinDepth rows over the last
    // stage's leading columns (the entries beyond a stage's own columns are stored zeros), which
    // keeps the products deep enough to run at GEMM speed.
    constexpr int kMinDepth = 64;
    int k = 0;
    while (k <= N_) {
      int end = k + 1;
      while (end <= N_ && offset(end) - offset(k) < kMinDepth) ++end;
      const int cols = columns(param, end - 1);
      const int rows = offset(end) - offset(k);
      if (rows > 0 && cols > 0) {
        const auto Jk = J_.block(offset(k), 0, rows, cols);
        G_.topLeftCorner(cols, cols).noalias() += Jk.transpose() * Jk;
        g_.head(cols).noalias() += Jk.transpose() * h_.segment(offset(k), rows);
      }
      k = end;
    }
  }

  const Eigen::VectorXd& h() const { return h_; }
  const Eigen::MatrixXd& jacobian() const { return J_; }
  /// J^T J (symmetric; solvers read its lower triangle).
  const Eigen::MatrixXd& normal_matrix() const { return G_; }
  const Eigen::VectorXd& gradient() const { return g_; }

 private:
  int columns(const ControlParametrization& param, int k) const {
    return nu_ * (k < N_ ? param.blocks_through(k) : param.blocks_through(N_ - 1));
  }
  int stage_residual(ocp::ProblemEvaluator& evaluator, const Trajectory& traj, int k) {
    const auto i = static_cast<std::size_t>(k);
    const int nr = size_[i];
    if (nr == 0) return 0;
    const auto& x = traj.x[i];
    const auto& u = traj.u[static_cast<std::size_t>(k < N_ ? k : N_ - 1)];
    evaluator.stage_residual(k, x, u, h_.segment(offset(k), nr), Rx_[i], Ru_[i]);
    return nr;
  }

  /// LQR gains of the cost's Gauss-Newton model along the linearized trajectory (backward Riccati
  /// recursion). Quu is regularized relative to its diagonal (rotor inputs are speeds squared,
  /// joint torques ~1); a stage whose Quu cannot be factored gets K = 0. Controls at a bound get
  /// a zero gain row. Allocation-free.
  /// Weights added to the cost's Gauss-Newton model for the gains of the initial rollout (the
  /// `hold_free_modes` linearization; the iterations use the cost's own model): a unit weight on every
  /// tangent component of the state and a full control range costing as much, so that the
  /// feedback also holds modes the cost leaves free (the arm held up against gravity, the attitude)
  /// without driving the controls to their bounds.
  static constexpr double kStateWeight = 1.0;
  static constexpr double kControlWeight = 1.0;

  void compute_gains(ocp::ProblemEvaluator& evaluator, const Trajectory& traj, bool hold_free_modes) {
    const double state_weight = hold_free_modes ? kStateWeight : 0.0;
    const double control_weight = hold_free_modes ? kControlWeight : 0.0;
    const Eigen::VectorXd& lo = evaluator.u_min();
    const Eigen::VectorXd& hi = evaluator.u_max();
    const auto N = static_cast<std::size_t>(N_);
    P_.noalias() = Rx_[N].transpose() * Rx_[N];
    P_.diagonal().array() += state_weight;
    for (int k = N_ - 1; k >= 0; --k) {
      const auto i = static_cast<std::size_t>(k);
      PA_.noalias() = P_ * A_[i];
      PB_.noalias() = P_ * B_[i];
      Qxx_.noalias() = Rx_[i].transpose() * Rx_[i];
      Qxx_.diagonal().array() += state_weight;
      Qxx_.noalias() += A_[i].transpose() * PA_;
      Quu_.noalias() = Ru_[i].transpose() * Ru_[i];
      for (int c = 0; c < nu_; ++c) {
        const double range = hi[c] - lo[c];
        Quu_(c, c) += std::isfinite(range) && range > 0 ? control_weight / (range * range) : 0.0;
      }
      Quu_.noalias() += B_[i].transpose() * PB_;
      Qux_.noalias() = Ru_[i].transpose() * Rx_[i];
      Qux_.noalias() += B_[i].transpose() * PA_;
      const bool factored = ocp::factor_regularized(quu_llt_, Quu_, Quu_reg_);
      Eigen::MatrixXd& K = K_[i];
      if (factored) {
        K = -Qux_;
        quu_llt_.solveInPlace(K);
      }
      if (!factored || !K.allFinite()) K.setZero();
      for (int c = 0; c < nu_; ++c) {
        const double u = traj.u[i][c];
        const double tol = 1e-9 * (1.0 + std::abs(hi[c] - lo[c]));
        if (u <= lo[c] + tol || u >= hi[c] - tol) K.row(c).setZero();
      }
      ocp::closed_loop_value_hessian(Qxx_, Qux_, Quu_, K, P_, QuuK_, PA_);
    }
  }

  int N_ = -1, ndx_ = 0, nu_ = 0, n_ = 0, m_ = 0, blocks_ = 0;
  std::vector<int> offset_, size_;
  Eigen::VectorXd h_, g_;
  Eigen::MatrixXd J_, G_, dX_, dX_next_;
  std::vector<Eigen::MatrixXd> Rx_, Ru_;  ///< per stage: residual Jacobians (size_k rows)
  std::vector<Eigen::MatrixXd> A_, B_;    ///< per stage: the dynamics' linearization (15)
  std::vector<Eigen::MatrixXd> K_;        ///< per stage: feedback gains of the stabilized rollout
  Eigen::MatrixXd Acl_, Rcl_, P_, PA_, PB_, Qxx_, Quu_, Qux_, QuuK_, Quu_reg_;
  Eigen::LLT<Eigen::MatrixXd> quu_llt_;
  Eigen::VectorXd dx_;
};

}  // namespace osprey::gauss_newton
