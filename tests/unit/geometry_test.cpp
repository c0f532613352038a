// Tests for osprey/geometry/lie.hpp. All inputs are drawn from std::mt19937 with fixed seeds so a
// failure reproduces exactly; each property is checked over many seeds.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "osprey/geometry/lie.hpp"

namespace osprey::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSeeds = 200;

Vector3 random_vector3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vector3(u(rng), u(rng), u(rng));
}

Vector3 random_unit3(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector3 a(n(rng), n(rng), n(rng));
  return a.normalized();
}

Vector6 random_vector6(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6 V;
  for (int i = 0; i < 6; ++i) V(i) = scale * u(rng);
  return V;
}

// Rotation angle uniform in [0, max_angle] about a uniform axis.
Matrix3 random_rotation(std::mt19937& rng, double max_angle = kPi) {
  std::uniform_real_distribution<double> u(0.0, max_angle);
  const double t = u(rng);
  return Eigen::AngleAxisd(t, random_unit3(rng)).toRotationMatrix();
}

Pose random_pose(std::mt19937& rng, double max_angle = kPi, double pos_scale = 5.0) {
  Pose g;
  g.R = random_rotation(rng, max_angle);
  g.p = random_vector3(rng, pos_scale);
  return g;
}

// Reference exponential of a 4x4 matrix: scaling and squaring with a long Taylor series. Written
// independently of lie.cpp so se3_exp is checked against something that shares no code with it.
Matrix4 reference_expm(const Matrix4& X) {
  int squarings = 0;
  double norm = X.lpNorm<Eigen::Infinity>();
  while (norm > 0.25) {
    norm *= 0.5;
    ++squarings;
  }
  const Matrix4 Y = X / std::pow(2.0, squarings);
  Matrix4 term = Matrix4::Identity();
  Matrix4 sum = Matrix4::Identity();
  for (int k = 1; k <= 20; ++k) {
    term = term * Y / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

// The matrix Cayley transform (I - X/2)^-1 (I + X/2), by a generic 4x4 solve.
Matrix4 reference_cayley(const Vector6& V) {
  const Matrix4 X = hat6(V);
  const Matrix4 I = Matrix4::Identity();
  return (I - 0.5 * X).partialPivLu().solve(I + 0.5 * X);
}

double pose_distance(const Pose& a, const Pose& b) { return (a.R - b.R).norm() + (a.p - b.p).norm(); }

bool is_rotation(const Matrix3& R, double tol) {
  return (R.transpose() * R - Matrix3::Identity()).norm() < tol && std::abs(R.determinant() - 1.0) < tol;
}

// ---- hat / vee ----------------------------------------------------------------------------------

TEST(Geometry, HatIsCrossProductAndVeeInvertsIt) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Vector3 a = random_vector3(rng, 3.0);
    const Vector3 b = random_vector3(rng, 3.0);
    EXPECT_LT((hat(a) * b - a.cross(b)).norm(), 1e-14);
    EXPECT_LT((hat(a) + hat(a).transpose()).norm(), 1e-15);
    EXPECT_LT((vee(hat(a)) - a).norm(), 1e-15);
    const Vector6 V = random_vector6(rng, 3.0);
    EXPECT_LT((vee6(hat6(V)) - V).norm(), 1e-15);
    const Matrix4 X = hat6(V);
    EXPECT_EQ(X.row(3).norm(), 0.0);
    EXPECT_LT((X.topRightCorner<3, 1>() - V.tail<3>()).norm(), 1e-15);  // (omega, nu) order
  }
}

// ---- SO(3) / SE(3) exp and log ------------------------------------------------------------------

TEST(Geometry, So3ExpMatchesAngleAxis) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double scale : {1e-9, 1e-5, 3e-3, 1e-2, 2e-2, 0.5, 3.0}) {
      const Vector3 w = random_vector3(rng, scale);
      const Matrix3 ref =
          Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? w.normalized() : Vector3::UnitX()).toRotationMatrix();
      EXPECT_LT((so3_exp(w) - ref).norm(), 1e-14) << "seed " << seed << " scale " << scale;
    }
  }
  EXPECT_TRUE(so3_exp(Vector3::Zero()) == Matrix3::Identity());
}

TEST(Geometry, So3LogInvertsExpIncludingSmallAngles) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double angle : {0.0, 1e-12, 1e-7, 1e-4, 9e-3, 1.1e-2, 0.3, 1.5, 2.4, 2.9}) {
      const Vector3 w = angle * random_unit3(rng);
      const Vector3 back = so3_log(so3_exp(w));
      EXPECT_LT((back - w).norm(), 1e-14 + 1e-13 * angle) << "seed " << seed << " angle " << angle;
      EXPECT_NEAR(so3_angle(so3_exp(w)), angle, 1e-14 + 1e-13 * angle);
    }
  }
}

TEST(Geometry, So3LogNearPi) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Vector3 a = random_unit3(rng);
    for (double gap : {0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.1}) {
      const double angle = kPi - gap;
      const Matrix3 R = Eigen::AngleAxisd(angle, a).toRotationMatrix();
      const Vector3 w = so3_log(R);
      EXPECT_NEAR(w.norm(), angle, 1e-12) << "seed " << seed << " gap " << gap;
      EXPECT_LT((so3_exp(w) - R).norm(), 1e-13) << "seed " << seed << " gap " << gap;
      if (gap > 0.0) {
        // Off exactly pi the sign of the axis is determined and must be recovered.
        EXPECT_LT((w - angle * a).norm(), 1e-12) << "seed " << seed << " gap " << gap;
      } else {
        // At pi, +a and -a are the same rotation.
        EXPECT_LT(std::min((w - angle * a).norm(), (w + angle * a).norm()), 1e-12);
      }
    }
  }
}

TEST(Geometry, Se3ExpMatchesMatrixExponential) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double scale : {1e-8, 1e-3, 1e-2, 0.3, 1.5}) {
      const Vector6 V = random_vector6(rng, scale);
      const Pose g = se3_exp(V);
      const Matrix4 ref = reference_expm(hat6(V));
      EXPECT_LT((g.matrix() - ref).norm(), 1e-13) << "seed " << seed << " scale " << scale;
      EXPECT_TRUE(is_rotation(g.R, 1e-14));
    }
  }
}

TEST(Geometry, Se3LogInvertsExp) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double angle : {0.0, 1e-10, 1e-5, 5e-3, 0.02, 1.0, 2.5, kPi - 1e-6}) {
      Vector6 V;
      V.head<3>() = angle * random_unit3(rng);
      V.tail<3>() = random_vector3(rng, 4.0);
      const Vector6 back = se3_log(se3_exp(V));
      EXPECT_LT((back - V).norm(), 1e-12) << "seed " << seed << " angle " << angle;
    }
    // And the other way round on random poses away from angle pi.
    const Pose g = random_pose(rng, kPi - 1e-3);
    EXPECT_LT(pose_distance(se3_exp(se3_log(g)), g), 1e-12) << "seed " << seed;
  }
}

TEST(Geometry, Se3LogIsAccurateOnBothSidesOfTheTaylorSwitch) {
  // The series branches switch at 1e-2 rad; a wrong series coefficient shows up here as a
  // relative error far above rounding, so the tolerance is a few ulps of |V|.
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double angle : {0.0099, 0.00999999, 0.0100001, 0.0101}) {
      Vector6 V;
      V.head<3>() = angle * random_unit3(rng);
      V.tail<3>() = 10.0 * random_unit3(rng);
      const Pose g = se3_exp(V);
      EXPECT_LT((g.matrix() - reference_expm(hat6(V))).norm(), 1e-14 * V.norm()) << "seed " << seed;
      EXPECT_LT((se3_log(g) - V).norm(), 1e-14 * V.norm()) << "seed " << seed << " angle " << angle;
    }
  }
}

// ---- Pose ---------------------------------------------------------------------------------------

TEST(Geometry, PoseProductInverseAndAction) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Pose g = random_pose(rng);
    const Pose h = random_pose(rng);
    const Vector3 x = random_vector3(rng, 10.0);

    const Matrix4 G = g.matrix();
    EXPECT_LT((G.topLeftCorner<3, 3>() - g.R).norm(), 1e-15);
    EXPECT_LT((G.topRightCorner<3, 1>() - g.p).norm(), 1e-15);
    EXPECT_LT((G.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm(), 1e-15);

    EXPECT_LT(((g * h).matrix() - G * h.matrix()).norm(), 1e-13);
    EXPECT_LT((g.inverse().matrix() - G.inverse()).norm(), 1e-13);
    EXPECT_LT(pose_distance(g * g.inverse(), Pose::Identity()), 1e-14);
    EXPECT_LT(pose_distance(g.inverse() * g, Pose::Identity()), 1e-14);
    EXPECT_LT(pose_distance((g * h).inverse(), h.inverse() * g.inverse()), 1e-13);

    const Eigen::Vector4d xh(x.x(), x.y(), x.z(), 1.0);
    EXPECT_LT((g * x - (G * xh).head<3>()).norm(), 1e-13);
    EXPECT_LT((g.inverse() * (g * x) - x).norm(), 1e-13);
  }
}

// ---- Adjoints -----------------------------------------------------------------------------------

TEST(Geometry, AdMatchesConjugationOfHat) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Pose g = random_pose(rng);
    const Vector6 V = random_vector6(rng, 2.0);
    const Matrix4 lhs = hat6(Ad(g) * V);
    const Matrix4 rhs = g.matrix() * hat6(V) * g.inverse().matrix();
    EXPECT_LT((lhs - rhs).norm(), 1e-13) << "seed " << seed;
  }
}

TEST(Geometry, AdIsAGroupHomomorphism) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Pose g = random_pose(rng);
    const Pose h = random_pose(rng);
    EXPECT_LT((Ad(g * h) - Ad(g) * Ad(h)).norm(), 1e-12) << "seed " << seed;
    EXPECT_LT((Ad(g.inverse()) * Ad(g) - Matrix6::Identity()).norm(), 1e-13) << "seed " << seed;
    EXPECT_LT((Ad(Pose::Identity()) - Matrix6::Identity()).norm(), 1e-15);
  }
}

TEST(Geometry, adMatchesCommutatorOfHat) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Vector6 V = random_vector6(rng, 2.0);
    const Vector6 W = random_vector6(rng, 2.0);
    const Matrix4 lhs = hat6(ad(V) * W);
    const Matrix4 rhs = hat6(V) * hat6(W) - hat6(W) * hat6(V);
    EXPECT_LT((lhs - rhs).norm(), 1e-13) << "seed " << seed;
    EXPECT_LT((ad(V) * V).norm(), 1e-14);
  }
}

TEST(Geometry, adIsTheDerivativeOfAdAlongExp) {
  const double h = 1e-5;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Vector6 V = random_vector6(rng, 1.0);
    const Matrix6 fd = (Ad(se3_exp(h * V)) - Ad(se3_exp(-h * V))) / (2.0 * h);
    EXPECT_LT((fd - ad(V)).norm(), 1e-8) << "seed " << seed;
  }
}

// ---- Cayley map ---------------------------------------------------------------------------------

TEST(Geometry, CayIsTheMatrixCayleyTransform) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double scale : {1e-6, 0.1, 1.0, 5.0, 30.0}) {
      const Vector6 V = random_vector6(rng, scale);
      const Pose g = cay(V);
      const Matrix4 ref = reference_cayley(V);
      EXPECT_LT((g.matrix() - ref).norm(), 1e-13 * (1.0 + scale)) << "seed " << seed << " scale " << scale;
      EXPECT_TRUE(is_rotation(g.R, 1e-14));
      EXPECT_TRUE(cay_so3(V.head<3>()) == g.R);
    }
  }
}

TEST(Geometry, CayOfNegatedTwistIsTheInverse) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Vector6 V = random_vector6(rng, 3.0);
    EXPECT_LT(pose_distance(cay(-V), cay(V).inverse()), 1e-13) << "seed " << seed;
  }
}

TEST(Geometry, CayInvInvertsCay) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double scale : {0.0, 1e-9, 1e-3, 0.5, 2.0, 10.0}) {
      const Vector6 V = random_vector6(rng, scale);
      const Vector6 back = cay_inv(cay(V));
      EXPECT_LT((back - V).norm(), 1e-14 + 1e-13 * scale * scale) << "seed " << seed << " scale " << scale;
      EXPECT_LT((cay_so3_inv(cay_so3(V.head<3>())) - V.head<3>()).norm(), 1e-14 + 1e-13 * scale * scale);
    }
  }
}

TEST(Geometry, CayInvMatchesThePaperRotationFormula) {
  // The angular part must equal [-2 (I + R)^-1 (I - R)]^vee as printed after (8).
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Pose g = random_pose(rng, kPi - 0.05);
    const Matrix3 I = Matrix3::Identity();
    const Matrix3 M = -2.0 * (I + g.R).partialPivLu().solve(I - g.R);
    EXPECT_LT((cay_inv(g).head<3>() - vee(M)).norm(), 1e-10) << "seed " << seed;
    EXPECT_LT((M + M.transpose()).norm(), 1e-10);
    // The linear part is 2 (I + R)^-1 p.
    const Vector3 v = 2.0 * (I + g.R).partialPivLu().solve(g.p);
    EXPECT_LT((cay_inv(g).tail<3>() - v).norm(), 1e-10) << "seed " << seed;
  }
}

TEST(Geometry, CayOfCayInvIsIdentityOnPoses) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Pose g = random_pose(rng, kPi - 0.1, 20.0);
    EXPECT_LT(pose_distance(cay(cay_inv(g)), g), 1e-12) << "seed " << seed;
  }
  // Identity maps to the zero twist exactly.
  EXPECT_EQ(cay_inv(Pose::Identity()).norm(), 0.0);
}

TEST(Geometry, CayMinusExpIsThirdOrderMeasuredSlope) {
  // Fit log|cay(sV) - exp(sV)| = slope * log s + c over s in [1e-3, 0.3]; the paper claims
  // cay(V) = exp(V) + O(|V|^3), so the slope must be 3.
  std::vector<double> scales;
  for (int i = 0; i <= 10; ++i) scales.push_back(0.3 * std::pow(10.0, -0.25 * i));
  for (int seed = 0; seed < 50; ++seed) {
    std::mt19937 rng(seed);
    Vector6 V = random_vector6(rng, 1.0);
    V.normalize();
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(scales.size());
    for (double s : scales) {
      const double err = (cay(s * V).matrix() - se3_exp(s * V).matrix()).norm();
      ASSERT_GT(err, 0.0);
      const double x = std::log(s);
      const double y = std::log(err);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    EXPECT_GE(slope, 2.7) << "seed " << seed;
    EXPECT_LE(slope, 3.3) << "seed " << seed;
  }
}

// ---- dcay (19), dcay^-1 (20) --------------------------------------------------------------------

TEST(Geometry, DcayTimesDcayInvIsIdentity) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double scale : {0.0, 1e-6, 0.3, 2.0, 20.0}) {
      const Vector6 V = random_vector6(rng, scale);
      const double tol = 1e-14 * (1.0 + scale * scale);
      EXPECT_LT((dcay(V) * dcay_inv(V) - Matrix6::Identity()).norm(), tol) << "seed " << seed;
      EXPECT_LT((dcay_inv(V) * dcay(V) - Matrix6::Identity()).norm(), tol) << "seed " << seed;
    }
  }
  EXPECT_TRUE(dcay(Vector6::Zero()) == Matrix6::Identity());
  EXPECT_TRUE(dcay_inv(Vector6::Zero()) == Matrix6::Identity());
}

// Central difference of cay along dV at V, as a 4x4 matrix.
Matrix4 cay_directional_fd(const Vector6& V, const Vector6& dV, double h) {
  return (cay(V + h * dV).matrix() - cay(V - h * dV).matrix()) / (2.0 * h);
}

TEST(Geometry, DcayIsTheRightTrivializedDerivative) {
  // The convention documented in lie.hpp: d/ds cay(V + s dV) = hat6(dcay(V) dV) cay(V).
  const double h = 1e-5;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    for (double scale : {1e-3, 0.5, 2.0}) {
      const Vector6 V = random_vector6(rng, scale);
      const Vector6 dV = random_vector6(rng, 1.0);
      const Matrix4 fd = cay_directional_fd(V, dV, h);
      const Matrix4 right = hat6(dcay(V) * dV) * cay(V).matrix();
      EXPECT_LT((fd - right).norm(), 1e-8) << "seed " << seed << " scale " << scale;
      // Equivalently in left-trivialized form, with the sign of the argument flipped.
      const Matrix4 left = cay(V).matrix() * hat6(dcay(-V) * dV);
      EXPECT_LT((fd - left).norm(), 1e-8) << "seed " << seed << " scale " << scale;
      // dcay^-1 recovers the direction from the trivialized velocity.
      const Vector6 xi = vee6(fd * cay(-V).matrix());
      EXPECT_LT((dcay_inv(V) * xi - dV).norm(), 1e-8) << "seed " << seed << " scale " << scale;
    }
  }
}

TEST(Geometry, DcayIsNotTheLeftTrivializedDerivativeAtV) {
  // Guards the documented convention: cay(V) hat6(dcay(V) dV) is wrong once omega != 0.
  const double h = 1e-5;
  int mismatches = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Vector6 V = random_vector6(rng, 1.0);
    const Vector6 dV = random_vector6(rng, 1.0);
    const Matrix4 fd = cay_directional_fd(V, dV, h);
    const Matrix4 wrong = cay(V).matrix() * hat6(dcay(V) * dV);
    if ((fd - wrong).norm() > 1e-3) ++mismatches;
  }
  EXPECT_EQ(mismatches, kSeeds);
}

TEST(Geometry, LeftAndRightDcayAreRelatedByAd) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Vector6 V = random_vector6(rng, 2.0);
    EXPECT_LT((dcay(-V) - Ad(cay(-V)) * dcay(V)).norm(), 1e-13) << "seed " << seed;
  }
}

TEST(Geometry, CostGradientOfPaper17MatchesFiniteDifferences) {
  // L(g) = 1/2 |g - g_d|^2; its trivialized gradient (16) is dcay^-1(-Delta)^T Delta by (17)
  // (with Q = I), Delta = cay^-1(g_d^-1 g). This only holds with the right-trivialized dcay.
  const double h = 1e-6;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Pose g_d = random_pose(rng, 2.0);
    const Pose g = g_d * cay(random_vector6(rng, 1.0));
    const auto L = [&](const Pose& x) { return 0.5 * (x - g_d).squaredNorm(); };
    const Vector6 Delta = g - g_d;
    const Vector6 grad = dcay_inv(-Delta).transpose() * Delta;
    for (int i = 0; i < 6; ++i) {
      const Vector6 e = Vector6::Unit(i);
      const double fd = (L(g + h * e) - L(g - h * e)) / (2.0 * h);
      EXPECT_NEAR(fd, grad(i), 1e-7) << "seed " << seed << " i " << i;
    }
  }
}

// ---- Retract / lift (13), (14) ------------------------------------------------------------------

TEST(Geometry, RetractThenLiftRecoversTwist) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    const Pose g = random_pose(rng);
    for (double scale : {1e-8, 0.1, 1.0, 5.0}) {
      const Vector6 V = random_vector6(rng, scale);
      EXPECT_LT(((g + V) - g - V).norm(), 1e-12 * (1.0 + scale * scale)) << "seed " << seed;
      EXPECT_LT(pose_distance(g + V, g * cay(V)), 1e-15);
      EXPECT_LT(pose_distance(g - V, g * cay(-V)), 1e-15);
      EXPECT_LT(pose_distance((g + V) - V, g), 1e-12 * (1.0 + scale));
    }
    // And the lift then retract direction: g_a + (g_b - g_a) = g_b.
    const Pose h = g * random_pose(rng, kPi - 0.1);
    EXPECT_LT(pose_distance(g + (h - g), h), 1e-12) << "seed " << seed;
    EXPECT_LT((g - g).norm(), 1e-15);
  }
}

// ---- Quaternions --------------------------------------------------------------------------------

TEST(Geometry, QuaternionOrderIsWxyz) {
  const double t = 0.7;
  // (cos t/2, sin t/2, 0, 0) is a rotation by t about x; about y and z likewise.
  const Vector3 axes[3] = {Vector3::UnitX(), Vector3::UnitY(), Vector3::UnitZ()};
  for (int i = 0; i < 3; ++i) {
    double q[4] = {std::cos(t / 2), 0.0, 0.0, 0.0};
    q[1 + i] = std::sin(t / 2);
    const Matrix3 R = rotation_from_wxyz(q[0], q[1], q[2], q[3]);
    EXPECT_LT((R - so3_exp(t * axes[i])).norm(), 1e-15) << "axis " << i;
    const Eigen::Vector4d back = wxyz_from_rotation(R);
    EXPECT_LT((back - Eigen::Vector4d(q[0], q[1], q[2], q[3])).norm(), 1e-15) << "axis " << i;
  }
}

TEST(Geometry, QuaternionRoundTrips) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector4d q(n(rng), n(rng), n(rng), n(rng));
    const double scale = 0.1 + std::abs(n(rng)) * 3.0;  // not unit: must be normalized inside
    const Matrix3 R = rotation_from_wxyz(scale * q(0), scale * q(1), scale * q(2), scale * q(3));
    EXPECT_TRUE(is_rotation(R, 1e-14)) << "seed " << seed;
    q.normalize();
    if (q(0) < 0) q = -q;
    const Eigen::Vector4d back = wxyz_from_rotation(R);
    EXPECT_GE(back(0), 0.0);
    EXPECT_NEAR(back.norm(), 1.0, 1e-15);
    EXPECT_LT((back - q).norm(), 1e-14) << "seed " << seed;

    const Matrix3 S = random_rotation(rng);
    const Eigen::Vector4d s = wxyz_from_rotation(S);
    EXPECT_LT((rotation_from_wxyz(s(0), s(1), s(2), s(3)) - S).norm(), 1e-14) << "seed " << seed;
  }
}

}  // namespace
}  // namespace osprey::geometry
