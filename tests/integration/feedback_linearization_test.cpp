// The feedback_linearization controller plugin in closed loop with a rigid-body simulation of the
// vehicle + arm (the framework's multibody model, semi-implicit steps of 1 ms; the controller at
// 250 Hz, commands held between its steps). Hover, position steps, tracking of a moving reference
// (with and without the reference's rotor feed-forward), hold without reference, invalid-state
// behaviour, exact allocation (4 and 6 rotors), saturation priorities, parameter validation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "node_harness.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/multibody/flat_state.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace mb = osprey::multibody;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr Time kMs = 1'000'000;
constexpr Time kControlPeriod = 4 * kMs;  // 250 Hz

std::string model_path(const std::string& name) { return source_path("configs/models/" + name + ".yaml").string(); }

Matrix3d rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3d::UnitX()))
      .toRotationMatrix();
}
double tilt(const Matrix3d& R) { return std::acos(std::clamp(R(2, 2), -1.0, 1.0)); }
double yaw_of(const Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

/// The plant: the multibody model stepped at 1 ms with controls held in between.
struct Plant {
  explicit Plant(const std::string& name)
      : model(mb::load_model(model_path(name))), data(model.create_data()), x(model.neutral_state()) {}
  mb::Model model;
  mb::Data data;
  mb::State x;

  int n() const { return model.num_joints(); }
  int nr() const { return model.num_rotors(); }
  int nx() const { return mb::flat_state_size(n()); }
  int nu() const { return model.num_controls(); }
  VectorXd flat() const {
    VectorXd f(nx());
    mb::flat_from_state(x, f);
    return f;
  }
  void step(const VectorXd& u, double dt) { model.step(data, x, u, dt, x); }
  VectorXd hover(const VectorXd& r) { return model.hover_controls(data, r); }
};

/// A flat state at rest.
VectorXd rest_state(int n, const Vector3d& p, const Matrix3d& R, const VectorXd& r) {
  VectorXd x = VectorXd::Zero(mb::flat_state_size(n));
  x.head<3>() = p;
  x.segment<4>(3) = geometry::wxyz_from_rotation(R);
  x.segment(7, n) = r;
  return x;
}

/// A reference of N stages, all of them `x`, with controls `u`.
msg::ReferenceTrajectory hold_reference(const VectorXd& x, const VectorXd& u, Time start, int N = 2, double dt = 0.02) {
  msg::ReferenceTrajectory ref;
  ref.start = start;
  ref.stamp = start;
  ref.dt = dt;
  ref.nx = x.size();
  ref.nu = u.size();
  ref.states = x.replicate(N + 1, 1);
  ref.controls = u.replicate(N, 1);
  return ref;
}

/// The controller in closed loop with the plant. The arm is driven by the test at the physics
/// rate (as a servo would), its torques chosen by `joint_torques`.
struct ClosedLoop {
  ClosedLoop(const std::string& model, const std::string& params = "")
      : plant(model),
        node("feedback_linearization", "{model: " + model_path(model) + (params.empty() ? "" : ", " + params) + "}"),
        state(node.writer<msg::MultibodyState>("state", 1)),
        reference(node.writer<msg::ReferenceTrajectory>("reference", 4)),
        rotors(node.reader<msg::RotorCommand>("rotors", 1)),
        wrench(node.reader<msg::Vector>("wrench", 1)),
        u(VectorXd::Zero(plant.nu())) {
    node.activate();
  }

  /// Runs [t, until): at each controller instant publishes the true state (unless `publish_state`
  /// says no), steps the controller and applies its command; every millisecond applies the joint
  /// torques and calls `each_ms` (with the controls about to be applied) before the physics step.
  void run(double until, const std::function<void(Time)>& each_step = {},
           const std::function<void(Time)>& each_ms = {}) {
    const Time end = from_seconds(until);
    for (; t < end; t += kMs) {
      if (t % kControlPeriod == 0) {
        if (!publish_state || publish_state(t)) {
          msg::MultibodyState s;
          s.stamp = t;
          s.x = plant.flat();
          s.valid = !state_invalid || !state_invalid(t);
          state.publish(s);
        }
        node.step(t);
        if (auto cmd = rotors.take()) {
          ASSERT_EQ(cmd->speeds_squared.size(), plant.nr());
          u.head(plant.nr()) = cmd->speeds_squared;
          last_command = cmd->speeds_squared;
          ++commands;
        }
        if (auto w = wrench.take())
          last_wrench = Eigen::Map<const VectorXd>(w->data.data(), static_cast<Eigen::Index>(w->data.size()));
        if (each_step) each_step(t);
      }
      if (joint_torques) u.tail(plant.n()) = joint_torques(t, plant.x);
      if (each_ms) each_ms(t);
      plant.step(u, 1e-3);
      ASSERT_TRUE(plant.x.v.allFinite()) << "diverged at " << to_seconds(t);
    }
  }

  Plant plant;
  NodeHarness node;
  OutputPort<msg::MultibodyState>& state;
  OutputPort<msg::ReferenceTrajectory>& reference;
  InputPort<msg::RotorCommand>& rotors;
  InputPort<msg::Vector>& wrench;
  VectorXd u, last_command, last_wrench;
  int commands = 0;
  Time t = 0;
  std::function<VectorXd(Time, const mb::State&)> joint_torques;
  std::function<bool(Time)> publish_state, state_invalid;
};

/// Joint-space PD of the test's arm "servo" (1 kHz): gains from each joint's effective inertia
/// with the base floating (the Schur complement of the base block of M(r)), natural frequency
/// 20 rad/s, critically damped. The diagonal of M would overestimate it tenfold for link 2.
VectorXd arm_feedback(Plant& plant, const mb::State& x, const VectorXd& r_ref, const VectorXd& r_dot_ref) {
  const int n = plant.n();
  plant.model.compute_mass_matrix(plant.data, x.r);
  const Eigen::MatrixXd& M = plant.data.mass_matrix();
  const Eigen::MatrixXd effective =
      M.bottomRightCorner(n, n) - M.bottomLeftCorner(n, 6) * M.topLeftCorner(6, 6).ldlt().solve(M.topRightCorner(6, n));
  const VectorXd inertia = effective.diagonal();
  const double w = 20.0;
  return (w * w * inertia.array() * (r_ref - x.r).array() + 2 * w * inertia.array() * (r_dot_ref - x.v.tail(n)).array())
      .matrix();
}
/// Joint torques: holding torques of the level hover at r plus the PD towards r_ref at rest.
std::function<VectorXd(Time, const mb::State&)> arm_pd(Plant& plant, std::function<VectorXd(Time)> r_ref) {
  return [&plant, r_ref](Time t, const mb::State& x) {
    const int n = plant.n();
    const VectorXd hold = plant.hover(x.r).tail(n);
    return VectorXd(hold + arm_feedback(plant, x, r_ref(t), VectorXd::Zero(n)));
  };
}

TEST(FeedbackLinearization, DefaultRateIsAtLeast250Hz) {
  PluginLoader loader({built_plugins()});
  EXPECT_GE(loader.load("feedback_linearization").descriptor->default_rate_hz, 250.0);
}

TEST(FeedbackLinearization, HoldsAHoverReference) {
  ClosedLoop loop("quadrotor_arm");
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();  // arm forward: its weight pitches the vehicle
  const Vector3d p0(0.2, -0.1, 1.0);
  loop.plant.x.g.p = p0;
  loop.plant.x.r = r0;
  const VectorXd hover = loop.plant.hover(r0);
  loop.reference.publish(hold_reference(rest_state(2, p0, Matrix3d::Identity(), r0), hover, 0));
  loop.joint_torques = [&](Time, const mb::State&) { return VectorXd(hover.tail(2)); };
  double worst_position = 0, worst_tilt = 0;
  loop.run(5.0, [&](Time) {
    worst_position = std::max(worst_position, (loop.plant.x.g.p - p0).norm());
    worst_tilt = std::max(worst_tilt, tilt(loop.plant.x.g.R));
  });
  // The feed-forward is the exact hover (thrust and the arm's gravity torque): nothing moves.
  EXPECT_LT(worst_position, 1e-6);
  EXPECT_LT(worst_tilt, 1e-6);
  EXPECT_LT((loop.last_command - hover.head(4)).norm(), 1e-6 * hover.head(4).norm());
}

TEST(FeedbackLinearization, RecoversAHoverFromAPerturbation) {
  ClosedLoop loop("quadrotor_arm");
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
  const Vector3d p0(0.0, 0.0, 1.0);
  const VectorXd hover = loop.plant.hover(r0);
  loop.plant.x.g.p = p0 + Vector3d(0.05, -0.05, 0.03);
  loop.plant.x.g.R = rotation(0.15, -0.1, 0.2);
  loop.plant.x.r = r0;
  loop.plant.x.v.head<3>() = Vector3d(0.3, -0.2, 0.1);
  loop.reference.publish(hold_reference(rest_state(2, p0, Matrix3d::Identity(), r0), hover, 0));
  loop.joint_torques = arm_pd(loop.plant, [&](Time) { return r0; });
  loop.run(4.0);
  EXPECT_LT((loop.plant.x.g.p - p0).norm(), 2e-3);
  EXPECT_LT(tilt(loop.plant.x.g.R), 2e-3);
  EXPECT_LT(std::abs(yaw_of(loop.plant.x.g.R)), 2e-3);
}

TEST(FeedbackLinearization, PositionStepConvergesWithoutOvershoot) {
  ClosedLoop loop("quadrotor_arm");
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
  loop.plant.x.g.p = Vector3d(0, 0, 1);
  loop.plant.x.r = r0;
  const Vector3d target(1.0, 0.5, 1.5);
  const VectorXd hover = loop.plant.hover(r0);
  loop.reference.publish(hold_reference(rest_state(2, target, Matrix3d::Identity(), r0), hover, 0));
  loop.joint_torques = arm_pd(loop.plant, [&](Time) { return r0; });
  double overshoot = 0, worst_tilt = 0;
  const Vector3d direction = (target - Vector3d(0, 0, 1)).normalized();
  loop.run(6.0, [&](Time) {
    overshoot = std::max(overshoot, (loop.plant.x.g.p - target).dot(direction));
    worst_tilt = std::max(worst_tilt, tilt(loop.plant.x.g.R));
  });
  EXPECT_LT((loop.plant.x.g.p - target).norm(), 5e-3);
  EXPECT_LT(overshoot, 0.02);         // 1.2 m step: < 2 % overshoot
  EXPECT_LT(worst_tilt, 0.7 + 0.05);  // max_tilt_rad (default 0.7) respected, up to the attitude lag
  EXPECT_LT(loop.plant.x.v.norm(), 0.01);
}

/// A reference with consistent kinematics but no consistent controls: a circle at level attitude
/// with the arm swinging (stages 20 ms apart over `duration`).
msg::ReferenceTrajectory circle_reference(const Plant& plant, double duration) {
  const int n = plant.n(), nx = plant.nx(), nu = plant.nu();
  const double dt = 0.02;
  const int N = static_cast<int>(duration / dt);
  msg::ReferenceTrajectory ref;
  ref.dt = dt;
  ref.nx = nx;
  ref.nu = nu;
  ref.states.setZero((N + 1) * nx);
  ref.controls.setZero(N * nu);
  for (int k = 0; k <= N; ++k) {
    const double t = k * dt, w = 0.6;
    // x = (p, q, r[2], omega, nu, r_dot[2]); level attitude, so nu = p_dot.
    double* x = ref.states.data() + k * nx;
    x[0] = std::cos(w * t);
    x[1] = std::sin(w * t);
    x[2] = 1.0 + 0.2 * std::sin(0.5 * t);
    x[3] = 1.0;
    x[7] = 1.8 + 0.3 * std::sin(1.2 * t);
    x[8] = 0.5 + 0.4 * std::sin(0.9 * t);
    x[10 + n] = -w * std::sin(w * t);
    x[11 + n] = w * std::cos(w * t);
    x[12 + n] = 0.1 * std::cos(0.5 * t);
    x[13 + n] = 0.36 * std::cos(1.2 * t);
    x[14 + n] = 0.36 * std::cos(0.9 * t);
  }
  return ref;
}

TEST(FeedbackLinearization, TracksAMovingReference) {
  // Run 1: a kinematic circle without consistent controls, feed-forward by inverse dynamics of the
  // reference (arm accelerations included). Its closed-loop flight, sampled every millisecond with
  // the controls applied in that millisecond, then is an exactly feasible reference with rotor
  // feed-forward for the runs 2.
  ClosedLoop first("quadrotor_arm", "use_reference_controls: false");
  const double duration = 8.0;
  const msg::ReferenceTrajectory circle = circle_reference(first.plant, duration);
  const int n = 2, nx = first.plant.nx(), nu = first.plant.nu();
  mb::state_from_flat(circle.states.head(nx), first.plant.x);
  first.reference.publish(circle);
  auto circle_r = [&](Time t) {
    const double s = to_seconds(t);
    return VectorXd((VectorXd(2) << 1.8 + 0.3 * std::sin(1.2 * s), 0.5 + 0.4 * std::sin(0.9 * s)).finished());
  };
  first.joint_torques = arm_pd(first.plant, circle_r);
  std::vector<VectorXd> states, controls;  // every millisecond
  double worst_circle = 0;
  first.run(
      duration,
      [&](Time t) {
        const double s = to_seconds(t);
        const Vector3d p_ref(std::cos(0.6 * s), std::sin(0.6 * s), 1.0 + 0.2 * std::sin(0.5 * s));
        if (s > 1.0) worst_circle = std::max(worst_circle, (first.plant.x.g.p - p_ref).norm());
      },
      [&](Time) {
        states.push_back(first.plant.flat());
        controls.push_back(first.u);
      });
  EXPECT_LT(worst_circle, 0.02) << "tracking the kinematic circle";

  msg::ReferenceTrajectory recorded;
  recorded.dt = 1e-3;
  recorded.nx = nx;
  recorded.nu = nu;
  const int N = static_cast<int>(controls.size());
  recorded.states.resize((N + 1) * nx);
  recorded.controls.resize(N * nu);
  for (int k = 0; k < N; ++k) {
    recorded.states.segment(k * nx, nx) = states[static_cast<std::size_t>(k)];
    recorded.controls.segment(k * nu, nu) = controls[static_cast<std::size_t>(k)];
  }
  recorded.states.tail(nx) = first.plant.flat();
  auto stage = [&](Time t) { return std::min<std::size_t>(static_cast<std::size_t>(t / kMs), controls.size() - 1); };

  // Run 2a: from the reference's initial state, with its rotor feed-forward and joint torques, the
  // controller reproduces the recorded flight (zero error, zero feedback).
  {
    ClosedLoop exact("quadrotor_arm");
    mb::state_from_flat(states.front(), exact.plant.x);
    exact.reference.publish(recorded);
    exact.joint_torques = [&](Time t, const mb::State&) { return VectorXd(controls[stage(t)].tail(n)); };
    double worst = 0;
    exact.run(duration, [&](Time t) {
      worst = std::max(worst, (exact.plant.flat().head<3>() - states[stage(t)].head<3>()).norm());
    });
    EXPECT_LT(worst, 1e-6) << "replaying the feasible reference";
  }
  // Run 2b: from 0.36 m and 0.3 rad of yaw away: converges onto the moving reference.
  {
    ClosedLoop offset("quadrotor_arm");
    mb::state_from_flat(states.front(), offset.plant.x);
    offset.plant.x.g.p += Vector3d(0.3, -0.2, 0.1);
    offset.plant.x.g.R = rotation(0, 0, 0.3) * offset.plant.x.g.R;
    offset.reference.publish(recorded);
    offset.joint_torques = [&](Time t, const mb::State& x) {
      const VectorXd& ref = states[stage(t)];
      return VectorXd(controls[stage(t)].tail(n) + arm_feedback(offset.plant, x, ref.segment(7, n), ref.tail(n)));
    };
    double worst_late = 0;
    offset.run(duration, [&](Time t) {
      if (to_seconds(t) > 4.0)
        worst_late = std::max(worst_late, (offset.plant.x.g.p - states[stage(t)].head<3>()).norm());
    });
    EXPECT_LT(worst_late, 5e-3) << "after converging onto the moving reference";
    const Matrix3d R_ref =
        geometry::rotation_from_wxyz(states.back()[3], states.back()[4], states.back()[5], states.back()[6]);
    EXPECT_LT(geometry::so3_log(R_ref.transpose() * offset.plant.x.g.R).norm(), 5e-3);
  }
}

TEST(FeedbackLinearization, WithoutAReferenceHoldsTheFirstPositionLevelWithItsHeading) {
  ClosedLoop loop("quadrotor_arm");
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
  const Vector3d p0(0.5, -0.3, 1.2);
  loop.plant.x.g.p = p0;
  loop.plant.x.g.R = rotation(0.1, 0.0, 0.5);
  loop.plant.x.r = r0;
  loop.plant.x.v.segment<3>(3) = Vector3d(0.3, 0.0, 0.0);
  loop.joint_torques = arm_pd(loop.plant, [&](Time) { return r0; });
  loop.run(5.0);
  EXPECT_LT((loop.plant.x.g.p - p0).norm(), 5e-3);
  EXPECT_LT(tilt(loop.plant.x.g.R), 2e-3);
  EXPECT_NEAR(yaw_of(loop.plant.x.g.R), 0.5, 2e-3);
}

TEST(FeedbackLinearization, InvalidStateRepeatsTheLastCommandThenFailsafeThenResumes) {
  ClosedLoop loop("quadrotor_arm", "stale_hold_s: 0.2, failsafe_thrust_ratio: 0.9");
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
  const Vector3d p0(0, 0, 1);
  loop.plant.x.g.p = p0;
  loop.plant.x.r = r0;
  const VectorXd hover = loop.plant.hover(r0);
  loop.reference.publish(hold_reference(rest_state(2, p0, Matrix3d::Identity(), r0), hover, 0));
  loop.joint_torques = [&](Time, const mb::State&) { return VectorXd(hover.tail(2)); };
  loop.state_invalid = [](Time t) { return t >= 1000 * kMs && t < 1500 * kMs; };
  loop.run(1.0);
  const VectorXd before = loop.last_command;
  const double k_t = loop.plant.model.description().rotors[0].thrust_constant;
  const double weight = loop.plant.model.total_mass() * 9.81;
  std::vector<double> thrust_at;
  loop.run(1.5, [&](Time t) {
    if (t <= 1200 * kMs) {
      EXPECT_EQ(loop.last_command, before) << "holding at " << to_seconds(t);
    }
    thrust_at.push_back(k_t * loop.last_command.sum());
  });
  // Failsafe: the level-hover wrench scaled by 0.9 (a slow descent without attitude feedback).
  EXPECT_NEAR(thrust_at.back(), 0.9 * weight, 1e-6 * weight);
  loop.run(2.5);
  EXPECT_LT((loop.plant.x.g.p - p0).norm(), 0.05) << "control resumed";
  loop.node.deactivate();
  EXPECT_EQ(loop.node.report_int("stale_steps"), 125);    // 0.5 s at 250 Hz
  EXPECT_EQ(loop.node.report_int("failsafe_steps"), 74);  // after the first 0.2 s (51 steps)
}

TEST(FeedbackLinearization, AStateOlderThanTheTimeoutCountsAsInvalid) {
  ClosedLoop loop("quadrotor_arm", "state_timeout_s: 0.05");
  const VectorXd r0 = (VectorXd(2) << 1.6, 0.5).finished();
  loop.plant.x.g.p = Vector3d(0, 0, 1);
  loop.plant.x.r = r0;
  loop.joint_torques = arm_pd(loop.plant, [&](Time) { return r0; });
  loop.publish_state = [](Time t) { return t < 500 * kMs; };
  loop.run(0.6);
  loop.node.deactivate();
  // The last state is stamped 496 ms: from 548 ms on it is too old (13 steps up to 596 ms).
  EXPECT_EQ(loop.node.report_int("stale_steps"), 13);
}

TEST(FeedbackLinearization, AllocationReproducesTheCommandedWrenchExactly) {
  for (const std::string model : {"quadrotor_arm", "hexarotor_arm"}) {
    ClosedLoop loop(model);
    const int n = loop.plant.n(), nr = loop.plant.nr();
    const VectorXd r0 = loop.plant.x.r;
    const VectorXd hover = loop.plant.hover(r0);
    // Small enough that no rotor saturates (yaw authority, through k_m, is small).
    loop.plant.x.g.p = Vector3d(0.05, -0.05, 1.03);
    loop.plant.x.g.R = rotation(0.02, -0.02, 0.01);
    loop.plant.x.v.head<3>() = Vector3d(0.05, -0.03, 0.01);
    loop.reference.publish(hold_reference(rest_state(n, Vector3d(0, 0, 1), Matrix3d::Identity(), r0), hover, 0));
    loop.joint_torques = arm_pd(loop.plant, [&](Time) { return r0; });
    const Eigen::MatrixXd B = loop.plant.model.control_matrix().topLeftCorner(6, nr);
    const VectorXd lo = loop.plant.model.control_lower_bound().head(nr),
                   hi = loop.plant.model.control_upper_bound().head(nr);
    int checked = 0;
    loop.run(1.0, [&](Time) {
      ASSERT_EQ(loop.last_wrench.size(), 12);
      const VectorXd commanded = loop.last_wrench.head(6), achieved = loop.last_wrench.tail(6);
      // The wrench port's allocated half is B_r u of the published command.
      EXPECT_LT((achieved - B * loop.last_command).norm(), 1e-9 * achieved.norm());
      ASSERT_TRUE((loop.last_command.array() >= lo.array()).all() && (loop.last_command.array() <= hi.array()).all());
      const double scale = commanded.norm();
      // Thrust along z and the three torques are reproduced; no lateral force is commanded.
      EXPECT_NEAR(achieved[5], commanded[5], 1e-9 * scale);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(achieved[i], commanded[i], 1e-9 * scale) << model << " torque " << i;
      EXPECT_NEAR(achieved[3], 0.0, 1e-9 * scale);
      EXPECT_NEAR(achieved[4], 0.0, 1e-9 * scale);
      ++checked;
    });
    EXPECT_EQ(checked, 250);
    loop.node.deactivate();
    EXPECT_EQ(loop.node.report_int("saturated_steps"), 0) << model;
  }
}

TEST(FeedbackLinearization, SaturationKeepsThrustAndRollPitchBeforeYaw) {
  // A 2 rad yaw error with a stiff yaw gain asks for far more yaw torque than the rotors' drag can
  // give; a roll error asks for some roll torque at the same time. The bare quadrotor: its
  // inertia is diagonal, so the yaw demand does not leak into roll and pitch.
  ClosedLoop loop("quadrotor", "kp_attitude: [150, 150, 5000], kd_rate: [24, 24, 50]");
  const VectorXd hover = loop.plant.hover(VectorXd());
  loop.plant.x.g.p = Vector3d(0, 0, 1);
  loop.plant.x.g.R = rotation(0.1, 0, 2.0);
  loop.reference.publish(hold_reference(rest_state(0, Vector3d(0, 0, 1), Matrix3d::Identity(), VectorXd()), hover, 0));
  loop.run(0.004);  // one controller step
  ASSERT_EQ(loop.last_wrench.size(), 12);
  const VectorXd commanded = loop.last_wrench.head(6), achieved = loop.last_wrench.tail(6);
  EXPECT_NEAR(achieved[5], commanded[5], 1e-9 * commanded[5]);
  EXPECT_NEAR(achieved[0], commanded[0], 1e-9 * commanded.norm());
  EXPECT_NEAR(achieved[1], commanded[1], 1e-9 * commanded.norm());
  EXPECT_GT(std::abs(commanded[2]), 2 * std::abs(achieved[2])) << "yaw is what gives way";
  EXPECT_GT(commanded[2] * achieved[2], 0.0) << "yaw keeps its sign";
  const double max_u = 1070.0 * 1070.0;
  for (Eigen::Index i = 0; i < 4; ++i) {
    EXPECT_GE(loop.last_command[i], 0.0);
    EXPECT_LE(loop.last_command[i], max_u);
  }
  // At least one rotor is at a bound: yaw got all that was left.
  EXPECT_TRUE((loop.last_command.array() <= 1e-6).any() || (loop.last_command.array() >= max_u - 1e-6).any());
  loop.node.deactivate();
  EXPECT_EQ(loop.node.report_int("saturated_steps"), 1);
}

TEST(FeedbackLinearization, IgnoresAReferenceForAnotherModel) {
  ClosedLoop loop("quadrotor_arm");
  const VectorXd r0 = loop.plant.x.r;
  loop.plant.x.g.p = Vector3d(0, 0, 1);
  loop.joint_torques = arm_pd(loop.plant, [&](Time) { return r0; });
  // A bare quadrotor's reference (nx 13, nu 4): rejected, the controller keeps holding.
  loop.reference.publish(
      hold_reference(rest_state(0, Vector3d(2, 0, 1), Matrix3d::Identity(), VectorXd()), VectorXd::Zero(4), 0));
  loop.run(2.0);
  EXPECT_LT((loop.plant.x.g.p - Vector3d(0, 0, 1)).norm(), 1e-3);
  loop.node.deactivate();
  EXPECT_EQ(loop.node.report_int("references_rejected"), 1);
  ASSERT_FALSE(loop.node.warnings().empty());
  EXPECT_NE(loop.node.warnings().front().find("nx"), std::string::npos);
}

TEST(FeedbackLinearization, RejectsBadParametersNamingTheField) {
  const std::string model = "model: " + model_path("quadrotor_arm");
  EXPECT_NE(configure_error("feedback_linearization", "{" + model + ", kp_position: [1, 2]}").find("kp_position"),
            std::string::npos);
  EXPECT_NE(configure_error("feedback_linearization", "{" + model + ", kd_rate: [1, -2, 3]}").find("kd_rate"),
            std::string::npos);
  EXPECT_NE(configure_error("feedback_linearization", "{" + model + ", max_tilt_rad: 2}").find("max_tilt_rad"),
            std::string::npos);
  EXPECT_NE(configure_error("feedback_linearization", "{" + model + ", failsafe_thrust_ratio: -1}")
                .find("failsafe_thrust_ratio"),
            std::string::npos);
  EXPECT_NE(configure_error("feedback_linearization", "{model: /nonexistent.yaml}").find("model"), std::string::npos);
  EXPECT_EQ(configure_error("feedback_linearization", "{" + model + "}"), "");
  EXPECT_EQ(configure_error("feedback_linearization", "{model: " + model_path("quadrotor") + "}"), "");
}

}  // namespace
}  // namespace osprey::test
