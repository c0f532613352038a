// The joint_pid controller plugin with a simulated arm: two independent joints with the inertia,
// gravity load and damping of the quadrotor_arm's links (1 kHz physics, the controller at 250 Hz).
// Position mode: references forwarded (sampled, clamped) to a simulated servo PID. Torque mode:
// the PID here, integral action against gravity, feed-forward, torque limits, fallback to position
// commands when measurements stop. Parameter and reference validation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "node_harness.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/state.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

using Eigen::Vector2d;
using Eigen::VectorXd;

constexpr Time kMs = 1'000'000;
constexpr int kJoints = 2;
constexpr int kRotors = 4;
constexpr int kNx = 13 + 2 * kJoints;
constexpr int kNu = kRotors + kJoints;
// quadrotor_arm.yaml / .urdf: joint_1 in [1.309, 2.880], 2.5 N m; joint_2 in [-pi/2, pi], 1.5 N m.
const Vector2d kLower(1.309, -std::numbers::pi / 2), kUpper(2.880, std::numbers::pi), kTorqueLimit(2.5, 1.5);

std::string params(const std::string& extra = "") {
  return "{model: " + source_path("configs/models/quadrotor_arm.yaml").string() + (extra.empty() ? "" : ", " + extra) +
         "}";
}

/// Two decoupled joints: I r_ddot = tau - c r_dot - g sin(r).
struct Arm {
  Vector2d inertia{0.014, 0.003}, damping{0.01, 0.005}, gravity{0.49, 0.18};
  Vector2d r{1.6, 0.0}, r_dot{0.0, 0.0};
  Vector2d load(const Vector2d& q) const { return Vector2d(gravity[0] * std::sin(q[0]), gravity[1] * std::sin(q[1])); }
  /// The torque that makes (r, r_dot, r_ddot) a solution.
  Vector2d inverse(const Vector2d& q, const Vector2d& qd, const Vector2d& qdd) const {
    return inertia.cwiseProduct(qdd) + damping.cwiseProduct(qd) + load(q);
  }
  void step(const Vector2d& tau, double dt) {
    const Vector2d acceleration = (tau - damping.cwiseProduct(r_dot) - load(r)).cwiseQuotient(inertia);
    r_dot += dt * acceleration;  // semi-implicit Euler
    r += dt * r_dot;
  }
};

/// The servo of position mode: PD on the command plus its feed-forward, at the physics rate.
struct Servo {
  double kp = 20, kd = 0.5;
  Vector2d torque(const msg::JointCommand& c, const Arm& arm) const {
    const Vector2d e = c.position - arm.r;
    const Vector2d velocity = c.velocity.size() == kJoints ? Vector2d(c.velocity) : Vector2d::Zero();
    const Vector2d ff = c.torque.size() == kJoints ? Vector2d(c.torque) : Vector2d::Zero();
    return (ff + kp * e + kd * (velocity - arm.r_dot)).cwiseMax(-kTorqueLimit).cwiseMin(kTorqueLimit);
  }
};

/// A reference over stages t_k = start + k dt whose joint part is given by functions of t.
msg::ReferenceTrajectory joint_reference(Time start, double dt, int N, const std::function<Vector2d(double)>& r,
                                         const std::function<Vector2d(double)>& r_dot,
                                         const std::function<Vector2d(double)>& tau) {
  msg::ReferenceTrajectory ref;
  ref.start = start;
  ref.stamp = start;
  ref.dt = dt;
  ref.nx = kNx;
  ref.nu = kNu;
  ref.states.setZero((N + 1) * kNx);
  ref.controls.setZero(N * kNu);
  for (int k = 0; k <= N; ++k) {
    const double t = k * dt;
    ref.states[k * kNx + 3] = 1.0;
    ref.states.segment<kJoints>(k * kNx + 7) = r(t);
    ref.states.segment<kJoints>(k * kNx + 13 + kJoints) = r_dot(t);
    if (k < N) ref.controls.segment<kJoints>(k * kNu + kRotors) = tau(t);
  }
  return ref;
}

/// joint_pid in closed loop with the arm (and, in position mode, the servo).
struct Loop {
  explicit Loop(const std::string& extra)
      : node("joint_pid", params(extra)),
        joints(node.writer<msg::JointState>("joints", 4)),
        reference(node.writer<msg::ReferenceTrajectory>("reference", 4)),
        command(node.reader<msg::JointCommand>("command", 1)) {
    node.activate();
  }
  void run(double until, const std::function<void(Time, const msg::JointCommand&)>& each_step = {}) {
    for (const Time end = from_seconds(until); t < end; t += kMs) {
      if (t % (4 * kMs) == 0) {
        if (!measure || measure(t)) {
          msg::JointState m;
          m.stamp = t;
          m.position = arm.r;
          m.velocity = arm.r_dot;
          joints.publish(m);
        }
        node.step(t);
        if (auto c = command.take()) {
          last = *c;
          have_command = true;
          if (each_step) each_step(t, last);
        }
      }
      Vector2d tau = Vector2d::Zero();
      if (have_command) {
        if (last.mode == msg::JointControlMode::kTorque)
          tau = Vector2d(last.torque);
        else
          tau = servo.torque(last, arm);
      }
      arm.step(tau, 1e-3);
    }
  }
  NodeHarness node;
  OutputPort<msg::JointState>& joints;
  OutputPort<msg::ReferenceTrajectory>& reference;
  InputPort<msg::JointCommand>& command;
  Arm arm;
  Servo servo;
  msg::JointCommand last;
  bool have_command = false;
  Time t = 0;
  std::function<bool(Time)> measure;
};

TEST(JointPid, PositionModeForwardsTheSampledReferenceWithinTheLimits) {
  Loop loop("output: position");
  const Time start = 100 * kMs;
  const double dt = 0.05;
  const int N = 10;
  // Stage 10's joint_1 angle (3.0) is beyond its limit, stage 9's joint_2 torque (-2.0) too.
  auto r = [](double t) { return Vector2d(2.0 + 0.1 * t / 0.05, -0.5 + 0.2 * t / 0.05); };
  auto rd = [](double t) { return Vector2d(0.01 * t / 0.05, -0.02 * t / 0.05); };
  auto tau = [](double t) {
    return Vector2d(0.3 + 0.01 * t / 0.05, std::abs(t - 0.45) < 1e-9 ? -2.0 : -0.1 * t / 0.05);
  };
  loop.reference.publish(joint_reference(start, dt, N, r, rd, tau));
  std::vector<std::pair<Time, msg::JointCommand>> out;
  loop.run(1.5, [&](Time t, const msg::JointCommand& c) { out.emplace_back(t, c); });
  ASSERT_FALSE(out.empty());
  for (const auto& [t, c] : out) {
    ASSERT_EQ(c.mode, msg::JointControlMode::kPosition);
    ASSERT_EQ(c.position.size(), kJoints);
    ASSERT_EQ(c.velocity.size(), kJoints);
    ASSERT_EQ(c.torque.size(), kJoints);
    const double s = to_seconds(t - start) / dt;
    Vector2d r_expected, rd_expected, tau_expected;
    if (s <= 0) {  // before the start: stage 0
      r_expected = r(0);
      rd_expected = rd(0);
      tau_expected = tau(0);
    } else if (s >= N) {  // after the end: x_N at rest, u_N-1
      r_expected = r(N * dt);
      rd_expected.setZero();
      tau_expected = tau((N - 1) * dt);
    } else {
      const int k = static_cast<int>(std::floor(s + 1e-9));
      const double a = std::max(0.0, s - k);
      r_expected = (1 - a) * r(k * dt) + a * r((k + 1) * dt);
      rd_expected = (1 - a) * rd(k * dt) + a * rd((k + 1) * dt);
      tau_expected = tau(k * dt);
    }
    r_expected = r_expected.cwiseMax(kLower).cwiseMin(kUpper);
    tau_expected = tau_expected.cwiseMax(-kTorqueLimit).cwiseMin(kTorqueLimit);
    EXPECT_LT((Vector2d(c.position) - r_expected).norm(), 1e-12) << "at " << to_seconds(t);
    EXPECT_LT((Vector2d(c.velocity) - rd_expected).norm(), 1e-12) << "at " << to_seconds(t);
    EXPECT_LT((Vector2d(c.torque) - tau_expected).norm(), 1e-12) << "at " << to_seconds(t);
  }
  // The clamped values were hit: the last stage's angle and stage 9's torque.
  EXPECT_DOUBLE_EQ(out.back().second.position[0], kUpper[0]);
  EXPECT_DOUBLE_EQ(out.back().second.torque[1], -kTorqueLimit[1]);
}

TEST(JointPid, WithoutAReferenceHoldsTheFirstMeasurement) {
  for (const std::string output : {"position", "torque"}) {
    Loop loop("output: " + output);
    loop.arm.r = Vector2d(1.7, 0.4);
    std::vector<msg::JointCommand> out;
    loop.run(6.0, [&](Time, const msg::JointCommand& c) { out.push_back(c); });
    ASSERT_FALSE(out.empty());
    for (const auto& c : out) {
      EXPECT_EQ(Vector2d(c.position), Vector2d(1.7, 0.4)) << output;
      EXPECT_EQ(Vector2d(c.velocity), Vector2d::Zero()) << output;
    }
    // Held: the test servo (PD) droops by g sin(r) / kp = 0.024 rad, the PID here converges.
    EXPECT_LT((loop.arm.r - Vector2d(1.7, 0.4)).norm(), output == "position" ? 0.03 : 0.01) << output;
  }
}

TEST(JointPid, NothingIsCommandedBeforeAMeasurementOrAReference) {
  NodeHarness node("joint_pid", params());
  auto& command = node.reader<msg::JointCommand>("command");
  node.activate();
  for (Time t = 0; t < 100 * kMs; t += 4 * kMs) node.step(t);
  EXPECT_EQ(command.received(), 0u);
}

TEST(JointPid, TorqueModeIntegralActionRemovesTheGravityError) {
  Loop loop("output: torque, kp: [4, 2], ki: [4, 2], kd: [0.4, 0.1], integral_limit: [1.0, 0.5]");
  const Vector2d target(2.2, 0.8);
  loop.reference.publish(joint_reference(
      0, 0.02, 5, [&](double) { return target; }, [](double) { return Vector2d::Zero(); },
      [](double) { return Vector2d::Zero(); }));
  double worst_torque = 0;
  loop.run(8.0, [&](Time, const msg::JointCommand& c) {
    ASSERT_EQ(c.mode, msg::JointControlMode::kTorque);
    for (int j = 0; j < kJoints; ++j) worst_torque = std::max(worst_torque, std::abs(c.torque[j]) / kTorqueLimit[j]);
  });
  // Without feed-forward the proportional term alone would leave g sin(r) / kp (0.1 rad).
  EXPECT_LT((loop.arm.r - target).norm(), 2e-3);
  EXPECT_LT(loop.arm.r_dot.norm(), 1e-2);
  EXPECT_LE(worst_torque, 1.0);
  // The integral holds the gravity load.
  EXPECT_NEAR(loop.last.torque[0], loop.arm.load(target)[0], 0.02);
}

TEST(JointPid, TorqueModeTracksAMotionWithFeedForward) {
  auto r = [](double t) { return Vector2d(2.0 + 0.3 * std::sin(2 * t), 0.5 + 0.5 * std::sin(3 * t)); };
  auto rd = [](double t) { return Vector2d(0.6 * std::cos(2 * t), 1.5 * std::cos(3 * t)); };
  auto rdd = [](double t) { return Vector2d(-1.2 * std::sin(2 * t), -4.5 * std::sin(3 * t)); };
  double worst[2] = {0, 0};
  for (int with_ff = 0; with_ff < 2; ++with_ff) {
    Loop loop("output: torque");
    loop.arm.r = r(0);
    loop.arm.r_dot = rd(0);
    const Arm model;
    auto tau = [&](double t) { return with_ff ? model.inverse(r(t), rd(t), rdd(t)) : Vector2d::Zero(); };
    loop.reference.publish(joint_reference(0, 0.01, 600, r, rd, tau));
    loop.run(6.0, [&](Time t, const msg::JointCommand&) {
      if (to_seconds(t) > 1.0) worst[with_ff] = std::max(worst[with_ff], (loop.arm.r - r(to_seconds(t))).norm());
    });
  }
  EXPECT_LT(worst[1], 0.03) << "with the reference's joint torques as feed-forward";
  EXPECT_GT(worst[0], 4 * worst[1]) << "the PID alone lags";
}

TEST(JointPid, TorqueModeRespectsTheTorqueLimitsWithoutWindup) {
  // A far target saturates both joints for a long travel. The overshoot is the arm's (braking at
  // the torque limit); with the integral (and a bound far above the loads) it must not grow.
  double overshoot[2] = {0, 0};
  std::int64_t saturated = 0;
  for (int with_integral = 0; with_integral < 2; ++with_integral) {
    Loop loop(std::string("output: torque, kp: [20, 5], kd: [1, 0.1], integral_limit: [5, 5], ki: ") +
              (with_integral ? "[10, 5]" : "[0, 0]"));
    loop.arm.r = Vector2d(1.4, -1.2);
    const Vector2d target(2.6, 2.0);
    loop.reference.publish(joint_reference(
        0, 0.02, 5, [&](double) { return target; }, [](double) { return Vector2d::Zero(); },
        [](double) { return Vector2d::Zero(); }));
    loop.run(4.0, [&](Time, const msg::JointCommand& c) {
      for (int j = 0; j < kJoints; ++j) EXPECT_LE(std::abs(c.torque[j]), kTorqueLimit[j] + 1e-12);
      overshoot[with_integral] = std::max(overshoot[with_integral], (loop.arm.r - target).maxCoeff());
    });
    // Without the integral the gravity droop g sin(r) / kp remains (0.036 rad).
    EXPECT_LT((loop.arm.r - target).norm(), with_integral ? 5e-3 : 0.05) << "integral " << with_integral;
    loop.node.deactivate();
    saturated += loop.node.report_int("saturated_steps");
  }
  EXPECT_GT(saturated, 0);
  EXPECT_LT(overshoot[1], overshoot[0] + 0.05) << "no windup";
}

TEST(JointPid, TorqueModeFallsBackToPositionCommandsWhenMeasurementsStop) {
  Loop loop("output: torque, measurement_timeout_s: 0.05, kp: [4, 2], ki: [4, 2], kd: [0.4, 0.1]");
  const Vector2d target(1.8, 0.3);
  loop.reference.publish(joint_reference(
      0, 0.02, 5, [&](double) { return target; }, [](double) { return Vector2d::Zero(); },
      [](double) { return Vector2d::Zero(); }));
  loop.measure = [](Time t) { return t < 1000 * kMs || t >= 2000 * kMs; };
  loop.run(3.0, [&](Time t, const msg::JointCommand& c) {
    const double s = to_seconds(t);
    // Last measurement at 0.996 s: stale after 1.046 s until measurements return at 2 s.
    if (s < 1.04 || s >= 2.0) {
      EXPECT_EQ(c.mode, msg::JointControlMode::kTorque) << s;
    } else if (s > 1.05) {
      EXPECT_EQ(c.mode, msg::JointControlMode::kPosition) << s;
      EXPECT_EQ(Vector2d(c.position), target) << s;
    }
  });
  EXPECT_LT((loop.arm.r - target).norm(), 0.03);
  loop.node.deactivate();
  EXPECT_EQ(loop.node.report_int("fallback_steps"), 238);  // 1.048 .. 1.996 s
  ASSERT_FALSE(loop.node.warnings().empty());
}

TEST(JointPid, IgnoresAReferenceForAnotherModel) {
  Loop loop("output: position");
  loop.arm.r = Vector2d(1.7, 0.4);
  msg::ReferenceTrajectory wrong = joint_reference(
      0, 0.02, 5, [](double) { return Vector2d(2.5, 1.0); }, [](double) { return Vector2d::Zero(); },
      [](double) { return Vector2d::Zero(); });
  wrong.nu = kNu + 1;  // a hexarotor's controls
  wrong.controls.setZero(5 * wrong.nu);
  loop.reference.publish(wrong);
  loop.run(0.5);
  EXPECT_EQ(Vector2d(loop.last.position), Vector2d(1.7, 0.4));
  loop.node.deactivate();
  EXPECT_EQ(loop.node.report_int("references_rejected"), 1);
  ASSERT_FALSE(loop.node.warnings().empty());
  EXPECT_NE(loop.node.warnings().front().find("nu"), std::string::npos);
}

TEST(JointPid, RejectsBadParametersNamingTheField) {
  EXPECT_NE(configure_error("joint_pid", params("kp: [1, 2, 3]")).find("'kp'"), std::string::npos);
  EXPECT_NE(configure_error("joint_pid", params("integral_limit: [1, 2, 3]")).find("integral_limit"),
            std::string::npos);
  EXPECT_NE(configure_error("joint_pid", params("kd: [-1]")).find("kd"), std::string::npos);
  EXPECT_NE(configure_error("joint_pid", params("output: velocity")).find("output"), std::string::npos);
  EXPECT_NE(configure_error("joint_pid", params("measurement_timeout_s: 0")).find("measurement_timeout_s"),
            std::string::npos);
  const std::string no_joints =
      configure_error("joint_pid", "{model: " + source_path("configs/models/quadrotor.yaml").string() + "}");
  EXPECT_NE(no_joints.find("model"), std::string::npos) << no_joints;
  EXPECT_NE(no_joints.find("no joints"), std::string::npos) << no_joints;
  EXPECT_EQ(configure_error("joint_pid", params("kp: [1, 2]")), "");
  // Gains from the model for any joint count (the hexarotor's three joints).
  EXPECT_EQ(configure_error("joint_pid", "{model: " + source_path("configs/models/hexarotor_arm.yaml").string() +
                                             ", output: torque}"),
            "");
  EXPECT_EQ(configure_error("joint_pid", params("output: torque")), "");
}

}  // namespace
}  // namespace osprey::test
