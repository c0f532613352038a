// PX4's thrust curve for a model (osprey/multibody/thrust_curve.hpp): the curve and its inverse,
// F_max from the model's rotors, the model YAML's thrust_curve.thr_mdl_fac, and the curve against
// the rotor model (k_t Omega^2 through the control matrix B) at several operating points.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "../support/paths.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/thrust_curve.hpp"

namespace osprey::multibody {
namespace {

std::filesystem::path shipped(const std::string& file) { return osprey::test::source_dir() / "configs/models" / file; }

TEST(ThrustCurve, CurveAndInverse) {
  for (const double f : {0.0, 0.3, 0.7, 1.0}) {
    const ThrustCurve curve(f, 50.0);
    EXPECT_EQ(curve.fraction(0.0), 0.0);
    EXPECT_EQ(curve.fraction(1.0), 1.0);
    EXPECT_DOUBLE_EQ(curve.fraction(0.5), 0.5 * (1 - f) + 0.25 * f);  // the PX4 formula, by hand
    EXPECT_EQ(curve.fraction(-0.2), 0.0);                             // clamped
    EXPECT_EQ(curve.fraction(1.3), 1.0);
    EXPECT_EQ(curve.command_from_fraction(0.0), 0.0);
    EXPECT_EQ(curve.command_from_fraction(1.0), 1.0);
    EXPECT_EQ(curve.command(-5.0), 0.0);
    EXPECT_EQ(curve.command(80.0), 1.0);
    for (int i = 1; i < 100; ++i) {
      const double u = i / 100.0;
      EXPECT_NEAR(curve.command_from_fraction(curve.fraction(u)), u, 1e-15) << f << " " << u;
      EXPECT_NEAR(curve.command(curve.force(u)), u, 1e-15);
      EXPECT_NEAR(curve.fraction(curve.command_from_fraction(u)), u, 1e-15);
    }
  }
  // f = 0 is linear, f = 1 quadratic: u = sqrt(F / F_max).
  EXPECT_DOUBLE_EQ(ThrustCurve(0.0, 10.0).command(2.5), 0.25);
  EXPECT_DOUBLE_EQ(ThrustCurve(1.0, 10.0).command(2.5), 0.5);
  // f = 0.3, r = 0.25: 0.3 u^2 + 0.7 u - 0.25 = 0 -> u = (-0.7 + sqrt(0.49 + 0.3)) / 0.6.
  EXPECT_NEAR(ThrustCurve(0.3, 1.0).command_from_fraction(0.25), (-0.7 + std::sqrt(0.79)) / 0.6, 1e-15);
  EXPECT_THROW(ThrustCurve(1.2, 10.0), std::invalid_argument);
  EXPECT_THROW(ThrustCurve(-0.1, 10.0), std::invalid_argument);
  EXPECT_THROW(ThrustCurve(std::nan(""), 10.0), std::invalid_argument);
  EXPECT_THROW(ThrustCurve(0.3, 0.0), std::invalid_argument);
  EXPECT_THROW(ThrustCurve(0.3, INFINITY), std::invalid_argument);
}

TEST(ThrustCurve, FromTheModelYaml) {
  const Model model(load_model(shipped("quadrotor_arm.yaml")));
  EXPECT_EQ(model.description().thrust_curve_factor, 0.3);
  const ThrustCurve curve = ThrustCurve::collective(model);
  EXPECT_EQ(curve.factor(), 0.3);
  EXPECT_NEAR(curve.max_thrust(), 4 * 1.4e-5 * 1070.0 * 1070.0, 1e-12);  // n k_t max_speed^2
  const Model hexa(load_model(shipped("hexarotor_arm.yaml")));
  const RotorDescription& r = hexa.description().rotors[0];
  EXPECT_NEAR(ThrustCurve::collective(hexa).max_thrust(), 6 * r.thrust_constant * r.max_speed * r.max_speed, 1e-9);
  // A description without the section: PX4's default, linear.
  RobotDescription d = load_model(shipped("quadrotor.yaml"));
  d.thrust_curve_factor = 0.0;
  EXPECT_EQ(ThrustCurve::collective(Model(d)).factor(), 0.0);
  // Out of range in a hand-made description: the model refuses it, naming the field.
  d.thrust_curve_factor = 1.5;
  try {
    Model bad(d);
    ADD_FAILURE() << "expected a ModelError";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("thrust_curve.thr_mdl_fac"), std::string::npos) << e.what();
  }
}

TEST(ThrustCurve, ReproducesTheRotorModel) {
  // Every rotor at throttle u turns at Omega^2 = max_speed^2 fraction(u) (the autopilot's motor
  // model); the rotors' force along the base z axis, B u (k_t Omega^2 per rotor), is force(u), and
  // the command for that force is u again.
  const Model model(load_model(shipped("quadrotor_arm.yaml")));
  const ThrustCurve curve = ThrustCurve::collective(model);
  const int nr = model.num_rotors();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.num_controls());
  for (const double throttle : {0.05, 0.2, 0.4142, 0.5, 0.75, 0.95, 1.0}) {
    u.head(nr) = model.control_upper_bound().head(nr) * curve.fraction(throttle);
    const double rotor_force = (model.control_matrix() * u)[5];
    double by_hand = 0.0;
    for (const RotorDescription& r : model.description().rotors)
      by_hand += r.thrust_constant * r.max_speed * r.max_speed * curve.fraction(throttle);
    EXPECT_NEAR(rotor_force, by_hand, 1e-12 * by_hand);
    EXPECT_NEAR(curve.force(throttle), rotor_force, 1e-12 * rotor_force) << throttle;
    EXPECT_NEAR(curve.command(rotor_force), throttle, 1e-14) << throttle;
  }
  // Hover of the model: the weight's command lies where the curve says, above the linear guess
  // F / F_max because the curve bends down (f > 0).
  const double weight = model.total_mass() * 9.81;
  const double hover = curve.command(weight);
  EXPECT_NEAR(curve.force(hover), weight, 1e-12 * weight);
  EXPECT_GT(hover, weight / curve.max_thrust());
}

}  // namespace
}  // namespace osprey::multibody
