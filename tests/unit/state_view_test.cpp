// osprey::StateView / ConstStateView (interfaces/state_view.hpp): every part lands on the offsets of
// the flat layout x = (p[3], q[4], r[n], omega[3], nu[3], r_dot[n]), reads and writes.
#include "osprey/state_view.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "osprey/check.hpp"

namespace {

// x_i = i, so that each part's values name their offsets.
Eigen::VectorXd numbered(Eigen::Index n) { return Eigen::VectorXd::LinSpaced(13 + 2 * n, 0.0, 12.0 + 2.0 * n); }

TEST(StateView, PartsSitAtTheLayoutsOffsets) {
  const Eigen::Index n = 2;
  const Eigen::VectorXd x = numbered(n);
  const osprey::ConstStateView s(x);
  EXPECT_EQ(s.num_joints(), 2);
  EXPECT_EQ(s.position(), Eigen::Vector3d(0, 1, 2));
  EXPECT_EQ(s.quaternion(), Eigen::Vector4d(3, 4, 5, 6));
  EXPECT_EQ(s.joints(), Eigen::Vector2d(7, 8));
  EXPECT_EQ(s.configuration(), x.head(9));
  EXPECT_EQ(s.angular_velocity(), Eigen::Vector3d(9, 10, 11));
  EXPECT_EQ(s.linear_velocity(), Eigen::Vector3d(12, 13, 14));
  EXPECT_EQ(s.twist(), x.segment(9, 6));
  EXPECT_EQ(s.joint_velocities(), Eigen::Vector2d(15, 16));
  EXPECT_EQ(s.velocity(), x.tail(8));
  const Eigen::Quaterniond q = s.orientation();
  EXPECT_EQ(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()), Eigen::Vector4d(3, 4, 5, 6));
}

TEST(StateView, WithoutJointsTheVelocitiesFollowTheQuaternion) {
  const Eigen::VectorXd x = numbered(0);
  const osprey::ConstStateView s(x);
  EXPECT_EQ(s.num_joints(), 0);
  EXPECT_EQ(s.joints().size(), 0);
  EXPECT_EQ(s.angular_velocity(), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(s.linear_velocity(), Eigen::Vector3d(10, 11, 12));
  EXPECT_EQ(s.joint_velocities().size(), 0);
}

TEST(StateView, WritesGoToTheViewedVector) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(osprey::flat_state_size(3));
  osprey::StateView s(x);
  s.position() = Eigen::Vector3d(1, 2, 3);
  s.quaternion() = Eigen::Vector4d(1, 0, 0, 0);
  s.joints() = Eigen::Vector3d(4, 5, 6);
  s.angular_velocity() = Eigen::Vector3d(7, 8, 9);
  s.linear_velocity() = Eigen::Vector3d(10, 11, 12);
  s.joint_velocities() = Eigen::Vector3d(13, 14, 15);
  Eigen::VectorXd expected(19);
  expected << 1, 2, 3, 1, 0, 0, 0, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15;
  EXPECT_EQ(x, expected);
  s.velocity().setZero();
  EXPECT_TRUE(x.tail(9).isZero());
  EXPECT_EQ(x.head(10), expected.head(10));
}

TEST(StateView, ViewsAStackedStateInPlace) {
  // A reference trajectory stacks states: a view of one stage reads and writes that stage alone.
  const Eigen::Index nx = osprey::flat_state_size(1);
  Eigen::VectorXd states = Eigen::VectorXd::Zero(3 * nx);
  osprey::StateView(states.segment(nx, nx)).joints()[0] = 42.0;
  EXPECT_EQ(states[nx + 7], 42.0);
  EXPECT_EQ(states.sum(), 42.0);
  EXPECT_EQ(osprey::ConstStateView(states.segment(nx, nx)).joints()[0], 42.0);
}

TEST(StateView, SizesOfTheLayout) {
  EXPECT_EQ(osprey::flat_state_size(0), 13);
  EXPECT_EQ(osprey::flat_state_size(2), 17);
  EXPECT_TRUE(osprey::is_flat_state_size(13));
  EXPECT_TRUE(osprey::is_flat_state_size(17));
  EXPECT_FALSE(osprey::is_flat_state_size(12));
  EXPECT_FALSE(osprey::is_flat_state_size(14));
  EXPECT_FALSE(osprey::is_flat_state_size(0));
}

TEST(StateView, AVectorOfAnotherSizeIsABrokenInvariant) {
  const Eigen::VectorXd short_x = Eigen::VectorXd::Zero(12);
  EXPECT_THROW(osprey::ConstStateView{short_x}, osprey::InvariantError);
  Eigen::VectorXd even = Eigen::VectorXd::Zero(14);
  EXPECT_THROW(osprey::StateView{even}, osprey::InvariantError);
}

}  // namespace
