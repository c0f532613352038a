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
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "control_parametrization.hpp"
#include "osprey/ocp/evaluator.hpp"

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
    Rx_.setZero(std::max(max_rows, 1), ndx);
    Ru_.setZero(std::max(max_rows, 1), nu);
    A_.setZero(ndx, ndx);
    B_.setZero(ndx, nu);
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

  /// h at a rolled-out trajectory (no linearization of the dynamics).
  void residual(ocp::ProblemEvaluator& evaluator, const Trajectory& traj) {
    for (int k = 0; k <= N_; ++k) stage_residual(evaluator, traj, k);
  }

  /// h and J = dh/dxi at a rolled-out trajectory (see the file comment). Allocation-free.
  void linearize(ocp::ProblemEvaluator& evaluator, const ControlParametrization& param, const Trajectory& traj) {
    const DynamicsModel& model = evaluator.model();
    const double dt = evaluator.problem().dt;
    const int support = param.support();
    int active = 0;  // leading columns of dX_k that can be nonzero: nu * blocks_through(k - 1)
    for (int k = 0; k <= N_; ++k) {
      const int nr = stage_residual(evaluator, traj, k);
      const int cols = k < N_ ? nu_ * param.blocks_through(k) : active;
      if (nr > 0) {
        auto Jk = J_.block(offset(k), 0, nr, cols);
        if (active > 0) Jk.leftCols(active).noalias() = Rx_.topRows(nr) * dX_.leftCols(active);
        Jk.rightCols(cols - active).setZero();
        if (k < N_)
          for (int j = 0; j < support; ++j)
            Jk.middleCols((param.first(k) + j) * nu_, nu_) += param.weight(k, j) * Ru_.topRows(nr);
      }
      if (k == N_) break;
      model.linearize(traj.x[static_cast<std::size_t>(k)], traj.u[static_cast<std::size_t>(k)], dt, A_, B_,
                      evaluator.model_data());
      if (active > 0) dX_next_.leftCols(active).noalias() = A_ * dX_.leftCols(active);
      dX_next_.middleCols(active, cols - active).setZero();
      for (int j = 0; j < support; ++j)
        dX_next_.middleCols((param.first(k) + j) * nu_, nu_) += param.weight(k, j) * B_;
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
    const int nr = size_[static_cast<std::size_t>(k)];
    if (nr == 0) return 0;
    const auto& x = traj.x[static_cast<std::size_t>(k)];
    const auto& u = traj.u[static_cast<std::size_t>(k < N_ ? k : N_ - 1)];
    evaluator.stage_residual(k, x, u, h_.segment(offset(k), nr), Rx_.topRows(nr), Ru_.topRows(nr));
    return nr;
  }

  int N_ = -1, ndx_ = 0, nu_ = 0, n_ = 0, m_ = 0, blocks_ = 0;
  std::vector<int> offset_, size_;
  Eigen::VectorXd h_, g_;
  Eigen::MatrixXd J_, G_, Rx_, Ru_, A_, B_, dX_, dX_next_;
};

}  // namespace osprey::gauss_newton
