// The hot-path algorithms do not allocate: global operator new is replaced by a counting one.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"

#include "../support/paths.hpp"
#include "allocation_counter.hpp"

namespace osprey::multibody {
namespace {

using osprey::test::source_dir;

class MultibodyAllocation : public ::testing::TestWithParam<std::string> {};

TEST_P(MultibodyAllocation, HotPathsDoNotAllocate) {
  const Model model(load_model(source_dir() / GetParam()));
  Data data = model.create_data();
  const int ndx = model.num_tangent(), nu = model.num_controls();
  Eigen::MatrixXd A(ndx, ndx), B(ndx, nu);
  State x = model.neutral_state();
  x.v.setConstant(0.3);
  x.g.R = geometry::so3_exp(Eigen::Vector3d(0.1, -0.2, 0.3));
  State y = x;
  const Eigen::VectorXd u = 0.25 * model.control_upper_bound();
  Eigen::VectorXd dx = Eigen::VectorXd::Constant(ndx, 1e-3);

  const long before = ::osprey::test::allocation_count();
  for (int k = 0; k < 3; ++k) {
    model.step(data, x, u, 0.01, y);
    model.step(data, y, u, 0.01, y);  // in place
    model.linearize(data, x, u, 0.01, A, B);
    model.linearize_finite_differences(data, x, u, 0.01, A, B);
    model.forward_kinematics(data, x.g, x.r);
    model.compute_mass_matrix(data, x.r);
    model.compute_bias(data, x.g.R, x.r, x.v);
    model.forward_dynamics(data, x.g.R, x.r, x.v, u);
    model.inverse_dynamics(data, x.g.R, x.r, x.v, data.acceleration());
    model.integrate(x, dx, y);
    model.difference(x, y, dx);
    (void)model.frame_pose(data, model.tip_frame_id());
    (void)model.center_of_mass(data, x.g, x.r);
  }
  const long after = ::osprey::test::allocation_count();
  EXPECT_EQ(after - before, 0) << "allocations (malloc, Eigen's included) in the hot path";
  EXPECT_TRUE(A.allFinite() && B.allFinite());
}

TEST(MultibodyAllocationCounter, CountsAllocations) {
  const long before = ::osprey::test::allocation_count();
  auto* p = new std::string(100, 'x');  // a heap string
  delete p;
  EXPECT_GE(::osprey::test::allocation_count() - before, 1);
}

TEST(MultibodyAllocationCounter, CountsEigenAllocations) {
  const long before = ::osprey::test::allocation_count();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(64);  // a dynamic-size Eigen vector: malloc
  EXPECT_GE(::osprey::test::allocation_count() - before, 1);
  EXPECT_EQ(v.sum(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(AllModels, MultibodyAllocation,
                         ::testing::Values("configs/models/quadrotor_arm.yaml", "configs/models/quadrotor.yaml",
                                           "configs/models/hexarotor_arm.yaml", "tests/data/models/branching.yaml"));

}  // namespace
}  // namespace osprey::multibody
