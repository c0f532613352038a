// mock_planner: a component that owns nested algorithm plugins (a dynamics model and a solver),
// resolved and validated by the loader from its parameters, as the NMPC component does.
#include "osprey/component.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"

namespace {

class MockPlanner final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_planner";
    d.version = "1.0.0";
    d.description = "Solves a small optimal control problem each step with nested plugins; publishes u_0";
    d.default_rate_hz = 10.0;
    d.params = {
        ParamSpec::plugin("dynamics", osprey::PluginFamily::DynamicsModel, "mock_dynamics").describe("dynamics model"),
        ParamSpec::plugin("solver", osprey::PluginFamily::Solver, "mock_solver").describe("solver"),
        ParamSpec::integer("horizon", 10).range(1, 10000).describe("N"),
        ParamSpec::real("dt", 0.05).range(1e-6, 10).describe("step [s]"),
    };
    d.reports = {
        {"solves", "plans computed"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    dynamics_context_ = context().child("dynamics");
    solver_context_ = context().child("solver");
    model_ = context().plugins().create<osprey::DynamicsModel>(p.at("dynamics"), *dynamics_context_);
    solver_ = context().plugins().create<osprey::Solver>(p.at("solver"), *solver_context_);
    problem_.model = model_.get();
    problem_.horizon = static_cast<int>(p.get_int("horizon"));
    problem_.dt = p.get_double("dt");
    problem_.x0 = Eigen::VectorXd::Zero(model_->nx());
  }
  void DoStep(osprey::Time t) override {
    if (const auto s = state_.latest(); s && static_cast<int>(s->data.size()) == model_->nx())
      problem_.x0 = Eigen::Map<const Eigen::VectorXd>(s->data.data(), model_->nx());
    const auto stats = solver_->solve(problem_, solution_, budget_, solution_);
    ++solves_;
    auto plan = std::make_shared<osprey::msg::Vector>();
    plan->stamp = t;
    if (!solution_.u.empty()) plan->data.assign(solution_.u[0].data(), solution_.u[0].data() + solution_.u[0].size());
    plan_.publish(std::move(plan));
    auto status = std::make_shared<osprey::msg::Vector>();
    status->stamp = t;
    status->data = {static_cast<double>(stats.status), static_cast<double>(stats.iterations)};
    status_.publish(std::move(status));
  }
  void DoDeactivate() override { context().report("solves", osprey::Value::from_int(solves_)); }

 private:
  osprey::InputPort<osprey::msg::Vector> state_{*this, "state", "initial state (nx values); zero until it arrives"};
  osprey::OutputPort<osprey::msg::Vector> plan_{*this, "plan", "first control of the solution"};
  osprey::OutputPort<osprey::msg::Vector> status_{*this, "status", "[status code, iterations]"};
  std::unique_ptr<osprey::Context> dynamics_context_, solver_context_;
  osprey::PluginPtr<osprey::DynamicsModel> model_;
  osprey::PluginPtr<osprey::Solver> solver_;
  osprey::OptimalControlProblem problem_;
  osprey::Trajectory solution_;
  osprey::SolverBudget budget_;
  std::int64_t solves_ = 0;
};

}  // namespace

OSPREY_PLUGIN(MockPlanner)
