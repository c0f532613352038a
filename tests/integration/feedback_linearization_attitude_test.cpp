// The feedback_linearization controller's attitude-and-thrust output (attitude_setpoint,
// msg::VehicleAttitudeSetpoint) in closed loop with the rigid-body model (1 ms steps, controller at
// 250 Hz): the thrust normalised through the vehicle's thrust curve reproduces the rotor model's
// force, the attitude is the one the allocated thrust direction needs, the rotor output is the same
// bit for bit whether the setpoint is connected or not, and the failsafe's setpoint is level.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "node_harness.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/multibody/flat_state.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/thrust_curve.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace mb = osprey::multibody;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr Time kMs = 1'000'000;
constexpr Time kControlPeriod = 4 * kMs;
constexpr double kPi = 3.14159265358979323846;

std::string model_path(const std::string& name) { return source_path("configs/models/" + name + ".yaml").string(); }

Matrix3d matrix(const Eigen::Vector4d& q) { return geometry::rotation_from_wxyz(q[0], q[1], q[2], q[3]); }

/// The controller on the rigid-body plant; `connect_setpoint` connects a reader to attitude_setpoint.
struct Loop {
  Loop(const std::string& params, bool connect_setpoint, const std::string& name = "quadrotor_arm")
      : model(mb::load_model(model_path(name))),
        data(model.create_data()),
        x(model.neutral_state()),
        node("feedback_linearization", "{model: " + model_path(name) + (params.empty() ? "" : ", " + params) + "}"),
        state(node.writer<msg::MultibodyState>("state", 1)),
        reference(node.writer<msg::ReferenceTrajectory>("reference", 4)),
        rotors(node.reader<msg::RotorCommand>("rotors", 1)),
        setpoint(connect_setpoint ? &node.reader<msg::VehicleAttitudeSetpoint>("attitude_setpoint", 1) : nullptr),
        u(VectorXd::Zero(model.num_controls())) {
    node.activate();
  }

  VectorXd flat() const {
    VectorXd f(mb::flat_state_size(model.num_joints()));
    mb::flat_from_state(x, f);
    return f;
  }

  /// Runs to `until`; every controller step calls `each` after the command is applied.
  template <class F>
  void run(double until, F&& each, Time invalid_from = -1, Time invalid_to = -1) {
    for (const Time end = from_seconds(until); t < end; t += kMs) {
      if (t % kControlPeriod == 0) {
        msg::MultibodyState s;
        s.stamp = t;
        s.x = flat();
        s.valid = !(t >= invalid_from && t < invalid_to);
        state.publish(s);
        node.step(t);
        if (auto cmd = rotors.take()) {
          u.head(model.num_rotors()) = cmd->speeds_squared;
          commands.push_back(cmd->speeds_squared);
        }
        if (setpoint) last_setpoint = setpoint->take();
        each();
      }
      u.tail(model.num_joints()) = hover_arm;
      model.step(data, x, u, 1e-3, x);
      ASSERT_TRUE(x.v.allFinite());
    }
  }

  mb::Model model;
  mb::Data data;
  mb::State x;
  NodeHarness node;
  OutputPort<msg::MultibodyState>& state;
  OutputPort<msg::ReferenceTrajectory>& reference;
  InputPort<msg::RotorCommand>& rotors;
  InputPort<msg::VehicleAttitudeSetpoint>* setpoint;
  VectorXd u, hover_arm = VectorXd::Zero(model.num_joints());
  std::vector<VectorXd> commands;
  std::shared_ptr<const msg::VehicleAttitudeSetpoint> last_setpoint;
  Time t = 0;
};

/// A reference of constant acceleration a along world x from rest at p0, level, arm at r0; its
/// controls are left zero so that the feed-forward is the inverse dynamics of the states.
msg::ReferenceTrajectory accelerating_reference(const Loop& loop, const Vector3d& p0, const VectorXd& r0, double a,
                                                double duration, double yaw) {
  const int n = loop.model.num_joints(), nx = mb::flat_state_size(n), nu = loop.model.num_controls();
  const double dt = 0.02;
  const int N = static_cast<int>(duration / dt);
  msg::ReferenceTrajectory ref;
  ref.dt = dt;
  ref.nx = nx;
  ref.nu = nu;
  ref.states.setZero((N + 1) * nx);
  ref.controls.setZero(N * nu);
  const Matrix3d R = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  for (int k = 0; k <= N; ++k) {
    const double s = k * dt;
    double* x = ref.states.data() + k * nx;
    Eigen::Map<Vector3d> position(x), velocity(x + 10 + n);
    Eigen::Map<Eigen::Vector4d> quaternion(x + 3);
    Eigen::Map<VectorXd> joints(x + 7, n);
    position = p0 + Vector3d(0.5 * a * s * s, 0, 0);
    quaternion = geometry::wxyz_from_rotation(R);
    joints = r0;
    velocity = R.transpose() * Vector3d(a * s, 0, 0);  // body-fixed nu
  }
  return ref;
}

TEST(FeedbackLinearizationAttitude, HoverSetpointIsLevelWithTheHeadingAndTheCurvesHoverThrust) {
  Loop loop("", true);
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
  const double yaw = 0.5;
  loop.x.g.R = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  loop.x.g.p = Vector3d(0, 0, 1);
  loop.x.r = r0;
  const VectorXd hover = loop.model.hover_controls(loop.data, r0);
  loop.hover_arm = hover.tail(2);
  loop.run(2.0, [] {});
  ASSERT_TRUE(loop.last_setpoint);
  const msg::VehicleAttitudeSetpoint& sp = *loop.last_setpoint;
  // Held without a reference: level, the first state's heading, at rest.
  const Eigen::Vector4d level(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2));
  EXPECT_LT((sp.orientation - level).norm(), 1e-6) << sp.orientation.transpose();
  EXPECT_LT(sp.body_rates.norm(), 1e-9);
  // The hover's thrust is the weight; its normalised command is the curve's, by hand:
  // 0.3 u^2 + 0.7 u = W / (4 k_t max_speed^2).
  const double weight = loop.model.total_mass() * 9.81;
  const double F_max = 4 * 1.4e-5 * 1070.0 * 1070.0;
  const double u_hover = (-0.7 + std::sqrt(0.49 + 4 * 0.3 * weight / F_max)) / 0.6;
  EXPECT_NEAR(sp.thrust_n, weight, 1e-5 * weight);
  EXPECT_NEAR(sp.thrust, u_hover, 1e-6);
  EXPECT_EQ(sp.stamp, loop.t - kControlPeriod);  // the last controller step
}

TEST(FeedbackLinearizationAttitude, ThrustReproducesTheRotorModelAndAttitudeIsTheThrustDirection) {
  // An accelerating, yawed reference: the vehicle tilts and the thrust varies over the run (the
  // quadrotor without arm: nothing swings).
  Loop loop("use_reference_controls: false", true, "quadrotor");
  const VectorXd r0 = VectorXd::Zero(0);
  const Vector3d p0(0, 0, 1);
  const double yaw = kPi / 3, a = 2.0;
  loop.x.g.p = p0;
  loop.x.g.R = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  loop.x.r = r0;
  loop.reference.publish(accelerating_reference(loop, p0, r0, a, 4.0, yaw));
  const mb::ThrustCurve curve = mb::ThrustCurve::collective(loop.model);
  const int nr = loop.model.num_rotors();
  const auto B_rotors = loop.model.control_matrix().topLeftCorner(6, nr);
  double lowest = 1, highest = 0, worst_direction = 0, worst_heading = 0;
  int checked = 0;
  loop.run(3.0, [&] {
    ASSERT_TRUE(loop.last_setpoint);
    const msg::VehicleAttitudeSetpoint& sp = *loop.last_setpoint;
    const VectorXd& w2 = loop.commands.back();
    // Thrust: the rotor model's force along the base z axis (k_t Omega^2 summed), and the curve
    // maps the normalised thrust back onto it.
    double rotor_force = 0;
    for (int i = 0; i < nr; ++i) rotor_force += loop.model.description().rotors[i].thrust_constant * w2[i];
    EXPECT_NEAR(sp.thrust_n, rotor_force, 1e-12 * rotor_force);
    EXPECT_NEAR(curve.force(sp.thrust), rotor_force, 1e-12 * rotor_force);
    EXPECT_GE(sp.thrust, 0.0);
    EXPECT_LE(sp.thrust, 1.0);
    lowest = std::min(lowest, sp.thrust);
    highest = std::max(highest, sp.thrust);
    EXPECT_NEAR(sp.orientation.norm(), 1.0, 1e-12);
    const Matrix3d R_sp = matrix(sp.orientation);
    // The heading construction: the desired y axis is horizontal-perpendicular to the reference's x.
    worst_heading = std::max(worst_heading, std::abs(R_sp.col(1).dot(Vector3d(std::cos(yaw), std::sin(yaw), 0))));
    if (to_seconds(loop.t) > 1.5) {
      // Tracking the acceleration: the allocated force B_r u, in the world, points along the
      // setpoint's z axis (the attitude the allocation implies), and tilts by atan(a / g).
      const Vector3d force_world = loop.x.g.R * Vector3d(B_rotors.bottomRows(3) * w2);
      worst_direction = std::max(worst_direction, std::acos(std::min(1.0, force_world.normalized().dot(R_sp.col(2)))));
      EXPECT_NEAR(std::acos(R_sp(2, 2)), std::atan(a / 9.81), 0.02);
      ++checked;
    }
  });
  EXPECT_GT(checked, 300);
  EXPECT_LT(worst_direction, 0.01);
  EXPECT_LT(worst_heading, 1e-12);
  EXPECT_GT(highest - lowest, 0.003) << "several operating points";
}

TEST(FeedbackLinearizationAttitude, RotorOutputIsTheSameWhetherTheSetpointIsConnectedOrNot) {
  std::vector<VectorXd> with, without;
  for (const bool connect : {true, false}) {
    Loop loop("use_reference_controls: false", connect);
    const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
    loop.x.g.p = Vector3d(0, 0, 1);
    loop.x.r = r0;
    loop.hover_arm = loop.model.hover_controls(loop.data, r0).tail(2);
    loop.reference.publish(accelerating_reference(loop, Vector3d(0, 0, 1), r0, 1.0, 2.0, 0.2));
    loop.run(
        1.0, [] {}, 600 * kMs, 1400 * kMs);  // through the hold and the failsafe too
    (connect ? with : without) = loop.commands;
  }
  ASSERT_EQ(with.size(), without.size());
  ASSERT_GT(with.size(), 200u);
  for (std::size_t k = 0; k < with.size(); ++k) EXPECT_EQ(with[k], without[k]) << k;
}

TEST(FeedbackLinearizationAttitude, HoldRepeatsAndFailsafeIsLevelAtTheHeading) {
  Loop loop("stale_hold_s: 0.2, failsafe_thrust_ratio: 0.9", true);
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
  const double yaw = -0.7;
  loop.x.g.p = Vector3d(0, 0, 1);
  loop.x.g.R = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  loop.x.r = r0;
  loop.hover_arm = loop.model.hover_controls(loop.data, r0).tail(2);
  loop.run(1.0, [] {});
  const msg::VehicleAttitudeSetpoint tracking = *loop.last_setpoint;
  const double weight = loop.model.total_mass() * 9.81;
  loop.run(
      1.5,
      [&] {
        const msg::VehicleAttitudeSetpoint& sp = *loop.last_setpoint;
        EXPECT_EQ(sp.stamp, loop.t);
        if (loop.t <= 1200 * kMs) {  // repeating the last command: the same setpoint
          EXPECT_EQ(sp.orientation, tracking.orientation);
          EXPECT_EQ(sp.thrust, tracking.thrust);
        }
      },
      1000 * kMs, 2000 * kMs);
  const msg::VehicleAttitudeSetpoint& sp = *loop.last_setpoint;
  EXPECT_LT((sp.orientation - Eigen::Vector4d(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2))).norm(), 1e-6);
  EXPECT_EQ(sp.body_rates, Vector3d::Zero());
  EXPECT_NEAR(sp.thrust_n, 0.9 * weight, 1e-6 * weight);
}

// Far off its attitude and spinning, the vehicle makes osprey's own attitude loop ask for torques
// the rotors cannot give: the prioritized allocation keeps the torques and its collective leaves
// the control law's. PX4 allocates itself, so the setpoint carries the law's thrust (in SITL the
// allocation's collective held a take-off at full thrust until it was 50 m up).
TEST(FeedbackLinearizationAttitude, ASaturatedAllocationDoesNotRaiseTheSetpointsThrust) {
  Loop loop("", true);
  auto& wrench = loop.node.reader<msg::Vector>("wrench", 1);
  loop.x.g.p = Vector3d(0, 0, 1);
  loop.x.g.R = Eigen::AngleAxisd(0.8, Vector3d::UnitX()).toRotationMatrix();
  loop.x.v.head<3>() = Vector3d(8.0, 0.0, 0.0);  // omega, body axes
  msg::MultibodyState s;
  s.stamp = 0;
  s.x = loop.flat();
  s.valid = true;
  loop.state.publish(s);
  loop.node.step(0);
  const auto sp = loop.setpoint->take();
  const auto w = wrench.take();
  ASSERT_TRUE(sp && w);
  const double law = w->data[5], allocated = w->data[11];
  ASSERT_GT(std::abs(allocated - law), 0.5) << "the allocation is not saturated: the case tests nothing";
  const mb::ThrustCurve curve = mb::ThrustCurve::collective(loop.model);
  EXPECT_NEAR(sp->thrust_n, std::clamp(law, 0.0, curve.max_thrust()), 1e-9);
  EXPECT_NEAR(sp->thrust, curve.command(sp->thrust_n), 1e-12);
}

}  // namespace
}  // namespace osprey::test
