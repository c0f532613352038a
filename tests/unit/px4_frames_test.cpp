// Tests for osprey/geometry/px4_frames.hpp: hand-computed cases (headings, pitch up, roll right,
// gravity, a forward flight) in both directions, and round trips over seeded random inputs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "osprey/geometry/lie.hpp"
#include "osprey/geometry/px4_frames.hpp"

namespace osprey::geometry::px4 {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-15;

Matrix3 rot(const Vector3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

/// ZYX Euler angles (roll about x, pitch about y, yaw about z), as PX4 and osprey both write them.
Matrix3 euler(double roll, double pitch, double yaw) {
  return rot(Vector3::UnitZ(), yaw) * rot(Vector3::UnitY(), pitch) * rot(Vector3::UnitX(), roll);
}

Eigen::Vector4d wxyz(const Matrix3& R) { return wxyz_from_rotation(R); }
Matrix3 matrix(const Eigen::Vector4d& q) { return rotation_from_wxyz(q[0], q[1], q[2], q[3]); }

/// Equal as rotations (q and -q are the same attitude).
void expect_same_attitude(const Eigen::Vector4d& a, const Eigen::Vector4d& b, double tol = 1e-12) {
  EXPECT_NEAR(std::abs(a.dot(b)), 1.0, tol) << a.transpose() << " vs " << b.transpose();
}

TEST(Px4Frames, WorldVectorsSwapAxesAndFlipZ) {
  // 1 m East, 2 m North, 3 m up = 2 m North, 1 m East, 3 m above (z down: -3).
  const Vector3 enu(1.0, 2.0, 3.0);
  EXPECT_EQ(ned_from_enu(enu), Vector3(2.0, 1.0, -3.0));
  EXPECT_EQ(enu_from_ned(Vector3(2.0, 1.0, -3.0)), enu);
  // Gravity: -g e_z in ENU is +g along NED's z (down).
  EXPECT_EQ(ned_from_enu(Vector3(0, 0, -9.81)), Vector3(0, 0, 9.81));
  EXPECT_EQ(ned_from_enu_matrix() * enu, ned_from_enu(enu));
  EXPECT_TRUE((ned_from_enu_matrix() * ned_from_enu_matrix()).isIdentity(0.0));
  EXPECT_DOUBLE_EQ(ned_from_enu_matrix().determinant(), 1.0);  // a rotation, not a reflection
}

TEST(Px4Frames, BodyVectorsFlipYAndZ) {
  // The forward axis is shared, so the roll rate keeps its sign; left and up flip to right and down.
  const Vector3 rates_flu(0.1, 0.2, 0.3);  // roll right side down, pitch nose down, yaw left
  EXPECT_EQ(frd_from_flu(rates_flu), Vector3(0.1, -0.2, -0.3));
  EXPECT_EQ(flu_from_frd(Vector3(0.1, -0.2, -0.3)), rates_flu);
  // An IMU at rest reads +g along FLU z (up), -g along FRD z, as PX4's HIGHRES_IMU zacc = -9.81.
  EXPECT_EQ(frd_from_flu(Vector3(0, 0, 9.81)), Vector3(0, 0, -9.81));
  EXPECT_EQ(frd_from_flu_matrix() * rates_flu, frd_from_flu(rates_flu));
  EXPECT_DOUBLE_EQ(frd_from_flu_matrix().determinant(), 1.0);
}

TEST(Px4Frames, LevelFacingNorthIsPx4Identity) {
  // osprey yaw 90 deg (x_B along North) is PX4's yaw 0: the identity quaternion.
  const Eigen::Vector4d q_osprey(std::cos(kPi / 4), 0.0, 0.0, std::sin(kPi / 4));
  const Eigen::Vector4d q_px4 = ned_frd_quaternion_from_enu_flu(q_osprey);
  expect_same_attitude(q_px4, Eigen::Vector4d(1, 0, 0, 0), kTol);
  expect_same_attitude(enu_flu_quaternion_from_ned_frd(Eigen::Vector4d(1, 0, 0, 0)), q_osprey, kTol);
}

TEST(Px4Frames, LevelFacingEastIsPx4Yaw90) {
  // osprey identity (x_B East) is PX4 yaw +90 deg (clockwise from North seen from above).
  const Eigen::Vector4d q_px4 = ned_frd_quaternion_from_enu_flu(Eigen::Vector4d(1, 0, 0, 0));
  expect_same_attitude(q_px4, Eigen::Vector4d(std::cos(kPi / 4), 0, 0, std::sin(kPi / 4)), kTol);
  // yaw_NED = pi/2 - yaw_ENU over a few headings.
  for (const double yaw_enu : {-2.5, -1.0, 0.0, 0.3, 1.2, 3.0}) {
    const Matrix3 R_nf = ned_frd_from_enu_flu(rot(Vector3::UnitZ(), yaw_enu));
    const double yaw_ned = std::atan2(R_nf(1, 0), R_nf(0, 0));
    EXPECT_NEAR(std::remainder(yaw_ned - (kPi / 2 - yaw_enu), 2 * kPi), 0.0, 1e-14) << yaw_enu;
  }
}

TEST(Px4Frames, PitchUpAndRollRight) {
  // Facing North, nose up by 0.3 rad: osprey turns about its left axis by -0.3, PX4's pitch is +0.3.
  const double a = 0.3;
  const Matrix3 nose_up = rot(Vector3::UnitZ(), kPi / 2) * rot(Vector3::UnitY(), -a);
  expect_same_attitude(ned_frd_quaternion_from_enu_flu(wxyz(nose_up)),
                       Eigen::Vector4d(std::cos(a / 2), 0, std::sin(a / 2), 0));
  // The nose (body x) points up in both: +z ENU, -z NED.
  EXPECT_NEAR((nose_up * Vector3::UnitX()).z(), std::sin(a), kTol);
  EXPECT_NEAR((ned_frd_from_enu_flu(nose_up) * Vector3::UnitX()).z(), -std::sin(a), kTol);
  // Facing North, right side down by 0.2 rad (roll right): +0.2 about forward in both (the left
  // axis rises in FLU, the right axis sinks in FRD).
  const double b = 0.2;
  const Matrix3 roll_right = rot(Vector3::UnitZ(), kPi / 2) * rot(Vector3::UnitX(), b);
  EXPECT_NEAR((roll_right * Vector3::UnitY()).z(), std::sin(b), kTol);
  expect_same_attitude(ned_frd_quaternion_from_enu_flu(wxyz(roll_right)),
                       Eigen::Vector4d(std::cos(b / 2), std::sin(b / 2), 0, 0));
  // And back.
  expect_same_attitude(enu_flu_quaternion_from_ned_frd(wxyz(euler(b, 0, 0))), wxyz(roll_right));
  expect_same_attitude(enu_flu_quaternion_from_ned_frd(wxyz(euler(0, a, 0))), wxyz(nose_up));
}

TEST(Px4Frames, QuaternionAndMatrixMapsAgree) {
  std::mt19937 rng(14);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector4d q = Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Matrix3 R = matrix(q);
    // The quaternion map is the matrix map.
    EXPECT_TRUE(matrix(ned_frd_quaternion_from_enu_flu(q)).isApprox(ned_frd_from_enu_flu(R), 1e-13));
    EXPECT_TRUE(matrix(enu_flu_quaternion_from_ned_frd(q)).isApprox(enu_flu_from_ned_frd(R), 1e-13));
    // Round trips, exact up to rounding and without a sign flip.
    EXPECT_LT((enu_flu_quaternion_from_ned_frd(ned_frd_quaternion_from_enu_flu(q)) - q).norm(), 1e-15);
    EXPECT_LT((ned_frd_quaternion_from_enu_flu(enu_flu_quaternion_from_ned_frd(q)) - q).norm(), 1e-15);
    EXPECT_TRUE(enu_flu_from_ned_frd(ned_frd_from_enu_flu(R)).isApprox(R, 1e-15));
    // A body vector seen in the world is the same physical vector in either convention.
    const Vector3 v_body(n(rng), n(rng), n(rng));
    EXPECT_LT((ned_from_enu(R * v_body) - ned_frd_from_enu_flu(R) * frd_from_flu(v_body)).norm(), 1e-14);
    EXPECT_EQ(enu_from_ned(ned_from_enu(v_body)), v_body);
    EXPECT_EQ(flu_from_frd(frd_from_flu(v_body)), v_body);
  }
}

TEST(Px4Frames, OdometryBothWays) {
  // Facing North-East (osprey yaw 45 deg), 2 m up at (East 1, North 3), flying forward at 4 m/s,
  // climbing 0.5 m/s in the body, yawing left at 0.2 rad/s.
  const Matrix3 R = rot(Vector3::UnitZ(), kPi / 4);
  const Eigen::Vector4d q = wxyz(R);
  const Odometry o = odometry_from_state(Vector3(1, 3, 2), q, Vector3(0, 0, 0.2), Vector3(4, 0, 0.5));
  EXPECT_EQ(o.position_ned, Vector3(3, 1, -2));
  expect_same_attitude(o.q_ned_frd, Eigen::Vector4d(std::cos(kPi / 8), 0, 0, std::sin(kPi / 8)), kTol);
  EXPECT_EQ(o.velocity_frd, Vector3(4, 0, -0.5));
  EXPECT_EQ(o.angular_velocity_frd, Vector3(0, 0, -0.2));  // yawing left = negative yawspeed
  // PX4's world velocity from ODOMETRY's body velocity equals osprey's, converted.
  EXPECT_LT((matrix(o.q_ned_frd) * o.velocity_frd - ned_from_enu(R * Vector3(4, 0, 0.5))).norm(), 1e-14);
  Vector3 p, w, v;
  Eigen::Vector4d q_back;
  state_from_odometry(o, p, q_back, w, v);
  EXPECT_EQ(p, Vector3(1, 3, 2));
  EXPECT_LT((q_back - q).norm(), 1e-15);
  EXPECT_EQ(w, Vector3(0, 0, 0.2));
  EXPECT_EQ(v, Vector3(4, 0, 0.5));
}

}  // namespace
}  // namespace osprey::geometry::px4
