// The PX4 path's per-step code does not allocate: the autopilot core's step (attitude, rate,
// mixer), the thrust curve and the frame conversions (every malloc counted).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../support/paths.hpp"
#include "allocation_counter.hpp"
#include "autopilot_control.hpp"
#include "osprey/geometry/px4_frames.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/thrust_curve.hpp"

namespace osprey::px4_emulator {
namespace {

TEST(Px4AutopilotAllocation, StepCurveAndFramesDoNotAllocate) {
  const multibody::Model model(multibody::load_model(osprey::test::source_dir() / "configs/models/quadrotor_arm.yaml"));
  AutopilotControl autopilot(model);
  const multibody::ThrustCurve curve = multibody::ThrustCurve::collective(model);
  VehicleAttitude state;
  AttitudeThrustSetpoint sp;
  sp.q = Eigen::Vector4d(0.9, 0.1, -0.2, 0.3).normalized();
  sp.thrust = 0.6;
  state.rates = Eigen::Vector3d(0.1, -0.2, 0.3);
  double sum = 0;
  const long before = ::osprey::test::allocation_count();
  for (int k = 0; k < 100; ++k) {
    const geometry::px4::Odometry o =
        geometry::px4::odometry_from_state(Eigen::Vector3d(1, 2, 3), sp.q, state.rates, Eigen::Vector3d(0.5, 0, 0));
    state.q = geometry::px4::ned_frd_quaternion_from_enu_flu(o.q_ned_frd);
    sum += geometry::px4::enu_flu_from_ned_frd(
        geometry::px4::ned_frd_from_enu_flu(Eigen::Matrix3d(Eigen::Matrix3d::Identity())))(0, 0);
    sum += curve.command(curve.force(0.01 * k));
    sum += autopilot.step(state, sp, 1e-3).speeds_squared.sum();
  }
  EXPECT_EQ(::osprey::test::allocation_count() - before, 0) << "allocations in the per-step code";
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace osprey::px4_emulator
