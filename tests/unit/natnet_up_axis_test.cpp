// Motive's Y-up axes to osprey's z-up world (osprey/natnet/up_axis.hpp), on orientations as well as
// positions: a yaw about Motive's up axis is a yaw about osprey's z, a roll stays a roll, a pitch
// stays a pitch, and world -> stream -> world is the identity.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "osprey/natnet/up_axis.hpp"

namespace nn = osprey::natnet;

namespace {

constexpr double kPi = std::numbers::pi;

/// A stream rigid body rotated `angle` about `axis` (stream axes), at `p`.
nn::RigidBody body(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& p = Eigen::Vector3d::Zero()) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, axis.normalized()));
  nn::RigidBody b;
  b.position = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  b.orientation = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                   static_cast<float>(q.w())};
  b.params = 1;
  return b;
}

Eigen::Matrix3d rotation(const Eigen::Vector4d& wxyz) {
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).toRotationMatrix();
}

}  // namespace

TEST(NatNetUpAxis, PositionsOfYUpBecomeZUp) {
  const nn::WorldPose w = nn::to_world(nn::UpAxis::Y, body(Eigen::Vector3d::UnitX(), 0, {1.0, 2.0, 3.0}));
  // Motive: 2 m up (y), 3 m along z (toward the viewer) -> osprey: 2 m up (z), -3 m along y.
  EXPECT_NEAR(w.position.x(), 1.0, 1e-6);
  EXPECT_NEAR(w.position.y(), -3.0, 1e-6);
  EXPECT_NEAR(w.position.z(), 2.0, 1e-6);
  const nn::WorldPose z = nn::to_world(nn::UpAxis::Z, body(Eigen::Vector3d::UnitX(), 0, {1.0, 2.0, 3.0}));
  EXPECT_NEAR(z.position.y(), 2.0, 1e-6);
}

TEST(NatNetUpAxis, AYawAboutMotivesUpIsAYawAboutOspreysZ) {
  const nn::WorldPose w = nn::to_world(nn::UpAxis::Y, body(Eigen::Vector3d::UnitY(), kPi / 2));
  const Eigen::Matrix3d R = rotation(w.orientation);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(R.isApprox(expected, 1e-6)) << R;
  // The body's forward axis (x) points along world +y after a +90 deg yaw.
  EXPECT_NEAR((R * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-6);
  // Its up axis stays up.
  EXPECT_NEAR((R * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-6);
}

TEST(NatNetUpAxis, ARollStaysARollAndAPitchStaysAPitch) {
  // Roll about x: x is the same axis in both frames.
  const Eigen::Matrix3d roll = rotation(nn::to_world(nn::UpAxis::Y, body(Eigen::Vector3d::UnitX(), 0.3)).orientation);
  EXPECT_TRUE(roll.isApprox(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix(), 1e-6)) << roll;
  // Pitch about osprey's y is a rotation about Motive's -z (osprey y = -Motive z).
  const Eigen::Matrix3d pitch = rotation(nn::to_world(nn::UpAxis::Y, body(-Eigen::Vector3d::UnitZ(), 0.4)).orientation);
  EXPECT_TRUE(pitch.isApprox(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix(), 1e-6)) << pitch;
  // Pitched nose-down by 0.4 rad: the forward axis has a downward component -sin(0.4).
  EXPECT_NEAR((pitch * Eigen::Vector3d::UnitX()).z(), -std::sin(0.4), 1e-6);
}

TEST(NatNetUpAxis, TheOrientationIsCRCTransposedForAnyRotation) {
  const Eigen::Matrix3d C = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
  const Eigen::Vector3d axis(0.3, -0.8, 0.5);
  const nn::RigidBody b = body(axis, 1.1);
  const Eigen::Matrix3d R_stream = Eigen::AngleAxisd(1.1, axis.normalized()).toRotationMatrix();
  const Eigen::Matrix3d R = rotation(nn::to_world(nn::UpAxis::Y, b).orientation);
  EXPECT_TRUE(R.isApprox(C * R_stream * C.transpose(), 1e-6));
  // A point of the body maps the same whether converted before or after the rotation.
  const Eigen::Vector3d point(0.2, 0.1, -0.4);
  EXPECT_TRUE((R * (C * point)).isApprox(C * (R_stream * point), 1e-6));
}

TEST(NatNetUpAxis, WorldToStreamToWorldIsTheIdentity) {
  const Eigen::Vector3d p(1.5, -0.25, 2.0);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  for (nn::UpAxis up : {nn::UpAxis::Y, nn::UpAxis::Z}) {
    nn::RigidBody b;
    nn::from_world(up, p, wxyz, b);
    const nn::WorldPose w = nn::to_world(up, b);
    EXPECT_TRUE(w.position.isApprox(p, 1e-6));
    EXPECT_TRUE(w.orientation.isApprox(wxyz, 1e-6));
  }
  nn::RigidBody b;
  nn::from_world(nn::UpAxis::Y, p, wxyz, b);
  EXPECT_NEAR(b.position[1], 2.0, 1e-6);  // up is Motive's y
}

TEST(NatNetUpAxis, UntrackedZeroQuaternionBecomesIdentityAndWIsKeptPositive) {
  nn::RigidBody b;
  b.orientation = {0, 0, 0, 0};
  EXPECT_TRUE(nn::to_world(nn::UpAxis::Y, b).orientation.isApprox(Eigen::Vector4d(1, 0, 0, 0)));
  b.orientation = {0, 0, 0, -2};
  EXPECT_TRUE(nn::to_world(nn::UpAxis::Y, b).orientation.isApprox(Eigen::Vector4d(1, 0, 0, 0)));
  nn::UpAxis up;
  EXPECT_TRUE(nn::parse_up_axis("y", up));
  EXPECT_EQ(up, nn::UpAxis::Y);
  EXPECT_FALSE(nn::parse_up_axis("x", up));
}
