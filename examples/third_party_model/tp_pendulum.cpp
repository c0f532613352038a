// tp_pendulum: a damped pendulum driven by a torque, as a third-party osprey dynamics-model plugin
// (family 'dynamics_model'), with exact derivatives.
//
// State x = (theta, omega), theta from straight down; control u = (torque). Semi-implicit Euler,
// like osprey's multibody step (paper (6)-(7)):
//   omega' = omega + dt (u / (m l^2) - (g / l) sin(theta) - c omega),   theta' = theta + dt omega'.
// No floating base: nx = ndx = 2, plain vector addition. One frame, "bob", the point mass at
// (l sin(theta), 0, -l cos(theta)) in the pivot's frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <osprey/families/dynamics_model.hpp>
#include <osprey/plugin.hpp>

namespace {

class TpPendulum final : public osprey::DynamicsModel {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "tp_pendulum";
    d.version = "0.1.0";
    d.description = "Damped pendulum with a torque input (example of a third-party dynamics model)";
    d.params = {
        ParamSpec::real("length", 0.5).range(1e-3, 100).describe("pivot to bob [m]"),
        ParamSpec::real("mass", 1.0).range(1e-6, 1e6).describe("the bob's mass [kg]"),
        ParamSpec::real("damping", 0.1).at_least(0).describe("c [1/s]"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("[m/s^2]"),
        ParamSpec::real("torque_limit", 5.0).at_least(0).describe("|u| <= torque_limit [N m]"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    l_ = p.get_double("length");
    m_ = p.get_double("mass");
    c_ = p.get_double("damping");
    g_ = p.get_double("gravity");
    const double limit = p.get_double("torque_limit");
    set_sizes(2, 2, 0, 1, false);
    set_control_bounds(Eigen::VectorXd::Constant(1, -limit), Eigen::VectorXd::Constant(1, limit));
    set_frames({"bob"});
    set_total_mass(m_);
  }
  void DoNeutral(VectorRef x) const override { x.setZero(); }
  void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const override { out = x + dx; }
  void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const override { out = x1 - x0; }
  void DoDifferenceJacobian(ConstVectorRef, ConstVectorRef, Eigen::Ref<Eigen::MatrixXd> J,
                            osprey::DynamicsData&) const override {
    J.setIdentity();
  }
  void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef x_next, osprey::DynamicsData&) const override {
    const double omega = x[1] + dt * acceleration(x[0], x[1], u[0]);
    x_next[0] = x[0] + dt * omega;
    x_next[1] = omega;
  }
  void DoLinearize(ConstVectorRef x, ConstVectorRef, double dt, MatrixRef A, MatrixRef B,
                   osprey::DynamicsData&) const override {
    // d omega' = (1 - dt c) d omega - dt (g / l) cos(theta) d theta + dt / (m l^2) du;
    // d theta' = d theta + dt d omega'.
    const double w_theta = -dt * (g_ / l_) * std::cos(x[0]), w_omega = 1.0 - dt * c_, w_u = dt / (m_ * l_ * l_);
    A(1, 0) = w_theta;
    A(1, 1) = w_omega;
    A(0, 0) = 1.0 + dt * w_theta;
    A(0, 1) = dt * w_omega;
    B(1, 0) = w_u;
    B(0, 0) = dt * w_u;
  }
  void DoFramePose(ConstVectorRef x, int, Eigen::Ref<Eigen::Vector3d> position, Eigen::Ref<Eigen::Matrix3d> rotation,
                   osprey::DynamicsData&) const override {
    position = Eigen::Vector3d(l_ * std::sin(x[0]), 0.0, -l_ * std::cos(x[0]));
    rotation = Eigen::AngleAxisd(-x[0], Eigen::Vector3d::UnitY()).toRotationMatrix();
  }
  void DoFramePositionJacobian(ConstVectorRef x, int, Eigen::Ref<Eigen::MatrixXd> J,
                               osprey::DynamicsData&) const override {
    J.setZero();
    J(0, 0) = l_ * std::cos(x[0]);
    J(2, 0) = l_ * std::sin(x[0]);
  }
  Eigen::Vector3d DoCenterOfMass(ConstVectorRef x, osprey::DynamicsData&) const override {
    return {l_ * std::sin(x[0]), 0.0, -l_ * std::cos(x[0])};
  }

 private:
  double acceleration(double theta, double omega, double torque) const {
    return torque / (m_ * l_ * l_) - (g_ / l_) * std::sin(theta) - c_ * omega;
  }

  double l_ = 0.5, m_ = 1.0, c_ = 0.1, g_ = 9.81;
};

}  // namespace

OSPREY_PLUGIN(TpPendulum)
