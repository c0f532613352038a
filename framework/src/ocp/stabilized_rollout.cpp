// StabilizedRollout: the feedback-stabilized initial rollout (see stabilized_rollout.hpp).
#include "osprey/ocp/stabilized_rollout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "osprey/ocp/llt.hpp"
#include "osprey/ocp/riccati.hpp"

namespace osprey::ocp {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// The weight added on every tangent component of the state for the gains (class comment).
constexpr double kStateWeight = 1.0;

std::size_t at(int k) { return static_cast<std::size_t>(k); }

}  // namespace

void StabilizedRollout::resize(const ProblemEvaluator& ev) {
  const int N = ev.horizon(), nx = ev.nx(), ndx = ev.ndx(), nu = ev.nu();
  if (N == horizon_ && nx == nx_ && ndx == ndx_ && nu == nu_) return;
  horizon_ = N;
  nx_ = nx;
  ndx_ = ndx;
  nu_ = nu;
  K_.assign(at(N), Eigen::MatrixXd::Zero(nu, ndx));
  rest_.setZero(nx);
  control_weight_.setZero(nu);
  for (Eigen::VectorXd* v : {&lu_, &no_control_}) v->setZero(nu);
  for (Eigen::VectorXd* v : {&lx_, &dx_}) v->setZero(ndx);
  for (Eigen::MatrixXd* m : {&lxx_, &A_, &P_, &PA_, &Qxx_}) m->setZero(ndx, ndx);
  for (Eigen::MatrixXd* m : {&luu_, &Quu_, &Quu_regularized_}) m->setZero(nu, nu);
  for (Eigen::MatrixXd* m : {&lux_, &Qux_, &QuuK_}) m->setZero(nu, ndx);
  for (Eigen::MatrixXd* m : {&B_, &PB_}) m->setZero(ndx, nu);
  size_llt(llt_, nu);
  ev.shape(trial_);
}

bool StabilizedRollout::usable_states(const ProblemEvaluator& ev, const Trajectory& warm) {
  if (warm.x.size() != at(ev.horizon()) + 1) return false;
  for (const auto& x : warm.x)
    if (x.size() != ev.nx() || !x.allFinite()) return false;
  return true;
}

const Eigen::VectorXd& StabilizedRollout::reference(const Trajectory& warm, int k) const {
  return warm_states_ ? warm.x[at(k)] : rest_;
}

double StabilizedRollout::initial_iterate(ProblemEvaluator& ev, const Trajectory& warm, Trajectory& traj) {
  if (&warm == &traj)
    throw std::invalid_argument("StabilizedRollout::initial_iterate: the trajectory must not be the warm start");
  const int N = ev.horizon();
  ev.shape(traj);
  if (warm.empty()) {
    ev.initial_guess(traj);
  } else {
    if (warm.u.size() != at(N))
      throw std::invalid_argument("StabilizedRollout::initial_iterate: the warm start has " +
                                  std::to_string(warm.u.size()) +
                                  " controls, the horizon needs N = " + std::to_string(N));
    for (int k = 0; k < N; ++k) traj.u[at(k)] = warm.u[at(k)];
  }
  for (auto& u : traj.u) ev.clamp_controls(u);
  const double open_loop = ev.rollout(traj);
  // The open loop is the plan when it is finite, there are no reference states and x0 is at rest
  // (the default guess holds that rest): no backward pass is worth it then.
  const DynamicsModel& m = ev.model();
  const bool at_rest = !m.floating_base() || ev.problem().x0.tail(m.nv()).isZero(0.0);
  if (std::isfinite(open_loop) && !usable_states(ev, warm) && at_rest) return open_loop;
  resize(ev);
  for (int k = 0; k < N; ++k) trial_.u[at(k)] = traj.u[at(k)];
  const double stabilized = rollout(ev, warm, trial_);
  if (!(stabilized < open_loop)) return open_loop;
  std::swap(traj, trial_);
  return stabilized;
}

double StabilizedRollout::rollout(ProblemEvaluator& ev, const Trajectory& warm, Trajectory& traj) {
  resize(ev);
  ev.shape(traj);
  const DynamicsModel& m = ev.model();
  const OptimalControlProblem& p = ev.problem();
  warm_states_ = &warm != &traj && usable_states(ev, warm);
  rest_ = p.x0;
  if (m.floating_base()) rest_.tail(m.nv()).setZero();
  compute_gains(ev, warm, traj);
  const int N = horizon_;
  traj.x[0] = p.x0;
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::size_t i = at(k);
    m.difference(reference(warm, k), traj.x[i], dx_);  // x_k (-) x_ref_k, a tangent vector at x_ref_k
    traj.u[i].noalias() += K_[i] * dx_;
    ev.clamp_controls(traj.u[i]);
    cost += ev.stage_cost(k, traj.x[i], traj.u[i]);
    m.step(traj.x[i], traj.u[i], p.dt, traj.x[i + 1], ev.model_data());
    if (!traj.x[i + 1].allFinite()) {
      for (std::size_t j = i + 1; j < traj.x.size(); ++j) traj.x[j] = traj.x[i];
      return kInfinity;
    }
  }
  cost += ev.stage_cost(N, traj.x[at(N)], no_control_);
  return std::isfinite(cost) ? cost : kInfinity;
}

void StabilizedRollout::compute_gains(ProblemEvaluator& ev, const Trajectory& warm, const Trajectory& traj) {
  const int N = horizon_;
  const Eigen::VectorXd &lo = ev.u_min(), &hi = ev.u_max();
  for (int j = 0; j < nu_; ++j) {
    const double range = hi[j] - lo[j];
    control_weight_[j] = std::isfinite(range) && range > 0.0 ? 1.0 / (range * range) : 0.0;
  }
  ev.stage_derivatives(N, reference(warm, N), no_control_, lx_, lu_, lxx_, luu_, lux_);
  P_ = lxx_;
  P_.diagonal().array() += kStateWeight;
  const DynamicsModel& m = ev.model();
  for (int k = N - 1; k >= 0; --k) {
    const Eigen::VectorXd& x = reference(warm, k);
    const Eigen::VectorXd& u = traj.u[at(k)];
    m.linearize(x, u, ev.problem().dt, A_, B_, ev.model_data());
    ev.stage_derivatives(k, x, u, lx_, lu_, lxx_, luu_, lux_);
    stage_gain(k);
  }
}

void StabilizedRollout::stage_gain(int k) {
  // Q = l + F^T P F with F = [A B] (Gauss-Newton: no second derivatives of the dynamics).
  PA_.noalias() = P_ * A_;
  PB_.noalias() = P_ * B_;
  Qxx_ = lxx_;
  Qxx_.diagonal().array() += kStateWeight;
  Qxx_.noalias() += A_.transpose() * PA_;
  Quu_ = luu_;
  Quu_.diagonal() += control_weight_;
  Quu_.noalias() += B_.transpose() * PB_;
  Qux_ = lux_;
  Qux_.noalias() += B_.transpose() * PA_;
  // K = -Quu^-1 Qux, Quu regularized relative to its diagonal (rotor speeds squared and joint
  // torques differ by ~1e11 in curvature) until it factors; a stage that does not factor, or
  // whose gain is not finite (absurd weights), gets no feedback.
  Eigen::MatrixXd& K = K_[at(k)];
  const bool factored = factor_regularized(llt_, Quu_, Quu_regularized_);
  if (factored) {
    K = -Qux_;
    llt_.solveInPlace(K);
  }
  if (!factored || !K.allFinite()) K.setZero();
  closed_loop_value_hessian(Qxx_, Qux_, Quu_, K, P_, QuuK_, PA_);
}

}  // namespace osprey::ocp
