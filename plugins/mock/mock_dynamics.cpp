// mock_dynamics: a linear double integrator per axis, x = (p, v), with exact Jacobians.
// Can be told to return NaN after a number of steps (to test solvers' failure handling).
#include <atomic>
#include <limits>

#include "osprey/families/dynamics_model.hpp"
#include "osprey/plugin.hpp"

namespace {

/// The workspace (DoStep downcasts to it: the base passes only workspaces of this model).
class MockData final : public osprey::DynamicsData {
 public:
  std::int64_t steps = 0;
};

class MockDynamics final : public osprey::DynamicsModel {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_dynamics";
    d.version = "1.0.0";
    d.description = "Double integrator: v' = v + dt (u - c v), p' = p + dt v' (semi-implicit), Euclidean state (p, v)";
    d.params = {
        ParamSpec::integer("size", 1).range(1, 1000).describe("number of axes n: nx = ndx = 2n, nu = n"),
        ParamSpec::real("damping", 0.0).at_least(0).describe("c"),
        ParamSpec::real("u_limit", 1e9).at_least(0).describe("|u_i| <= u_limit"),
        ParamSpec::integer("nan_after_steps", -1)
            .at_least(-1)
            .describe("steps return NaN after this many calls per workspace (-1: never)"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    n_ = static_cast<int>(p.get_int("size"));
    c_ = p.get_double("damping");
    nan_after_ = p.get_int("nan_after_steps");
    set_sizes(2 * n_, 2 * n_, 0, n_, false);
    const double lim = p.get_double("u_limit");
    set_control_bounds(Eigen::VectorXd::Constant(n_, -lim), Eigen::VectorXd::Constant(n_, lim));
    set_total_mass(1.0);
  }
  std::unique_ptr<osprey::DynamicsData> DoCreateData() const override { return std::make_unique<MockData>(); }
  void DoNeutral(VectorRef x) const override { x.setZero(); }
  void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const override { out = x + dx; }
  void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const override { out = x1 - x0; }
  void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef x_next,
              osprey::DynamicsData& data) const override {
    auto& d = static_cast<MockData&>(data);
    ++d.steps;
    x_next.tail(n_) = x.tail(n_) + dt * (u - c_ * x.tail(n_));
    x_next.head(n_) = x.head(n_) + dt * x_next.tail(n_);
    if (nan_after_ >= 0 && d.steps > nan_after_) x_next.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  void DoLinearize(ConstVectorRef, ConstVectorRef, double dt, MatrixRef A, MatrixRef B,
                   osprey::DynamicsData&) const override {
    const auto I = Eigen::MatrixXd::Identity(n_, n_);
    A.setZero();
    B.setZero();
    A.topLeftCorner(n_, n_) = I;
    A.topRightCorner(n_, n_) = dt * (1 - dt * c_) * I;
    A.bottomRightCorner(n_, n_) = (1 - dt * c_) * I;
    B.topRows(n_) = dt * dt * I;
    B.bottomRows(n_) = dt * I;
  }

 private:
  int n_ = 1;
  double c_ = 0;
  std::int64_t nan_after_ = -1;
};

}  // namespace

OSPREY_PLUGIN(MockDynamics)
