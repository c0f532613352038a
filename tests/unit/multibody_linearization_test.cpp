// The exact linearization of the discrete step (paper (15)) against central finite differences
// with the overloaded operators (paper §III-D), on random states of every model.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "../support/paths.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"

namespace osprey::multibody {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

using osprey::test::source_dir;

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

State random_state(const Model& model, std::mt19937& rng) {
  State x = model.neutral_state();
  x.g.R = geometry::so3_exp(Vector3d(uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, -2, 2)));
  x.g.p = Vector3d(uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, 0, 3));
  for (int j = 0; j < model.num_joints(); ++j) {
    x.r[j] = uniform(rng, std::max(model.joint_lower_limit()[j], -3.0), std::min(model.joint_upper_limit()[j], 3.0));
  }
  for (int k = 0; k < model.num_velocities(); ++k) x.v[k] = uniform(rng, -2, 2);
  return x;
}

VectorXd random_controls(const Model& model, std::mt19937& rng) {
  VectorXd u(model.num_controls());
  for (int i = 0; i < model.num_controls(); ++i) {
    const double hi = model.control_upper_bound()[i];
    u[i] = i < model.num_rotors() ? uniform(rng, 0.1, 0.5) * hi : uniform(rng, -0.5, 0.5) * hi;
  }
  return u;
}

class MultibodyLinearization : public ::testing::TestWithParam<std::string> {};

TEST_P(MultibodyLinearization, ExactMatchesFiniteDifferences) {
  const Model model(load_model(source_dir() / GetParam()));
  Data data = model.create_data();
  const int ndx = model.num_tangent(), nu = model.num_controls();
  MatrixXd A(ndx, ndx), B(ndx, nu), A_fd(ndx, ndx), B_fd(ndx, nu);
  std::mt19937 rng(1234);
  for (const double dt : {0.01, 0.05}) {
    for (int trial = 0; trial < 10; ++trial) {
      const State x = random_state(model, rng);
      const VectorXd u = random_controls(model, rng);
      model.linearize(data, x, u, dt, A, B);
      model.linearize_finite_differences(data, x, u, dt, A_fd, B_fd, 1e-6);
      const double scale_A = std::max(1.0, A.cwiseAbs().maxCoeff());
      const double scale_B = std::max(1e-12, B.cwiseAbs().maxCoeff());
      EXPECT_LE((A - A_fd).cwiseAbs().maxCoeff(), 1e-6 * scale_A) << "A exact\n" << A << "\nA fd\n" << A_fd;
      EXPECT_LE((B - B_fd).cwiseAbs().maxCoeff(), 1e-6 * scale_B) << "B exact\n" << B << "\nB fd\n" << B_fd;
    }
  }
}

// A long serial arm of mixed joints (axis-aligned and tilted revolute, prismatic, rotated joint
// origins) beyond the compiled fast sizes: 6 + 10 velocities takes the run-time-size Cholesky,
// 26 AD directions take two chunks of the widest dual, and the row solve several blocks of rows.
// Exact and finite-difference Jacobians must still agree, and M vdot + b must equal B u.
RobotDescription long_chain_description() {
  RobotDescription d;
  d.name = "long_chain";
  d.tip_frame = "link_10";
  BodyDescription base;
  base.name = "base";
  base.inertia.mass = 2.0;
  base.inertia.com = Vector3d(0.01, -0.02, 0.005);
  base.inertia.rotational = Eigen::Vector3d(0.04, 0.05, 0.07).asDiagonal();
  d.bodies.push_back(base);
  d.frames.push_back({"base", 0, geometry::Pose::Identity()});
  for (int i = 1; i <= 10; ++i) {
    BodyDescription b;
    b.name = "link_" + std::to_string(i);
    b.parent = i - 1;
    b.joint_name = "joint_" + std::to_string(i);
    b.joint_type = i % 4 == 0 ? JointType::kPrismatic : JointType::kRevolute;
    b.joint_origin.p = Vector3d(0.02 * i, 0.01, 0.1);
    if (i % 3 == 0) b.joint_origin.R = geometry::so3_exp(Vector3d(0.1 * i, -0.2, 0.05));
    b.joint_axis = i % 5 == 0 ? Vector3d(0.3, 1.0, -0.2).normalized() : Vector3d::Unit(i % 3);
    b.position_lower = -2.0;
    b.position_upper = 2.0;
    b.effort_limit = 5.0;
    b.inertia.mass = 0.1 + 0.01 * i;
    b.inertia.com = Vector3d(0.01, 0.0, 0.05);
    Eigen::Matrix3d J = Eigen::Vector3d(2e-4, 3e-4, 1.5e-4).asDiagonal();
    if (i % 2 == 0) J(0, 1) = J(1, 0) = 2e-5;  // not diagonal
    b.inertia.rotational = J;
    d.bodies.push_back(b);
    d.frames.push_back({b.name, i, geometry::Pose::Identity()});
  }
  for (int k = 0; k < 4; ++k) {
    RotorDescription r;
    r.name = "rotor_" + std::to_string(k);
    const double angle = 1.5707963267948966 * k;
    r.position = Vector3d(0.25 * std::cos(angle), 0.25 * std::sin(angle), 0.0);
    r.spin = k % 2 == 0 ? 1 : -1;
    r.thrust_constant = 1.4e-5;
    r.moment_constant = 2.3e-7;
    r.max_speed = 1100.0;
    d.rotors.push_back(r);
  }
  return d;
}

TEST(MultibodyLinearizationLongChain, ExactMatchesFiniteDifferencesBeyondTheFixedSizes) {
  const Model model(long_chain_description());
  ASSERT_EQ(model.num_velocities(), 16);
  Data data = model.create_data();
  const int ndx = model.num_tangent(), nu = model.num_controls();
  MatrixXd A(ndx, ndx), B(ndx, nu), A_fd(ndx, ndx), B_fd(ndx, nu);
  std::mt19937 rng(99);
  for (int trial = 0; trial < 5; ++trial) {
    const State x = random_state(model, rng);
    const VectorXd u = random_controls(model, rng);
    model.forward_dynamics(data, x.g.R, x.r, x.v, u);
    const VectorXd residual = data.mass_matrix() * data.acceleration() + data.bias() - model.control_matrix() * u;
    EXPECT_LE(residual.cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, data.bias().cwiseAbs().maxCoeff()));
    model.linearize(data, x, u, 0.01, A, B);
    model.linearize_finite_differences(data, x, u, 0.01, A_fd, B_fd, 1e-6);
    const double scale_A = std::max(1.0, A.cwiseAbs().maxCoeff());
    const double scale_B = std::max(1e-12, B.cwiseAbs().maxCoeff());
    EXPECT_LE((A - A_fd).cwiseAbs().maxCoeff(), 1e-6 * scale_A);
    EXPECT_LE((B - B_fd).cwiseAbs().maxCoeff(), 1e-6 * scale_B);
  }
}

TEST_P(MultibodyLinearization, LinearizationPredictsSmallPerturbations) {
  // An independent check of the convention dx = (g^-1 delta g)^vee: f(x + e dx, u + e du) - f(x, u)
  // is A e dx + B e du to first order.
  const Model model(load_model(source_dir() / GetParam()));
  Data data = model.create_data();
  const int ndx = model.num_tangent(), nu = model.num_controls();
  MatrixXd A(ndx, ndx), B(ndx, nu);
  std::mt19937 rng(99);
  const State x = random_state(model, rng);
  const VectorXd u = random_controls(model, rng);
  VectorXd dx(ndx), du(nu);
  for (int i = 0; i < ndx; ++i) dx[i] = uniform(rng, -1, 1);
  for (int j = 0; j < nu; ++j) du[j] = uniform(rng, -1, 1) * model.control_upper_bound()[j] * 1e-3;
  const double dt = 0.02;
  model.linearize(data, x, u, dt, A, B);
  State y = x, y_pert = x, x_pert = x;
  model.step(data, x, u, dt, y);
  const VectorXd predicted = A * dx + B * du;
  double previous_error = 0.0;
  for (const double e : {1e-3, 5e-4}) {
    model.integrate(x, e * dx, x_pert);
    model.step(data, x_pert, u + e * du, dt, y_pert);
    VectorXd dy(ndx);
    model.difference(y, y_pert, dy);
    const double error = (dy - e * predicted).norm();
    EXPECT_LE(error, 1e-2 * e * predicted.norm());
    if (previous_error > 0.0) {
      EXPECT_NEAR(previous_error / error, 4.0, 0.5);  // second-order remainder
    }
    previous_error = error;
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, MultibodyLinearization,
                         ::testing::Values("configs/models/quadrotor_arm.yaml", "configs/models/quadrotor.yaml",
                                           "configs/models/hexarotor_arm.yaml", "tests/data/models/branching.yaml"));

}  // namespace
}  // namespace osprey::multibody
