// nmpc: nonlinear model-predictive control over the full multibody dynamics (README.md).
//
// Owns a solver plugin and, through a problem template file (docs/problems.md), a dynamics-model
// plugin. For every goal from the mission it builds the problem (target, duration, the estimated
// start), solves it, and publishes the whole reference trajectory (states and controls). Modes:
//   open_loop  solve once per goal (the paper's: the object pose is frozen when the approach starts);
//   receding   replan every period, shrinking the horizon towards the fixed arrival time
//              (dt = time to go / N), warm-started from the previous solution. Each replan starts from
//              the current plan's own state at t while the estimate stays inside a tube around it
//              (replan_from: reference), else from the estimate (see DoConfigure's note);
//   direct     receding, and the first control goes straight to the plant (rotor speeds squared and
//              joint torques), bypassing the tracking controllers.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "goal_problem.hpp"
#include "osprey/component.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/format.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/ocp/hover.hpp"
#include "osprey/ocp/problem_file.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"
#include "plan_sampling.hpp"

namespace {

using osprey::Time;
using osprey::msg::ManipulationGoal;
using osprey::msg::PlannerStatus;
namespace nmpc = osprey::nmpc;
using nmpc::percentile;

enum class Mode { OpenLoop, Receding, Direct };

class Nmpc final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "nmpc";
    d.version = "1.0.0";
    d.description =
        "Nonlinear MPC on the full multibody dynamics: solves a problem template per goal and publishes the "
        "reference trajectory (open_loop, receding with a shrinking horizon, or direct actuator commands)";
    d.default_rate_hz = 100.0;
    d.params = {
        ParamSpec::path("problem").describe(
            "problem template (docs/problems.md) with a tip_position cost named by 'reach_term'; its model is the "
            "NMPC's dynamics model"),
        ParamSpec::plugin("solver", osprey::PluginFamily::Solver, "stagewise_newton").describe("the solver plugin"),
        ParamSpec::string("mode", "receding")
            .one_of({"open_loop", "receding", "direct"})
            .describe("open_loop: one solve per goal; receding: replan every period; direct: receding and send u_0 "
                      "to the plant"),
        ParamSpec::string("reach_term", "reach")
            .describe("name of the template's tip_position cost the goals retarget"),
        ParamSpec::string("above_term", "above_target")
            .describe("name of the template's ground_clearance cost on the base that tip goals raise to the target's "
                      "height plus "
                      "base_above_target_m (empty: none)"),
        ParamSpec::real("base_above_target_m", 0.05)
            .range(-10, 10)
            .describe("tip goals: keep the base at least this far above the target [m] (approach from above, clear of "
                      "the stand)"),
        ParamSpec::string("base_frame", "base_link").describe("frame that base goals bring to the target"),
        ParamSpec::integer("first_iterations", 100)
            .range(1, 100000)
            .describe("iteration budget of the first solve of a goal (cold start)"),
        ParamSpec::integer("replan_iterations", 3)
            .range(1, 100000)
            .describe("iteration budget of every replan (warm-started; receding and direct)"),
        ParamSpec::real("min_dt", 0.01)
            .range(1e-4, 1.0)
            .describe(
                "receding: stop replanning once time to go / N falls below this [s]; the reference then runs out"),
        ParamSpec::string("replan_from", "reference")
            .one_of({"reference", "estimate"})
            .describe("receding/direct: start every replan from the current plan's state at t while the estimate "
                      "stays within replan_tube_m of it (the tracking controller's feedback and integrators then "
                      "remove model mismatch), or always from the estimate"),
        ParamSpec::real("replan_tube_m", 0.08)
            .range(0.0, 100.0)
            .describe(
                "replan_from reference: largest distance of the estimated base position (or of the estimated joints, "
                "in rad) from the plan before a replan restarts from the estimate"),
        ParamSpec::real("payload_mass", 0.0)
            .range(0.0, 100.0)
            .describe(
                "mass of the object [kg]: while a goal says the gripper holds it, the model carries it at the tip "
                "(the template's model plugin must take 'payload_mass', as quadrotor_arm does)"),
        ParamSpec::real("replan_failure_timeout_s", 0.0)
            .range(0.0, 60)
            .describe("receding: a replan that fails (warm and cold) keeps the last good plan in force and the next "
                      "period tries again; the goal fails when replans have failed this long without a break [s]; 0: "
                      "the first failed replan fails the goal"),
        ParamSpec::real("max_solve_time_s", 0.0)
            .range(0.0, 60.0)
            .describe("wall-time budget per solve in real-time runs (0: none). Never applied in sim time, where it "
                      "would make "
                      "runs irreproducible"),
    };
    d.reports = {
        {"solves", "solves run"},
        {"failures", "solves that failed"},
        {"goals", "goals received"},
        {"rate_hz", "achieved replanning rate [Hz], 0 open loop"},
        {"solve_ms_p50", "median solve time [ms]"},
        {"solve_ms_p90", "90th percentile solve time [ms]"},
        {"solve_ms_max", "longest solve [ms]"},
        {"overruns", "solves that overran their period"},
        {"replans_from_plan", "replans started from the plan instead of the estimate"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    terms_.problem_file = p.get_string("problem");
    const std::string& mode = p.get_string("mode");
    mode_ = mode == "open_loop" ? Mode::OpenLoop : mode == "direct" ? Mode::Direct : Mode::Receding;
    terms_.reach_term = p.get_string("reach_term");
    terms_.base_frame = p.get_string("base_frame");
    terms_.above_term = p.get_string("above_term");
    terms_.above_m = p.get_double("base_above_target_m");
    first_iterations_ = static_cast<int>(p.get_int("first_iterations"));
    replan_iterations_ = static_cast<int>(p.get_int("replan_iterations"));
    min_dt_ = p.get_double("min_dt");
    max_solve_time_s_ = p.get_double("max_solve_time_s");
    replan_failure_timeout_ = osprey::from_seconds(p.get_double("replan_failure_timeout_s"));
    terms_.payload_mass = p.get_double("payload_mass");
    // Why replan from the plan: a replan from the estimate starts the new reference at the
    // measured state, so the tracking controller never sees an error and its integrators never
    // learn a disturbance the model lacks (mass mismatch, a centre-of-mass offset): the vehicle then
    // settles where the NMPC's wrong prediction balances, centimetres off (measured in the sweep).
    // Starting from the plan's own state at t keeps the reference continuous and leaves the offset
    // to the controller; the tube sends the replan back to the estimate after a real deviation.
    replan_from_reference_ = p.get_string("replan_from") == "reference";
    replan_tube_m_ = p.get_double("replan_tube_m");

    solver_context_ = context().child("solver");
    solver_ = context().plugins().create<osprey::Solver>(p.at("solver"), *solver_context_);
    // Load the template once now: a bad file, a missing reach term or base frame fails at load time.
    load(osprey::msg::ManipulationGoal{}, nullptr);
    nx_ = loaded_->model->nx();
    nu_ = loaded_->model->nu();
    n_rotors_ = nu_ - static_cast<int>(loaded_->model->nv() > 6 ? loaded_->model->nv() - 6 : 0);
    if (loaded_->tip_frame < 0)
      throw osprey::InputError(p.where("problem"), terms_.problem_file + ": the NMPC template needs a 'tip_frame'");
    solve_ms_.reserve(1 << 16);
    // Published messages come from pools (no allocation per replan once the readers' queues are
    // full); a reference's arrays keep their capacity across reuse.
    osprey::msg::ReferenceTrajectory prototype;
    const int N = loaded_->problem.horizon;
    prototype.states.resize(static_cast<Eigen::Index>(N + 1) * nx_);
    prototype.controls.resize(static_cast<Eigen::Index>(N) * nu_);
    reference_pool_.emplace(prototype);
    status_pool_.emplace(PlannerStatus{});
  }

  void DoStep(Time t) override {
    if (auto s = state_.latest(); s && s->valid && static_cast<int>(s->x.size()) == nx_) {
      x_ = s->x;
      have_state_ = true;
    }
    if (auto g = goal_port_.latest(); g && g->sequence > goal_.sequence) start_goal(*g, t);

    if (active_ && mode_ != Mode::OpenLoop && state_code_ != PlannerStatus::kFailed && have_reference_) {
      const double to_go = osprey::to_seconds(arrival_ - t);
      if (goal_.kind != ManipulationGoal::kHold && to_go / horizon_ >= min_dt_) replan(t, to_go);
    }
    if (active_ && have_reference_ && state_code_ == PlannerStatus::kTracking && t >= arrival_) {
      state_code_ = PlannerStatus::kArrived;
      // The plan's last control need not hold its final state (it may still be braking); what
      // follows the plan is a hover at that state with the controls that hold it.
      hold_at(solution_.x.back(), t);
    }
    if (mode_ == Mode::Direct && have_reference_) send_direct(t);
    publish_status(t);
  }

  void DoDeactivate() override {
    auto& c = context();
    c.report("solves", osprey::Value::from_int(static_cast<std::int64_t>(solve_ms_.size())));
    c.report("failures", osprey::Value::from_int(failures_));
    c.report("goals", osprey::Value::from_int(goals_));
    const double rate = replan_time_s_ > 0 ? static_cast<double>(replans_) / replan_time_s_ : 0.0;
    c.report("rate_hz", osprey::Value::from_double(mode_ == Mode::OpenLoop ? 0.0 : rate));
    c.report("solve_ms_p50", osprey::Value::from_double(percentile(solve_ms_, 0.5)));
    c.report("solve_ms_p90", osprey::Value::from_double(percentile(solve_ms_, 0.9)));
    c.report("solve_ms_max", osprey::Value::from_double(
                                 solve_ms_.empty() ? 0.0 : *std::max_element(solve_ms_.begin(), solve_ms_.end())));
    c.report("overruns", osprey::Value::from_int(overruns_));
    c.report("replans_from_plan", osprey::Value::from_int(replans_from_plan_));
  }

 private:
  struct ActiveGoal {
    std::int64_t sequence = 0;
    int kind = ManipulationGoal::kHold;
  };

  /// The template with a goal's overrides (goal_problem.hpp); without a goal (x null) the template
  /// as it is, checked for the terms and frames the goals need.
  void load(const ManipulationGoal& g, const Eigen::VectorXd* x) {
    std::vector<std::string> overrides;
    if (x != nullptr) overrides = terms_.overrides(g, *x, loaded_ != nullptr);
    // model_context_ of the previous problem must outlive its model: keep both in the struct.
    auto next = std::make_unique<osprey::ocp::LoadedProblem>(
        osprey::ocp::load_problem(terms_.problem_file, overrides, context()));
    if (x == nullptr) terms_.check(*next);
    loaded_ = std::move(next);
  }

  void start_goal(const ManipulationGoal& g, Time t) {
    goal_.sequence = g.sequence;
    goal_.kind = g.kind;
    ++goals_;
    solves_this_goal_ = 0;
    failing_since_ = -1;
    active_ = true;
    if (!have_state_) {
      state_code_ = PlannerStatus::kFailed;
      context().logger().warn("goal " + std::to_string(g.sequence) + " before any valid state: ignored");
      return;
    }
    if (g.kind == ManipulationGoal::kHold) {
      hold(t);
      return;
    }
    if (!(g.duration_s > 0.0)) {
      state_code_ = PlannerStatus::kFailed;
      context().logger().warn("goal " + std::to_string(g.sequence) + ": duration_s must be positive");
      return;
    }
    try {
      load(g, &x_);
    } catch (const std::exception& e) {
      state_code_ = PlannerStatus::kFailed;
      ++failures_;
      context().logger().warn(std::string("goal ") + std::to_string(g.sequence) + ": " + e.what());
      return;
    }
    horizon_ = loaded_->problem.horizon;
    loaded_->problem.x0 = x_;
    last_replan_ = -1;  // the rate counts replanning periods, not the gaps between goals
    arrival_ = t + osprey::from_seconds(g.duration_s);
    state_code_ = PlannerStatus::kPlanning;
    have_reference_ = false;
    solution_ = osprey::Trajectory{};
    if (solve(t, first_iterations_, osprey::Trajectory{})) state_code_ = PlannerStatus::kTracking;
  }

  /// A hold goal: the current pose at rest, hover controls (no solve).
  void hold(Time t) { hold_at(x_, t); }

  /// Publishes a constant reference: `state` level at its heading, at rest, with the controls that
  /// hold it (the template's hover if none do).
  void hold_at(const Eigen::VectorXd& state, Time t) {
    const Eigen::VectorXd x = osprey::ocp::level_at_rest(*loaded_->model, state);
    Eigen::VectorXd u;
    try {
      u = osprey::ocp::hover_controls(*loaded_->model, x, loaded_->problem.dt);
    } catch (const std::exception&) {
      u = loaded_->hover_u.size() == nu_ ? loaded_->hover_u : Eigen::VectorXd::Zero(nu_);
    }
    const int N = loaded_->problem.horizon;
    solution_.x.assign(static_cast<std::size_t>(N) + 1, x);
    solution_.u.assign(static_cast<std::size_t>(N), u);
    solution_start_ = t;
    solution_dt_ = loaded_->problem.dt;
    arrival_ = t;
    have_reference_ = true;
    state_code_ = PlannerStatus::kArrived;
    publish_reference(t);
  }

  void replan(Time t, double to_go) {
    osprey::OptimalControlProblem& problem = loaded_->problem;
    problem.x0 = x_;
    if (replan_from_reference_ && plan_state_at(t, planned_x_) && within_tube(planned_x_)) {
      problem.x0 = planned_x_;
      ++replans_from_plan_;
    }
    const double dt = to_go / horizon_;
    // Warm start: the previous solution resampled on the new (shorter) grid.
    nmpc::resample(plan(), t, dt, warm_);
    problem.dt = dt;
    const auto start = std::chrono::steady_clock::now();
    // A warm start that no longer fits (the open-loop rollout of the shifted controls from a state
    // far off the plan diverges) gets one cold retry from the hover guess before the goal fails.
    if (replan_failure_timeout_ <= 0) {
      if (!solve(t, replan_iterations_, warm_, false)) solve(t, first_iterations_, osprey::Trajectory{});
    } else if (solve(t, replan_iterations_, warm_, false) || solve(t, first_iterations_, osprey::Trajectory{}, false)) {
      if (failing_since_ >= 0)
        context().logger().info("goal " + std::to_string(goal_.sequence) + ": replanning again after " +
                                osprey::format_significant(osprey::to_seconds(t - failing_since_), 3) +
                                " s of failed replans");
      failing_since_ = -1;
    } else {
      // The estimate may be passing through a state the model cannot roll out from (a vehicle
      // lifting off with its arm swinging): the plan in force goes on, the next period tries again.
      ++failures_;
      if (failing_since_ < 0) {
        failing_since_ = t;
        context().logger().warn("goal " + std::to_string(goal_.sequence) + ": replan failed: " + last_message_ +
                                " (the last good plan stays in force; retrying for up to " +
                                osprey::format_significant(osprey::to_seconds(replan_failure_timeout_), 3) + " s)");
      }
      if (t - failing_since_ >= replan_failure_timeout_) {
        state_code_ = PlannerStatus::kFailed;
        context().logger().warn("goal " + std::to_string(goal_.sequence) + ": replans failed for " +
                                osprey::format_significant(osprey::to_seconds(t - failing_since_), 3) +
                                " s: the goal fails");
      }
    }
    ++replans_;
    if (last_replan_ >= 0) replan_time_s_ += osprey::to_seconds(t - last_replan_);
    last_replan_ = t;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (context().rate_hz() > 0 && ms * 1e-3 > 1.0 / context().rate_hz()) ++overruns_;
  }

  /// The current solution's state at t: between its stages along the model's manifold.
  bool plan_state_at(Time t, Eigen::VectorXd& out) {
    return nmpc::plan_state_at(*loaded_->model, plan(), t, tangent_, out);
  }
  nmpc::Plan plan() const { return nmpc::Plan{solution_, solution_start_, solution_dt_}; }

  /// Whether the estimate is close enough to the plan's state to continue the plan.
  bool within_tube(const Eigen::VectorXd& planned) const {
    const osprey::ConstStateView estimate(x_), planned_state(planned);
    if ((estimate.position() - planned_state.position()).norm() > replan_tube_m_) return false;
    return estimate.num_joints() == 0 ||
           (estimate.joints() - planned_state.joints()).cwiseAbs().maxCoeff() <= replan_tube_m_;
  }

  /// Solves the current problem; publishes and keeps the result if it is usable.
  bool solve(Time t, int iterations, const osprey::Trajectory& warm, bool final_attempt = true) {
    osprey::SolverBudget budget;
    budget.max_iterations = iterations;
    if (context().real_time() && max_solve_time_s_ > 0) budget.max_time_s = max_solve_time_s_;
    const auto start = std::chrono::steady_clock::now();
    osprey::SolverStatistics stats;
    try {
      stats = solver_->solve(loaded_->problem, warm, budget, trial_);
    } catch (const std::exception& e) {
      // A solver that throws fails this solve like one that diverges: the last good plan stays in
      // force and the status says so; the node (and the vehicle's control loop) goes on.
      stats.status = osprey::SolverStatus::Diverged;
      stats.message = std::string("threw: ") + e.what();
      trial_.x.clear();
      trial_.u.clear();
    }
    solve_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    ++solves_this_goal_;
    last_iterations_ = stats.iterations;
    last_status_ = static_cast<int>(stats.status);
    last_message_ = std::string(osprey::status_name(stats.status)) + ": " + stats.message;
    bool finite = !trial_.x.empty() && trial_.u.size() + 1 == trial_.x.size();
    for (const auto& x : trial_.x) finite = finite && x.allFinite();
    for (const auto& u : trial_.u) finite = finite && u.allFinite();
    const bool usable = finite && (stats.status == osprey::SolverStatus::Converged ||
                                   stats.status == osprey::SolverStatus::BudgetExhausted);
    if (!usable) {
      if (!final_attempt) return false;
      ++failures_;
      state_code_ = PlannerStatus::kFailed;
      context().logger().warn("goal " + std::to_string(goal_.sequence) + ": solver " +
                              osprey::status_name(stats.status) + ": " + stats.message +
                              " (the last good reference stays in force)");
      return false;
    }
    std::swap(solution_, trial_);
    solution_start_ = t;
    solution_dt_ = loaded_->problem.dt;
    last_cost_ = stats.final_cost();
    have_reference_ = true;
    publish_reference(t);
    return true;
  }

  void publish_reference(Time t) {
    std::shared_ptr<osprey::msg::ReferenceTrajectory> m = reference_pool_->acquire();
    m->stamp = t;
    m->start = solution_start_;
    m->dt = solution_dt_;
    m->nx = nx_;
    m->nu = nu_;
    m->sequence = ++reference_sequence_;
    m->states.resize(static_cast<Eigen::Index>(solution_.x.size()) * nx_);
    for (std::size_t k = 0; k < solution_.x.size(); ++k)
      m->states.segment(static_cast<Eigen::Index>(k) * nx_, nx_) = solution_.x[k];
    m->controls.resize(static_cast<Eigen::Index>(solution_.u.size()) * nu_);
    for (std::size_t k = 0; k < solution_.u.size(); ++k)
      m->controls.segment(static_cast<Eigen::Index>(k) * nu_, nu_) = solution_.u[k];
    reference_.publish(std::move(m));
    // The planned tip position at the reference's end (for the mission's checks and the log).
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    loaded_->model->frame_pose(solution_.x.back(), loaded_->tip_frame, p, R, *model_data());
    planned_tip_ = p;
  }

  osprey::DynamicsData* model_data() {
    if (!model_data_ || model_data_owner_ != loaded_->model.get()) {
      model_data_ = loaded_->model->create_data();
      model_data_owner_ = loaded_->model.get();
    }
    return model_data_.get();
  }

  /// Direct mode: the control of the current solution at time t (zero-order hold per stage).
  void send_direct(Time t) {
    const int N = static_cast<int>(solution_.u.size());
    if (N == 0) return;
    const double f = osprey::to_seconds(t - solution_start_) / solution_dt_;
    const int k = std::clamp(static_cast<int>(std::floor(f)), 0, N - 1);
    const Eigen::VectorXd& u = solution_.u[static_cast<std::size_t>(k)];
    auto r = std::make_shared<osprey::msg::RotorCommand>();
    r->stamp = t;
    r->speeds_squared = u.head(n_rotors_);
    rotors_.publish(std::move(r));
    if (nu_ > n_rotors_) {
      auto j = std::make_shared<osprey::msg::JointCommand>();
      j->stamp = t;
      j->mode = osprey::msg::JointControlMode::kTorque;
      j->torque = u.tail(nu_ - n_rotors_);
      joints_.publish(std::move(j));
    }
  }

  void publish_status(Time t) {
    std::shared_ptr<PlannerStatus> s = status_pool_->acquire();
    s->stamp = t;
    s->goal_sequence = goal_.sequence;
    s->state = state_code_;
    s->time_to_go_s = active_ ? std::max(0.0, osprey::to_seconds(arrival_ - t)) : 0.0;
    s->solves = solves_this_goal_;
    s->iterations = last_iterations_;
    s->solver_status = last_status_;
    s->cost = last_cost_;
    s->planned_tip = planned_tip_;
    status_.publish(std::move(s));
  }

  osprey::InputPort<osprey::msg::MultibodyState> state_{*this, "state", "estimated state (flat x of the model)"};
  osprey::InputPort<ManipulationGoal> goal_port_{*this, "goal", "goals from the mission"};
  osprey::OutputPort<osprey::msg::ReferenceTrajectory> reference_{*this, "reference",
                                                                  "the planned trajectory (states, controls)"};
  osprey::OutputPort<PlannerStatus> status_{*this, "status", "planner state for the current goal, every step"};
  osprey::OutputPort<osprey::msg::RotorCommand> rotors_{*this, "rotors", "direct mode: rotor speeds squared u_0"};
  osprey::OutputPort<osprey::msg::JointCommand> joints_{*this, "joints",
                                                        "direct mode: joint torques u_0 (torque mode)"};

  nmpc::GoalTerms terms_;  ///< the template and the terms the goals address
  Mode mode_ = Mode::Receding;
  int first_iterations_ = 100, replan_iterations_ = 3;
  double min_dt_ = 0.01, max_solve_time_s_ = 0.0, replan_tube_m_ = 0.08;
  Time replan_failure_timeout_ = 0, failing_since_ = -1;
  std::string last_message_;
  bool replan_from_reference_ = true;

  std::unique_ptr<osprey::Context> solver_context_;
  osprey::PluginPtr<osprey::Solver> solver_;
  std::unique_ptr<osprey::ocp::LoadedProblem> loaded_;
  std::unique_ptr<osprey::DynamicsData> model_data_;
  const osprey::DynamicsModel* model_data_owner_ = nullptr;
  int nx_ = 0, nu_ = 0, n_rotors_ = 0, horizon_ = 1;

  Eigen::VectorXd x_;
  bool have_state_ = false, active_ = false, have_reference_ = false;
  ActiveGoal goal_;
  Time arrival_ = 0, solution_start_ = 0, last_replan_ = -1;
  double solution_dt_ = 0.0, last_cost_ = 0.0, replan_time_s_ = 0.0;
  osprey::Trajectory solution_, trial_, warm_;
  Eigen::Vector3d planned_tip_ = Eigen::Vector3d::Zero();
  int state_code_ = PlannerStatus::kIdle, last_status_ = 0;
  std::int64_t last_iterations_ = 0, solves_this_goal_ = 0, reference_sequence_ = 0;
  std::int64_t goals_ = 0, failures_ = 0, replans_ = 0, overruns_ = 0, replans_from_plan_ = 0;
  Eigen::VectorXd planned_x_, tangent_;
  std::vector<double> solve_ms_;
  std::optional<osprey::MessagePool<osprey::msg::ReferenceTrajectory>> reference_pool_;
  std::optional<osprey::MessagePool<PlannerStatus>> status_pool_;
};

}  // namespace

OSPREY_PLUGIN(Nmpc)
