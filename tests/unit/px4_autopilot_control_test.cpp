// The PX4 autopilot emulator's control core (plugins/px4_emulator/autopilot_control.hpp) in closed
// loop on the framework's rigid-body model (1 ms semi-implicit steps, the autopilot at 1 kHz), the
// plant's state converted to PX4's frames as the emulator will: hover at the curve's thrust holds
// altitude, attitude steps settle, the mixer reproduces the rotor model, all deterministic.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "../support/paths.hpp"
#include "autopilot_control.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/geometry/px4_frames.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"

namespace osprey::px4_emulator {
namespace {

namespace mb = osprey::multibody;
namespace px4 = osprey::geometry::px4;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kPi = 3.14159265358979323846;

mb::Model model(const std::string& name) {
  return mb::Model(mb::load_model(osprey::test::source_dir() / "configs/models" / (name + ".yaml")));
}

/// PX4's attitude quaternion for roll, pitch, yaw (ZYX, NED / FRD).
Eigen::Vector4d px4_attitude(double roll, double pitch, double yaw) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Vector3d::UnitX());
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

/// The autopilot on the plant; the state handed over in PX4's frames.
struct Flight {
  explicit Flight(const std::string& name)
      : plant(model(name)),
        data(plant.create_data()),
        x(plant.neutral_state()),
        autopilot(plant),
        u(VectorXd::Zero(plant.num_controls())) {
    x.g.p = Vector3d(0, 0, 1);
  }
  VehicleAttitude attitude() const {
    VehicleAttitude a;
    a.q = px4::ned_frd_quaternion_from_enu_flu(geometry::wxyz_from_rotation(x.g.R));
    a.rates = px4::frd_from_flu(x.v.head<3>());
    return a;
  }
  /// PX4's roll, pitch, yaw of the plant.
  Vector3d euler() const {
    const Matrix3d R = px4::ned_frd_from_enu_flu(x.g.R);
    return Vector3d(std::atan2(R(2, 1), R(2, 2)), -std::asin(std::clamp(R(2, 0), -1.0, 1.0)),
                    std::atan2(R(1, 0), R(0, 0)));
  }
  template <class F>
  void fly(double seconds, const AttitudeThrustSetpoint& sp, F&& each) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds * 1000)); ++k) {
      const AutopilotOutput& out = autopilot.step(attitude(), sp, 1e-3);
      u.head(plant.num_rotors()) = out.speeds_squared;
      plant.step(data, x, u, 1e-3, x);
      ASSERT_TRUE(x.v.allFinite());
      time += 1e-3;
      each();
    }
  }
  void fly(double seconds, const AttitudeThrustSetpoint& sp) {
    fly(seconds, sp, [] {});
  }
  mb::Model plant;
  mb::Data data;
  mb::State x;
  AutopilotControl autopilot;
  VectorXd u;
  double time = 0;
};

TEST(Px4AutopilotControl, HoverAtTheCurvesThrustHoldsAltitude) {
  Flight f("quadrotor");
  const double weight = f.plant.total_mass() * 9.81;
  AttitudeThrustSetpoint sp;
  sp.q = px4_attitude(0, 0, kPi / 2);  // level, facing East = osprey's identity
  sp.thrust = f.autopilot.thrust_curve().command(weight);
  // By hand: 0.3 u^2 + 0.7 u = W / (4 k_t max_speed^2).
  EXPECT_NEAR(sp.thrust, (-0.7 + std::sqrt(0.49 + 1.2 * weight / (4 * 1.4e-5 * 1070.0 * 1070.0))) / 0.6, 1e-12);
  double worst = 0;
  f.fly(5.0, sp, [&] { worst = std::max(worst, std::abs(f.x.g.p.z() - 1.0)); });
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(geometry::so3_angle(f.x.g.R), 1e-9);
  // The mixer gives every rotor the same speed: the rotor model's force is the weight.
  const VectorXd& w2 = f.u.head(4);
  EXPECT_NEAR(1.4e-5 * w2.sum(), weight, 1e-9 * weight);
  EXPECT_NEAR(w2.maxCoeff() - w2.minCoeff(), 0.0, 1e-6 * w2.maxCoeff());
}

TEST(Px4AutopilotControl, MixerReproducesTheRotorModel) {
  const mb::Model m = model("quadrotor_arm");
  AutopilotControl autopilot(m);
  VectorXd w2(4);
  for (const double u : {0.1, 0.3, 0.5, 0.8, 1.0}) {
    const mb::RotorAllocation::Result r = autopilot.mix(u, Vector3d::Zero(), w2);
    EXPECT_FALSE(r.saturated) << u;
    // Collective only: each rotor at max_speed^2 ((1 - f) u + f u^2), f = 0.3.
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(w2[i], 1070.0 * 1070.0 * (0.7 * u + 0.3 * u * u), 1e-6) << u;
  }
  // A torque in FRD comes out as the same physical torque of the rotors (FLU in the model).
  const Vector3d torque_frd(0.2, -0.1, 0.05);
  autopilot.mix(0.5, torque_frd, w2);
  VectorXd u = VectorXd::Zero(m.num_controls());
  u.head(4) = w2;
  const Eigen::Matrix<double, 6, 1> wrench = (m.control_matrix() * u).head<6>();
  EXPECT_LT((px4::frd_from_flu(wrench.head<3>()) - torque_frd).norm(), 1e-12);
  EXPECT_NEAR(wrench[5], autopilot.thrust_curve().force(0.5), 1e-9);
  // Saturation: a roll torque beyond reach is kept before the yaw.
  const mb::RotorAllocation::Result r = autopilot.mix(0.5, Vector3d(2.0, 0.0, 1.0), w2);
  EXPECT_TRUE(r.saturated);
  EXPECT_GT(r.roll_pitch_scale, r.yaw_scale);
  EXPECT_LE(w2.maxCoeff(), 1070.0 * 1070.0 * (1 + 1e-12));
  EXPECT_GE(w2.minCoeff(), 0.0);
}

TEST(Px4AutopilotControl, AttitudeLoopGivesPx4sRateSetpoints) {
  const mb::Model m = model("quadrotor");
  AutopilotControl autopilot(m);
  // A pure roll error: roll rate = MC_ROLL_P * 2 sin(angle / 2) (to first order the angle).
  const Vector3d r1 = autopilot.rate_setpoint(px4_attitude(0, 0, 0), px4_attitude(0.1, 0, 0), 0.0);
  EXPECT_NEAR(r1.x(), 6.5 * 2 * std::sin(0.05), 1e-12);
  EXPECT_NEAR(r1.y(), 0.0, 1e-12);
  EXPECT_NEAR(r1.z(), 0.0, 1e-12);
  // A pure yaw error: the weight scales it, the yaw gain is MC_YAW_P / MC_YAW_WEIGHT, so for a small
  // error the rate is about MC_YAW_P times it.
  const Vector3d r2 = autopilot.rate_setpoint(px4_attitude(0, 0, 0), px4_attitude(0, 0, 0.02), 0.0);
  EXPECT_NEAR(r2.z(), 2.8 * 0.02, 1e-5);
  // Large errors are clamped to the rate limits; the yaw-rate feed-forward adds about body z.
  const Vector3d r3 = autopilot.rate_setpoint(px4_attitude(0, 0, 0), px4_attitude(2.5, 0, 0), 0.0);
  EXPECT_DOUBLE_EQ(r3.x(), 220.0 * kPi / 180.0);
  const Vector3d r4 = autopilot.rate_setpoint(px4_attitude(0, 0, 0), px4_attitude(0, 0, 0), 0.3);
  EXPECT_NEAR(r4.z(), 0.3, 1e-15);
  EXPECT_THROW(AutopilotControl(m,
                                [] {
                                  AutopilotGains g;
                                  g.yaw_weight = 1.5;
                                  return g;
                                }()),
               std::invalid_argument);
}

TEST(Px4AutopilotControl, RollPitchAndYawStepsSettle) {
  Flight f("quadrotor");
  const double weight = f.plant.total_mass() * 9.81;
  AttitudeThrustSetpoint sp;
  sp.q = px4_attitude(0, 0, kPi / 2);
  sp.thrust = f.autopilot.thrust_curve().command(weight);
  f.fly(0.5, sp);
  // Roll step of 0.3 rad (right side down), thrust for the weight at that tilt.
  sp.q = px4_attitude(0.3, 0, kPi / 2);
  sp.thrust = f.autopilot.thrust_curve().command(weight / std::cos(0.3));
  double peak = 0, settled_at = -1;
  const double start = f.time;
  f.fly(2.0, sp, [&] {
    const double roll = f.euler().x();
    peak = std::max(peak, roll);
    if (std::abs(roll - 0.3) > 0.015)
      settled_at = -1;  // leaves the 5 % band: not settled yet
    else if (settled_at < 0)
      settled_at = f.time - start;
  });
  EXPECT_GT(settled_at, 0.0);
  EXPECT_LT(settled_at, 0.8) << "5 % settling time of the roll step";
  EXPECT_LT(peak, 0.3 * 1.15) << "overshoot";
  EXPECT_NEAR(f.euler().x(), 0.3, 2e-3);
  EXPECT_NEAR(f.euler().z(), kPi / 2, 2e-3) << "the heading held";
  // Pitch up 0.2 rad and yaw by 0.6 rad at once: the tilt first, then the yaw.
  sp.q = px4_attitude(0, 0.2, kPi / 2 + 0.6);
  sp.thrust = f.autopilot.thrust_curve().command(weight / std::cos(0.2));
  double pitch_early = 0, yaw_early = 0, pitch_at_half = 0, yaw_at_1_5 = 0;
  const double t0 = f.time;
  f.fly(3.0, sp, [&] {
    const long ms = std::lround((f.time - t0) * 1000);
    if (ms == 200) {
      pitch_early = f.euler().y() / 0.2;
      yaw_early = (f.euler().z() - kPi / 2) / 0.6;
    }
    if (ms == 500) pitch_at_half = f.euler().y();
    if (ms == 1500) yaw_at_1_5 = f.euler().z() - kPi / 2;
  });
  EXPECT_GT(pitch_early, 2 * yaw_early) << "tilt before yaw (MC_YAW_WEIGHT): " << pitch_early << " " << yaw_early;
  EXPECT_NEAR(pitch_at_half, 0.2, 0.02);
  // The yaw, with little torque authority (saturated for its first ~0.8 s), within 3 % at 1.5 s;
  // the rate integral's slow tail then takes the last per cent.
  EXPECT_NEAR(yaw_at_1_5, 0.6, 0.02);
  EXPECT_NEAR(f.euler().y(), 0.2, 2e-3);
  EXPECT_NEAR(f.euler().z(), kPi / 2 + 0.6, 0.01);
  EXPECT_NEAR(f.euler().x(), 0.0, 2e-3);
}

TEST(Px4AutopilotControl, IntegratorHoldsLevelWithTheArmOut) {
  // The arm held straight out moves the centre of mass forward: the rate integral finds the
  // torque; with the thrust for the weight the vehicle holds its altitude within centimetres.
  Flight f("quadrotor_arm");
  f.x.r = (VectorXd(2) << 1.6, 0.5).finished();
  const VectorXd hover = f.plant.hover_controls(f.data, f.x.r);
  const double weight = f.plant.total_mass() * 9.81;
  AttitudeThrustSetpoint sp;
  sp.q = px4_attitude(0, 0, kPi / 2);
  sp.thrust = f.autopilot.thrust_curve().command(weight);
  double worst_tilt = 0, tilt_at_3 = 0;
  f.fly(6.0, sp, [&] {
    f.u.tail(2) = hover.tail(2);  // the servos hold the arm
    worst_tilt = std::max(worst_tilt, geometry::so3_angle(f.x.g.R));
    if (std::lround(f.time * 1000) == 3000) tilt_at_3 = geometry::so3_angle(f.x.g.R);
  });
  // The integral takes up the arm's torque on the rate loop's slow PI pole (a time constant of a
  // few seconds, as PX4's rate I / P ratio gives): the tilt shrinks steadily to below 0.01 rad.
  EXPECT_LT(worst_tilt, 0.15);
  EXPECT_LT(geometry::so3_angle(f.x.g.R), 0.5 * tilt_at_3);
  EXPECT_LT(geometry::so3_angle(f.x.g.R), 0.01) << "level again";
  EXPECT_LT(f.x.v.head<3>().norm(), 1e-2);
}

TEST(Px4AutopilotControl, IsDeterministic) {
  std::vector<VectorXd> runs[2];
  for (auto& run : runs) {
    Flight f("quadrotor");
    AttitudeThrustSetpoint sp;
    sp.q = px4_attitude(0.2, -0.1, 1.0);
    sp.thrust = 0.45;
    f.fly(1.0, sp, [&] { run.push_back(f.u); });
  }
  ASSERT_EQ(runs[0].size(), 1000u);
  for (std::size_t k = 0; k < runs[0].size(); ++k) ASSERT_EQ(runs[0][k], runs[1][k]) << k;
}

}  // namespace
}  // namespace osprey::px4_emulator
