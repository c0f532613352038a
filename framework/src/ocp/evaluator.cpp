// ProblemEvaluator: the preallocated evaluation of an OptimalControlProblem (see evaluator.hpp).
//
// Layout of the workspace: for every stage k in 0..N the list of the cost terms active there
// (terms that use u are left out at the terminal stage N) and, for every (stage, active term), its
// own ResidualData. Stage k's residual is the stack of its active terms' residuals in the order the
// terms appear in problem.costs. Everything is sized in the constructor; the per-stage calls only
// write into these buffers and the caller's outputs. The evaluator holds the residuals (shared
// with the problem's CostTerms), so they live as long as it does, whatever happens to the problem.
#include "osprey/ocp/evaluator.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "osprey/value.hpp"

namespace osprey::ocp {

namespace {

std::string term_label(const OptimalControlProblem& p, std::size_t i) {
  const auto& t = p.costs[i];
  return "cost term " + std::to_string(i) + (t.residual ? " ('" + t.residual->name() + "')" : "");
}

void require_size(Eigen::Index got, Eigen::Index expected, const char* what, const char* call) {
  if (got != expected)
    throw std::invalid_argument(std::string("ProblemEvaluator::") + call + ": " + what + " has size " +
                                std::to_string(got) + ", expected " + std::to_string(expected));
}

void require_matrix(const Eigen::Ref<Eigen::MatrixXd>& m, Eigen::Index rows, Eigen::Index cols, const char* what,
                    const char* call) {
  if (m.rows() != rows || m.cols() != cols)
    throw std::invalid_argument(std::string("ProblemEvaluator::") + call + ": " + what + " is " +
                                std::to_string(m.rows()) + " x " + std::to_string(m.cols()) + ", expected " +
                                std::to_string(rows) + " x " + std::to_string(cols));
}

/// Copies the lower triangle onto the upper one.
void symmetrize_from_lower(Eigen::Ref<Eigen::MatrixXd> M) {
  for (Eigen::Index j = 1; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) M(i, j) = M(j, i);
}

}  // namespace

struct ProblemEvaluator::Impl {
  struct Active {
    std::shared_ptr<const Residual> residual;  ///< shared with the problem's CostTerm: kept alive
    std::unique_ptr<ResidualData> data;
    int offset = 0;             ///< first row in the stage's stacked residual
    bool with_control = false;  ///< the term uses u and k < N
  };

  const OptimalControlProblem* problem = nullptr;
  const DynamicsModel* model = nullptr;
  int N = 0, nx = 0, ndx = 0, nu = 0;
  double dt = 0.0;
  /// The problem's cost terms as given (residuals owned with the problem), its own bounds and
  /// guess as given: what matches() compares.
  std::vector<CostTerm> costs;
  Eigen::VectorXd given_u_min, given_u_max, given_u_guess;
  Eigen::VectorXd u_min, u_max, u_guess;
  std::unique_ptr<DynamicsData> model_data;
  std::vector<std::vector<Active>> stages;  ///< N + 1 lists
  std::vector<int> residual_size;           ///< per stage
  Eigen::VectorXd no_control;               ///< size 0: the "u" of the terminal stage

  void check_stage(int k, const char* call) const {
    if (k < 0 || k > N)
      throw std::out_of_range(std::string("ProblemEvaluator::") + call + ": stage " + std::to_string(k) +
                              " is outside [0, " + std::to_string(N) + "]");
  }
  void check_xu(int k, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                const char* call) const {
    check_stage(k, call);
    require_size(x.size(), nx, "x", call);
    if (k < N) require_size(u.size(), nu, "u", call);
  }
  /// The control the residuals see: u at k < N, an empty vector at the terminal stage.
  Eigen::Ref<const Eigen::VectorXd> control(int k, const Eigen::Ref<const Eigen::VectorXd>& u) const {
    if (k < N) return u;
    return no_control;
  }
  // The constructor's steps, in order; each throws InputError naming what is wrong.
  void check_basics(const OptimalControlProblem& p);
  void set_bounds(const OptimalControlProblem& p);
  void set_guess(const OptimalControlProblem& p);
  void check_costs(const OptimalControlProblem& p) const;
  void build_stages(const OptimalControlProblem& p);

  bool shaped(const Trajectory& t) const {
    if (t.x.size() != static_cast<std::size_t>(N) + 1 || t.u.size() != static_cast<std::size_t>(N)) return false;
    for (const auto& x : t.x)
      if (x.size() != nx) return false;
    for (const auto& u : t.u)
      if (u.size() != nu) return false;
    return true;
  }
};

namespace {

constexpr const char* kWhat = "optimal control problem: ";

}  // namespace

void ProblemEvaluator::Impl::check_basics(const OptimalControlProblem& p) {
  const std::string what = kWhat;
  if (!p.model) throw InputError(what + "no dynamics model is set");
  const DynamicsModel& m = *p.model;
  problem = &p;
  model = &m;
  nx = m.nx();
  ndx = m.ndx();
  nu = m.nu();
  if (p.horizon < 1) throw InputError(what + "the horizon N must be at least 1, got " + std::to_string(p.horizon));
  N = p.horizon;
  if (!(p.dt > 0) || !std::isfinite(p.dt))
    throw InputError(what + "the step dt must be a positive finite number, got " + std::to_string(p.dt));
  if (p.x0.size() != nx)
    throw InputError(what + "x0 has " + std::to_string(p.x0.size()) + " entries, the model's state has " +
                     std::to_string(nx));
  if (!p.x0.allFinite()) throw InputError(what + "x0 is not finite");
  if (m.floating_base()) {
    const double qn = p.x0.segment<4>(3).norm();
    if (std::abs(qn - 1.0) > 1e-6)
      throw InputError(what + "x0's quaternion (entries 3..6, w x y z) must have unit norm, its norm is " +
                       std::to_string(qn));
  }
}

void ProblemEvaluator::Impl::set_bounds(const OptimalControlProblem& p) {
  const std::string what = kWhat;
  // The problem's where given, else the model's.
  const auto bound = [&](const Eigen::VectorXd& given, const Eigen::VectorXd& fallback, const char* name) {
    if (given.size() == 0) return fallback;
    if (given.size() != nu)
      throw InputError(what + name + " has " + std::to_string(given.size()) + " entries, the model has " +
                       std::to_string(nu) + " controls");
    for (Eigen::Index i = 0; i < given.size(); ++i)
      if (std::isnan(given[i])) throw InputError(what + name + "[" + std::to_string(i) + "] is NaN");
    return given;
  };
  u_min = bound(p.u_min, model->u_min(), "u_min");
  u_max = bound(p.u_max, model->u_max(), "u_max");
  for (int i = 0; i < nu; ++i)
    if (!(u_min[i] <= u_max[i]))
      throw InputError(what + "u_min[" + std::to_string(i) + "] = " + std::to_string(u_min[i]) + " exceeds u_max[" +
                       std::to_string(i) + "] = " + std::to_string(u_max[i]));
}

void ProblemEvaluator::Impl::set_guess(const OptimalControlProblem& p) {
  const std::string what = kWhat;
  if (p.u_guess.size() != 0) {
    if (p.u_guess.size() != nu)
      throw InputError(what + "u_guess has " + std::to_string(p.u_guess.size()) + " entries, the model has " +
                       std::to_string(nu) + " controls");
    if (!p.u_guess.allFinite()) throw InputError(what + "u_guess is not finite");
    u_guess = p.u_guess;
  } else {
    // The midpoint of the bounds; a one-sided bound gives its finite side, none gives 0.
    u_guess.setZero(nu);
    for (int i = 0; i < nu; ++i) {
      const bool lo = std::isfinite(u_min[i]), hi = std::isfinite(u_max[i]);
      u_guess[i] = lo && hi ? 0.5 * (u_min[i] + u_max[i]) : lo ? u_min[i] : hi ? u_max[i] : 0.0;
    }
  }
  u_guess = u_guess.cwiseMax(u_min).cwiseMin(u_max);
}

void ProblemEvaluator::Impl::check_costs(const OptimalControlProblem& p) const {
  const std::string what = kWhat;
  for (std::size_t i = 0; i < p.costs.size(); ++i) {
    const CostTerm& t = p.costs[i];
    if (!t.residual) throw InputError(what + term_label(p, i) + " has no residual");
    if (t.first_stage < 0 || t.last_stage > N || t.first_stage > t.last_stage)
      throw InputError(what + term_label(p, i) + " has stages [" + std::to_string(t.first_stage) + ", " +
                       std::to_string(t.last_stage) + "], expected 0 <= first <= last <= N = " + std::to_string(N));
    if (t.residual->uses_control() && t.first_stage == N)
      throw InputError(what + term_label(p, i) + " depends on the control but is active only at the terminal stage " +
                       std::to_string(N) + ", which has no control");
    if (t.residual->size() < 0) throw InputError(what + term_label(p, i) + " has a negative size");
  }
}

void ProblemEvaluator::Impl::build_stages(const OptimalControlProblem& p) {
  stages.resize(static_cast<std::size_t>(N) + 1);
  residual_size.assign(static_cast<std::size_t>(N) + 1, 0);
  for (int k = 0; k <= N; ++k) {
    auto& list = stages[static_cast<std::size_t>(k)];
    int offset = 0;
    for (const CostTerm& t : p.costs) {
      if (k < t.first_stage || k > t.last_stage) continue;
      if (k == N && t.residual->uses_control()) continue;
      Active a;
      a.residual = t.residual;
      a.with_control = k < N && t.residual->uses_control();
      a.data = t.residual->create_data(*model);
      const int nr = t.residual->size();
      if (a.data->r.size() != nr || a.data->Rx.rows() != nr || a.data->Rx.cols() != ndx || a.data->Ru.rows() != nr ||
          a.data->Ru.cols() != nu)
        throw InputError(std::string(kWhat) + "residual '" + t.residual->name() +
                         "' created a workspace of the wrong size");
      a.offset = offset;
      offset += nr;
      list.push_back(std::move(a));
    }
    residual_size[static_cast<std::size_t>(k)] = offset;
  }
}

ProblemEvaluator::ProblemEvaluator(const OptimalControlProblem& p) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.check_basics(p);
  s.set_bounds(p);
  s.set_guess(p);
  s.check_costs(p);
  s.build_stages(p);
  s.model_data = s.model->create_data();
  s.no_control.resize(0);
  s.dt = p.dt;
  s.costs = p.costs;
  s.given_u_min = p.u_min;
  s.given_u_max = p.u_max;
  s.given_u_guess = p.u_guess;
}

bool ProblemEvaluator::matches(const OptimalControlProblem& p) const {
  const Impl& s = *impl_;
  if (&p != s.problem || p.model != s.model || p.horizon != s.N || p.dt != s.dt) return false;
  if (p.costs.size() != s.costs.size()) return false;
  for (std::size_t i = 0; i < s.costs.size(); ++i) {
    // The evaluator holds its residuals, so equal pointers are the same residual object.
    const CostTerm &a = p.costs[i], &b = s.costs[i];
    if (a.residual != b.residual || a.first_stage != b.first_stage || a.last_stage != b.last_stage) return false;
  }
  const auto same = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return a.size() == b.size() && (a.array() == b.array()).all();
  };
  return same(p.u_min, s.given_u_min) && same(p.u_max, s.given_u_max) && same(p.u_guess, s.given_u_guess);
}

ProblemEvaluator::~ProblemEvaluator() = default;

const OptimalControlProblem& ProblemEvaluator::problem() const { return *impl_->problem; }
const DynamicsModel& ProblemEvaluator::model() const { return *impl_->model; }
int ProblemEvaluator::horizon() const { return impl_->N; }
int ProblemEvaluator::nx() const { return impl_->nx; }
int ProblemEvaluator::ndx() const { return impl_->ndx; }
int ProblemEvaluator::nu() const { return impl_->nu; }
const Eigen::VectorXd& ProblemEvaluator::u_min() const { return impl_->u_min; }
const Eigen::VectorXd& ProblemEvaluator::u_max() const { return impl_->u_max; }
DynamicsData& ProblemEvaluator::model_data() { return *impl_->model_data; }

double ProblemEvaluator::stage_cost(int k, const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& u) {
  Impl& s = *impl_;
  s.check_xu(k, x, u, "stage_cost");
  const Eigen::Ref<const Eigen::VectorXd> uk = s.control(k, u);
  double cost = 0.0;
  for (auto& a : s.stages[static_cast<std::size_t>(k)]) {
    a.residual->calc(*s.model, *s.model_data, x, uk, *a.data);
    cost += 0.5 * a.data->r.squaredNorm();
  }
  return cost;
}

double ProblemEvaluator::stage_derivatives(int k, const Eigen::Ref<const Eigen::VectorXd>& x,
                                           const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> lx,
                                           Eigen::Ref<Eigen::VectorXd> lu, Eigen::Ref<Eigen::MatrixXd> lxx,
                                           Eigen::Ref<Eigen::MatrixXd> luu, Eigen::Ref<Eigen::MatrixXd> lux) {
  Impl& s = *impl_;
  constexpr const char* call = "stage_derivatives";
  s.check_xu(k, x, u, call);
  require_size(lx.size(), s.ndx, "lx", call);
  require_size(lu.size(), s.nu, "lu", call);
  require_matrix(lxx, s.ndx, s.ndx, "lxx", call);
  require_matrix(luu, s.nu, s.nu, "luu", call);
  require_matrix(lux, s.nu, s.ndx, "lux", call);
  lx.setZero();
  lu.setZero();
  lxx.setZero();
  luu.setZero();
  lux.setZero();
  const Eigen::Ref<const Eigen::VectorXd> uk = s.control(k, u);
  GaussNewtonTerms out{lx, lu, lxx, luu, lux};
  double cost = 0.0;
  for (auto& a : s.stages[static_cast<std::size_t>(k)]) {
    ResidualData& d = *a.data;
    a.residual->calc_diff(*s.model, *s.model_data, x, uk, d);
    cost += 0.5 * d.r.squaredNorm();
    // Paper (17)-(18): gradient Rx^T r, Gauss-Newton Hessian Rx^T Rx (and the u / ux blocks),
    // each term adding its share with the structure of its Jacobians (lower triangles).
    a.residual->add_gauss_newton(d, a.with_control, out);
  }
  symmetrize_from_lower(lxx);
  symmetrize_from_lower(luu);
  return cost;
}

int ProblemEvaluator::stage_residual_size(int k) const {
  impl_->check_stage(k, "stage_residual_size");
  return impl_->residual_size[static_cast<std::size_t>(k)];
}

void ProblemEvaluator::stage_residual(int k, const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> r,
                                      Eigen::Ref<Eigen::MatrixXd> Rx, Eigen::Ref<Eigen::MatrixXd> Ru) {
  Impl& s = *impl_;
  constexpr const char* call = "stage_residual";
  s.check_xu(k, x, u, call);
  const int nr = s.residual_size[static_cast<std::size_t>(k)];
  require_size(r.size(), nr, "r", call);
  require_matrix(Rx, nr, s.ndx, "Rx", call);
  require_matrix(Ru, nr, s.nu, "Ru", call);
  const Eigen::Ref<const Eigen::VectorXd> uk = s.control(k, u);
  for (auto& a : s.stages[static_cast<std::size_t>(k)]) {
    ResidualData& d = *a.data;
    a.residual->calc_diff(*s.model, *s.model_data, x, uk, d);
    const int n = static_cast<int>(d.r.size());
    r.segment(a.offset, n) = d.r;
    Rx.middleRows(a.offset, n) = d.Rx;
    if (a.with_control)
      Ru.middleRows(a.offset, n) = d.Ru;
    else
      Ru.middleRows(a.offset, n).setZero();
  }
}

void ProblemEvaluator::shape(Trajectory& traj) const {
  const Impl& s = *impl_;
  if (s.shaped(traj)) return;
  traj.x.resize(static_cast<std::size_t>(s.N) + 1);
  traj.u.resize(static_cast<std::size_t>(s.N));
  for (auto& x : traj.x)
    if (x.size() != s.nx) x = s.problem->x0;
  for (auto& u : traj.u)
    if (u.size() != s.nu) u = s.u_guess;
}

double ProblemEvaluator::rollout(Trajectory& traj) {
  Impl& s = *impl_;
  shape(traj);
  traj.x[0] = s.problem->x0;
  for (int k = 0; k < s.N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    s.model->step(traj.x[i], traj.u[i], s.problem->dt, traj.x[i + 1], *s.model_data);
    if (!traj.x[i + 1].allFinite()) {
      // Never NaN in the trajectory (solver.hpp): the rest is held at the last finite state.
      for (std::size_t j = i + 1; j < traj.x.size(); ++j) traj.x[j] = traj.x[i];
      return std::numeric_limits<double>::infinity();
    }
  }
  const double cost = total_cost(traj);
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

double ProblemEvaluator::total_cost(const Trajectory& traj) {
  Impl& s = *impl_;
  if (!s.shaped(traj))
    throw std::invalid_argument("ProblemEvaluator::total_cost: the trajectory does not have the problem's shape (" +
                                std::to_string(s.N + 1) + " states of " + std::to_string(s.nx) + ", " +
                                std::to_string(s.N) + " controls of " + std::to_string(s.nu) + ")");
  double cost = 0.0;
  for (int k = 0; k < s.N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    cost += stage_cost(k, traj.x[i], traj.u[i]);
  }
  cost += stage_cost(s.N, traj.x[static_cast<std::size_t>(s.N)], s.no_control);
  return cost;
}

void ProblemEvaluator::initial_guess(Trajectory& traj) {
  Impl& s = *impl_;
  shape(traj);
  for (auto& u : traj.u) u = s.u_guess;
  rollout(traj);
}

void ProblemEvaluator::shift_warm_start(const Trajectory& previous, Trajectory& traj) {
  Impl& s = *impl_;
  if (previous.u.empty()) {
    initial_guess(traj);
    return;
  }
  for (const auto& u : previous.u)
    if (u.size() != s.nu)
      throw std::invalid_argument("ProblemEvaluator::shift_warm_start: a previous control has size " +
                                  std::to_string(u.size()) + ", expected " + std::to_string(s.nu));
  if (&previous == &traj) {
    // In place: reading u_{k+1} before it is overwritten.
    shape(traj);
    for (int k = 0; k + 1 < s.N; ++k) traj.u[static_cast<std::size_t>(k)] = traj.u[static_cast<std::size_t>(k) + 1];
  } else {
    shape(traj);
    const std::size_t m = previous.u.size();
    for (std::size_t k = 0; k < static_cast<std::size_t>(s.N); ++k) traj.u[k] = previous.u[std::min(k + 1, m - 1)];
  }
  rollout(traj);
}

void ProblemEvaluator::clamp_controls(Eigen::Ref<Eigen::VectorXd> u) const {
  require_size(u.size(), impl_->nu, "u", "clamp_controls");
  u = u.cwiseMax(impl_->u_min).cwiseMin(impl_->u_max);
}

}  // namespace osprey::ocp
