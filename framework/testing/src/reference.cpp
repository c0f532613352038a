#include "reference.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "osprey/ocp/residuals.hpp"

namespace osprey::conformance {

using Eigen::MatrixXd;
using Eigen::VectorXd;

LinearQuadratic LinearQuadratic::standard() {
  LinearQuadratic lq;
  lq.axes = 2;
  lq.horizon = 25;
  lq.x0 = (VectorXd(4) << 0.8, -0.6, 0.3, -0.2).finished();
  lq.x_ref = (VectorXd(4) << 0.2, 0.1, 0.0, 0.0).finished();
  lq.q = (VectorXd(4) << 1.5, 0.8, 0.3, 0.4).finished();
  lq.q_final = (VectorXd(4) << 40.0, 60.0, 8.0, 12.0).finished();
  lq.u_ref = (VectorXd(2) << 0.05, -0.08).finished();
  lq.r = (VectorXd(2) << 0.3, 0.6).finished();
  return lq;
}

LinearQuadratic LinearQuadratic::other_shape() {
  LinearQuadratic lq;
  lq.axes = 3;
  lq.horizon = 12;
  lq.dt = 0.1;
  lq.damping = 0.2;
  lq.x0 = (VectorXd(6) << -0.4, 0.5, 0.1, 0.0, 0.3, -0.1).finished();
  lq.x_ref = VectorXd::Zero(6);
  lq.q = VectorXd::Constant(6, 1.0);
  lq.q_final = VectorXd::Constant(6, 30.0);
  lq.u_ref = VectorXd::Zero(3);
  lq.r = (VectorXd(3) << 0.2, 0.4, 0.8).finished();
  return lq;
}

std::string LinearQuadratic::model_spec(long nan_after_steps) const {
  return "plugin: mock_dynamics\nparams: {size: " + std::to_string(axes) + ", damping: " + std::to_string(damping) +
         ", nan_after_steps: " + std::to_string(nan_after_steps) + "}\n";
}

MatrixXd LinearQuadratic::A() const {
  const int n = axes;
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd a = MatrixXd::Zero(2 * n, 2 * n);
  a.topLeftCorner(n, n) = I;
  a.topRightCorner(n, n) = dt * (1 - dt * damping) * I;
  a.bottomRightCorner(n, n) = (1 - dt * damping) * I;
  return a;
}

MatrixXd LinearQuadratic::B() const {
  const int n = axes;
  MatrixXd b(2 * n, n);
  b.topRows(n) = dt * dt * MatrixXd::Identity(n, n);
  b.bottomRows(n) = dt * MatrixXd::Identity(n, n);
  return b;
}

OptimalControlProblem LinearQuadratic::problem(const DynamicsModel& model) const {
  if (model.nx() != 2 * axes || model.nu() != axes)
    throw std::invalid_argument("LinearQuadratic::problem: the model has nx = " + std::to_string(model.nx()) +
                                ", nu = " + std::to_string(model.nu()) + ", expected mock_dynamics with size " +
                                std::to_string(axes));
  OptimalControlProblem p;
  p.model = &model;
  p.horizon = horizon;
  p.dt = dt;
  p.x0 = x0;
  p.costs = {{ocp::make_state_residual(model, x_ref, q), 0, horizon - 1},
             {ocp::make_state_residual(model, x_ref, q_final), horizon, horizon},
             {ocp::make_control_residual(model, u_ref, r), 0, horizon - 1}};
  return p;
}

Trajectory LinearQuadratic::simulate(const std::vector<VectorXd>& u) const {
  const MatrixXd a = A(), b = B();
  Trajectory t;
  t.u = u;
  t.x.assign(static_cast<std::size_t>(horizon) + 1, x0);
  for (std::size_t k = 0; k < u.size() && k < static_cast<std::size_t>(horizon); ++k)
    t.x[k + 1] = a * t.x[k] + b * u[k];
  return t;
}

double LinearQuadratic::cost(const std::vector<VectorXd>& u) const {
  const Trajectory t = simulate(u);
  double c = 0.0;
  for (std::size_t k = 0; k < static_cast<std::size_t>(horizon); ++k) {
    const VectorXd e = t.x[k] - x_ref, d = u[k] - u_ref;
    c += 0.5 * e.dot(q.cwiseProduct(e)) + 0.5 * d.dot(r.cwiseProduct(d));
  }
  const VectorXd e = t.x.back() - x_ref;
  return c + 0.5 * e.dot(q_final.cwiseProduct(e));
}

Trajectory LinearQuadratic::lqr() const {
  // Value function V_k(x) = 1/2 x^T P_k x + s_k^T x + const, from V_N = the terminal cost.
  const MatrixXd a = A(), b = B();
  const MatrixXd Q = q.asDiagonal(), R = r.asDiagonal();
  MatrixXd P = q_final.asDiagonal();
  VectorXd s = -q_final.cwiseProduct(x_ref);
  std::vector<MatrixXd> gain(static_cast<std::size_t>(horizon));
  std::vector<VectorXd> offset(static_cast<std::size_t>(horizon));
  for (int k = horizon - 1; k >= 0; --k) {
    const MatrixXd huu = R + b.transpose() * P * b;
    const MatrixXd hux = b.transpose() * P * a;
    const MatrixXd hxx = Q + a.transpose() * P * a;
    const VectorXd hu = -r.cwiseProduct(u_ref) + b.transpose() * s;
    const VectorXd hx = -q.cwiseProduct(x_ref) + a.transpose() * s;
    const Eigen::LLT<MatrixXd> llt(huu);
    const auto i = static_cast<std::size_t>(k);
    gain[i] = -llt.solve(hux);  // u = K x + k
    offset[i] = -llt.solve(hu);
    P = hxx + hux.transpose() * gain[i];
    P = (0.5 * (P + P.transpose())).eval();
    s = hx + hux.transpose() * offset[i];
  }
  std::vector<VectorXd> u(static_cast<std::size_t>(horizon));
  VectorXd x = x0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    u[k] = gain[k] * x + offset[k];
    x = a * x + b * u[k];
  }
  return simulate(u);
}

std::vector<VectorXd> LinearQuadratic::gradient(const std::vector<VectorXd>& u) const {
  const MatrixXd a = A(), b = B();
  const Trajectory t = simulate(u);
  std::vector<VectorXd> g(static_cast<std::size_t>(horizon));
  VectorXd lambda = q_final.cwiseProduct(t.x.back() - x_ref);
  for (int k = horizon - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    g[i] = r.cwiseProduct(u[i] - u_ref) + b.transpose() * lambda;
    lambda = q.cwiseProduct(t.x[i] - x_ref) + a.transpose() * lambda;
  }
  return g;
}

std::vector<VectorXd> rollout_gradient(ocp::ProblemEvaluator& evaluator, const Trajectory& t) {
  const DynamicsModel& m = evaluator.model();
  const int N = evaluator.horizon(), ndx = m.ndx(), nu = m.nu();
  const double dt = evaluator.problem().dt;
  VectorXd lx(ndx), lu(nu);
  MatrixXd lxx(ndx, ndx), luu(nu, nu), lux(nu, ndx), A(ndx, ndx), B(ndx, nu);
  const VectorXd no_u = VectorXd::Zero(nu);
  const auto last = static_cast<std::size_t>(N);
  evaluator.stage_derivatives(N, t.x[last], no_u, lx, lu, lxx, luu, lux);
  VectorXd lambda = lx;
  std::vector<VectorXd> g(last);
  for (int k = N - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    m.linearize(t.x[i], t.u[i], dt, A, B, evaluator.model_data());
    evaluator.stage_derivatives(k, t.x[i], t.u[i], lx, lu, lxx, luu, lux);
    g[i] = lu + B.transpose() * lambda;
    lambda = (lx + A.transpose() * lambda).eval();
  }
  return g;
}

double projected_gradient_norm(const std::vector<VectorXd>& g, const Trajectory& t, const VectorXd& u_min,
                               const VectorXd& u_max, const VectorXd& scale) {
  double norm = 0.0;
  for (std::size_t k = 0; k < g.size() && k < t.u.size(); ++k)
    for (Eigen::Index j = 0; j < g[k].size(); ++j) {
      const double u = t.u[k][j], gj = g[k][j];
      const bool at_lower = u <= u_min[j] + 1e-9 * (1 + std::abs(u_min[j]));
      const bool at_upper = u >= u_max[j] - 1e-9 * (1 + std::abs(u_max[j]));
      if ((at_lower && gj > 0) || (at_upper && gj < 0)) continue;  // descent would leave the box
      norm = std::max(norm, std::abs(gj * scale[j]));
    }
  return norm;
}

}  // namespace osprey::conformance
