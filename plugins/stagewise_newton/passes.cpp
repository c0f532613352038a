// stagewise_newton's passes over the horizon: rollouts, linearization, the backward pass (the
// Riccati recursion with a box QP per stage), the forward pass, and the stabilized initial rollout.
#include <algorithm>
#include <cmath>
#include <limits>

#include "osprey/ocp/stabilized_rollout.hpp"
#include "stagewise_newton.hpp"

namespace osprey::stagewise_newton {

namespace {

// Copies the lower triangle onto the upper one.
void symmetrize_from_lower(Eigen::MatrixXd& M) {
  for (Eigen::Index j = 1; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) M(i, j) = M(j, i);
}

}  // namespace

double StagewiseNewton::rollout(Trajectory& t) {
  const DynamicsModel& m = evaluator_->model();
  DynamicsData& data = evaluator_->model_data();
  const int N = problem_->horizon;
  t.x[0] = problem_->x0;
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    cost += evaluator_->stage_cost(k, t.x[at(k)], t.u[at(k)]);
    m.step(t.x[at(k)], t.u[at(k)], problem_->dt, t.x[at(k) + 1], data);
    if (!t.x[at(k) + 1].allFinite()) return kInfinity;
  }
  cost += evaluator_->stage_cost(N, t.x[at(N)], workspace_.terminal_u);
  return std::isfinite(cost) ? cost : kInfinity;
}

bool StagewiseNewton::linearize() {
  Workspace& w = workspace_;
  const DynamicsModel& m = evaluator_->model();
  DynamicsData& data = evaluator_->model_data();
  const int N = problem_->horizon, ndx = w.ndx_, nu = w.nu_;
  const Trajectory& t = w.current;
  double check = 0.0;  // NaN and infinity propagate into the sum
  for (int k = 0; k <= N; ++k) {
    const std::size_t s = at(k);
    const auto& u = k < N ? t.u[s] : w.terminal_u;
    Eigen::MatrixXd& L = w.L[s];
    Eigen::VectorXd& l = w.l[s];
    if (k < N) {
      Eigen::MatrixXd& F = w.F[s];
      m.linearize(t.x[s], u, problem_->dt, F.leftCols(ndx), F.rightCols(nu), data);
      check += F.sum();
    }
    evaluator_->stage_derivatives(k, t.x[s], u, l.head(ndx), l.tail(nu), L.topLeftCorner(ndx, ndx),
                                  L.bottomRightCorner(nu, nu), L.bottomLeftCorner(nu, ndx));
    check += l.sum() + L.sum();
  }
  return std::isfinite(check);
}

StagewiseNewton::BackwardResult StagewiseNewton::backward_pass(double mu) {
  Workspace& w = workspace_;
  const int N = problem_->horizon, ndx = w.ndx_;
  w.Vx = w.l[at(N)].head(ndx);
  w.Vxx = w.L[at(N)].topLeftCorner(ndx, ndx);
  symmetrize_from_lower(w.Vxx);
  w.expected_linear = 0.0;
  w.expected_quadratic = 0.0;
  double scaled_gradient = 0.0;  // sum of Qu_j^2 / Quu_jj over the free controls
  for (int k = N - 1; k >= 0; --k)
    if (const BackwardResult r = backward_stage(k, mu, scaled_gradient); r != BackwardResult::Ok) return r;
  if (!std::isfinite(w.expected_linear + w.expected_quadratic + w.Vxx.sum() + scaled_gradient))
    return BackwardResult::NonFinite;
  w.gradient_norm = std::sqrt(scaled_gradient);
  return BackwardResult::Ok;
}

bool StagewiseNewton::q_function(int k) {
  Workspace& w = workspace_;
  const int ndx = w.ndx_, nu = w.nu_;
  const std::size_t s = at(k);
  const Eigen::MatrixXd& F = w.F[s];
  // Q-function of stage k around the current iterate with Gauss-Newton Hessians (17)-(18):
  //   q = l + F^T Vx,  Q = L + F^T Vxx F  (lower triangle; blocks Qxx, Qux, Quu).
  w.q = w.l[s];
  kernels::add_transpose_times(F, w.Vx, w.q);
  kernels::multiply(w.Vxx, F, w.VF);
  w.Q = w.L[s];
  kernels::add_lower_transpose_product(1.0, F, w.VF, w.Q, w.scratch);
  const auto Qux = w.Q.bottomLeftCorner(nu, ndx);
  w.Quu = w.Q.bottomRightCorner(nu, nu);
  symmetrize_from_lower(w.Quu);
  return std::isfinite(w.q.sum() + w.Quu.sum() + Qux.sum());
}

StagewiseNewton::BackwardResult StagewiseNewton::backward_stage(int k, double mu, double& scaled_gradient) {
  Workspace& w = workspace_;
  const int ndx = w.ndx_, nu = w.nu_;
  const std::size_t s = at(k);
  const Eigen::VectorXd& u_min = evaluator_->u_min();
  const Eigen::VectorXd& u_max = evaluator_->u_max();
  if (!q_function(k)) return BackwardResult::NonFinite;
  const auto Qu = w.q.tail(nu);
  const auto Qux = w.Q.bottomLeftCorner(nu, ndx);

  // Levenberg-Marquardt with Marquardt's diagonal scaling: the curvature along rotor inputs
  // (speeds squared, ~1e5) and joint torques differs by ~1e15, so mu I would either swamp the
  // rotors or not regularize the joints at all.
  const double max_diagonal = w.Quu.diagonal().maxCoeff();
  const double floor = max_diagonal > 0.0 ? std::numeric_limits<double>::epsilon() * max_diagonal : 1.0;
  w.Quu_regularized = w.Quu;
  for (int j = 0; j < nu; ++j) w.Quu_regularized(j, j) += mu * std::max(w.Quu(j, j), floor);

  // The convergence measure (README, "Scaled gradient"): Qu_j / sqrt(Quu_jj) is invariant to the
  // unit of u_j (rotor speeds squared ~1e5 and joint torques ~1 alike); Qu_j^2 / (2 Quu_jj) is
  // the decrease a Newton step along u_j alone would predict. Controls at a bound with the
  // gradient pointing out of the box satisfy their KKT condition and are left out.
  for (int j = 0; j < nu; ++j) {
    const double g = Qu[j], u = w.current.u[s][j];
    const bool held = (u <= u_min[j] && g > 0.0) || (u >= u_max[j] && g < 0.0);
    if (!held) scaled_gradient += g * g / std::max(w.Quu(j, j), floor);
  }

  // The box QP on the step: u_min - u_k <= du <= u_max - u_k (Tassa et al. 2014), warm-started
  // from the previous iteration's step at this stage.
  w.lower = u_min - w.current.u[s];
  w.upper = u_max - w.current.u[s];
  w.work_u = Qu;
  if (w.qp.solve(w.Quu_regularized, w.work_u, w.lower, w.upper, w.k[s]) != BoxQp::Result::Solved)
    return BackwardResult::NotPositiveDefinite;
  w.qp.free_gain(Qux, w.K[s]);
  value_function(k);
  return BackwardResult::Ok;
}

void StagewiseNewton::value_function(int k) {
  Workspace& w = workspace_;
  const int ndx = w.ndx_, nu = w.nu_;
  const std::size_t s = at(k);
  const auto Qx = w.q.head(ndx);
  const auto Qu = w.q.tail(nu);
  const auto Qxx = w.Q.topLeftCorner(ndx, ndx);
  const auto Qux = w.Q.bottomLeftCorner(nu, ndx);
  const Eigen::MatrixXd& K = w.K[s];
  const Eigen::VectorXd& kff = w.k[s];
  // Value function, with Quu unregularized:
  //   Vx  = Qx + K^T (Quu k + Qu) + Qux^T k
  //   Vxx = Qxx + K^T Quu K + K^T Qux + Qux^T K = Qxx - K^T (Quu + 2 mu D) K,
  // the second form because Qux_f = -(Quu + mu D)_ff K_f on the free rows and K is zero on the
  // clamped ones; it is symmetric by construction and costs half as much.
  w.work_u.noalias() = w.Quu * kff;
  w.expected_linear += kff.dot(Qu);
  w.expected_quadratic += 0.5 * kff.dot(w.work_u);
  w.work_u += Qu;
  w.Vx = Qx;
  w.Vx.noalias() += K.transpose() * w.work_u;
  w.Vx.noalias() += Qux.transpose() * kff;
  // Quu_regularized becomes G = Quu + 2 mu D (the QP is done with it).
  for (int j = 0; j < nu; ++j) w.Quu_regularized(j, j) += w.Quu_regularized(j, j) - w.Quu(j, j);
  w.GK.noalias() = w.Quu_regularized.lazyProduct(K);
  w.Vxx.triangularView<Eigen::Lower>() = Qxx;
  kernels::add_lower_transpose_product(-1.0, K, w.GK, w.Vxx, w.scratch);
  symmetrize_from_lower(w.Vxx);
}

double StagewiseNewton::forward_pass(double alpha, double current, double min_decrease) {
  Workspace& w = workspace_;
  const DynamicsModel& m = evaluator_->model();
  DynamicsData& data = evaluator_->model_data();
  const Eigen::VectorXd& u_min = evaluator_->u_min();
  const Eigen::VectorXd& u_max = evaluator_->u_max();
  const int N = problem_->horizon;
  Trajectory& c = w.candidate;
  const Trajectory& t = w.current;
  c.x[0] = problem_->x0;
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::size_t s = at(k);
    m.difference(t.x[s], c.x[s], w.dx);  // x_new (-) x_k, a tangent vector at x_k
    c.u[s] = t.u[s] + alpha * w.k[s];
    c.u[s].noalias() += w.K[s] * w.dx;
    // The QP keeps u_k + k_ff inside the box; this guards round-off and the feedback term.
    c.u[s] = c.u[s].cwiseMax(u_min).cwiseMin(u_max);
    cost += evaluator_->stage_cost(k, c.x[s], c.u[s]);
    // Stage costs are sums of squares, so the rounded running sum never decreases: once it fails
    // the acceptance test (cost < current, current - cost >= min_decrease), so does the total.
    if (!(cost < current && current - cost >= min_decrease)) return kInfinity;
    m.step(c.x[s], c.u[s], problem_->dt, c.x[s + 1], data);
    if (!c.x[s + 1].allFinite()) return kInfinity;
  }
  cost += evaluator_->stage_cost(N, c.x[at(N)], w.terminal_u);
  return std::isfinite(cost) ? cost : kInfinity;
}

double StagewiseNewton::stabilized_rollout(const Trajectory& warm_start) {
  Workspace& w = workspace_;
  const DynamicsModel& m = evaluator_->model();
  const int N = problem_->horizon, ndx = w.ndx_, nu = w.nu_;
  const bool warm_states = ocp::StabilizedRollout::usable_states(*evaluator_, warm_start);
  for (int k = 0; k <= N; ++k) {
    Eigen::VectorXd& x = w.current.x[at(k)];
    if (warm_states) {
      x = warm_start.x[at(k)];
    } else {
      x = problem_->x0;
      if (m.floating_base()) x.tail(m.nv()).setZero();
    }
  }
  if (!linearize()) return kInfinity;
  // The gains of the cost's own model leave free what the cost does not weigh (the arm held up
  // against gravity, the attitude under velocity-only costs), and those modes diverge within a
  // horizon. For these gains only: a unit weight on every tangent component, and a full control
  // range costing as much.
  const Eigen::VectorXd& u_min = evaluator_->u_min();
  const Eigen::VectorXd& u_max = evaluator_->u_max();
  for (int k = 0; k <= N; ++k) {
    Eigen::MatrixXd& L = w.L[at(k)];
    L.diagonal().head(ndx).array() += 1.0;
    if (k == N) continue;
    for (int j = 0; j < nu; ++j) {
      const double range = u_max[j] - u_min[j];
      if (std::isfinite(range) && range > 0.0) L(ndx + j, ndx + j) += 1.0 / (range * range);
    }
  }
  BackwardResult result = backward_pass(regularization_);
  for (double mu = std::max(regularization_, 1e-9); result == BackwardResult::NotPositiveDefinite && mu < 1e6;
       mu *= 100)
    result = backward_pass(mu);
  for (auto& kff : w.k) kff.setZero();
  if (result != BackwardResult::Ok) return kInfinity;
  // alpha = 0: the initial controls plus the feedback on the deviation from the reference.
  return forward_pass(0.0, kInfinity, -kInfinity);
}

void StagewiseNewton::make_finite(Trajectory& t) const {
  for (std::size_t i = 1; i < t.x.size(); ++i)
    if (!t.x[i].allFinite()) t.x[i] = t.x[i - 1];
}

}  // namespace osprey::stagewise_newton
