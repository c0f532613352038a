// The semi-implicit scheme (5)-(7) is first order: without gravity and inputs, its drift of energy
// and momentum over a fixed time shrinks linearly with dt.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "../support/momentum.hpp"
#include "../support/paths.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"

namespace osprey::multibody {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;
using Vector6 = Eigen::Matrix<double, 6, 1>;

using osprey::test::source_dir;

struct Drift {
  double energy = 0.0;    // max |E_k - E_0| / E_0
  double momentum = 0.0;  // max |h_k - h_0| / |h_0|, world spatial momentum
};

using osprey::test::world_momentum;

Drift simulate(const Model& model, const State& x0, double dt, double duration) {
  Data data = model.create_data();
  const VectorXd u = VectorXd::Zero(model.num_controls());
  State x = x0;
  model.compute_mass_matrix(data, x.r);
  const double E0 = 0.5 * x.v.dot(data.mass_matrix() * x.v);
  const Vector6 h0 = world_momentum(model, data, x);
  Drift drift;
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    model.step(data, x, u, dt, x);
    model.compute_mass_matrix(data, x.r);
    const double E = 0.5 * x.v.dot(data.mass_matrix() * x.v);
    drift.energy = std::max(drift.energy, std::abs(E - E0) / E0);
    drift.momentum = std::max(drift.momentum, (world_momentum(model, data, x) - h0).norm() / h0.norm());
  }
  return drift;
}

class MultibodyIntegrator : public ::testing::TestWithParam<std::string> {};

TEST_P(MultibodyIntegrator, DriftShrinksAtFirstOrder) {
  const Model model(load_model(source_dir() / GetParam()), Vector3d::Zero());
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  State x = model.neutral_state();
  x.g.R = geometry::so3_exp(Vector3d(0.3, -0.2, 0.5));
  x.g.p = Vector3d(0.5, -1.0, 2.0);
  for (int k = 0; k < model.num_velocities(); ++k) x.v[k] = uniform(rng);
  for (int j = 0; j < model.num_joints(); ++j) {
    x.r[j] = 0.5 * (model.joint_lower_limit()[j] + model.joint_upper_limit()[j]);
    if (!std::isfinite(x.r[j])) x.r[j] = 0.0;
  }
  const Drift coarse = simulate(model, x, 2e-3, 1.0);
  const Drift fine = simulate(model, x, 1e-3, 1.0);
  EXPECT_LT(coarse.energy, 0.05);
  EXPECT_LT(coarse.momentum, 0.05);
  // First order: halving dt halves the drift.
  EXPECT_NEAR(coarse.energy / fine.energy, 2.0, 0.3) << coarse.energy << " " << fine.energy;
  EXPECT_NEAR(coarse.momentum / fine.momentum, 2.0, 0.3) << coarse.momentum << " " << fine.momentum;
}

INSTANTIATE_TEST_SUITE_P(AllModels, MultibodyIntegrator,
                         ::testing::Values("configs/models/quadrotor_arm.yaml", "configs/models/quadrotor.yaml",
                                           "configs/models/hexarotor_arm.yaml", "tests/data/models/branching.yaml"));

}  // namespace
}  // namespace osprey::multibody
