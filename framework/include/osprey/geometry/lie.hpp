// SO(3) and SE(3) with the Cayley map, as in the paper §II-III.
//
// Conventions (shared by every plugin):
//  - A twist V in R^6 is ordered (omega, nu): angular part first, then linear, both body-fixed.
//  - A pose g = (R, p) is stored as Eigen::Isometry3d-free plain types: a rotation matrix and a
//    position vector, bundled in Pose.
//  - Equation numbers refer to ../shared/paper/aerial-pick-and-place-nmpc.txt.
//
// Everything here is allocation-free (fixed-size Eigen types) and may be used in hot loops.
#pragma once

#include <Eigen/Core>

namespace osprey::geometry {

using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix4 = Eigen::Matrix4d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// A rigid transform g = (R, p) in SE(3).
struct Pose {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();

  static Pose Identity() { return {}; }
  /// The 4x4 homogeneous matrix of the paper's §II.
  Matrix4 matrix() const;
  /// g^-1 = (R^T, -R^T p).
  Pose inverse() const;
  /// Group product g * h.
  Pose operator*(const Pose& h) const;
  /// Action on a point: R x + p.
  Vector3 operator*(const Vector3& x) const { return R * x + p; }
};

// ---- SO(3) ----------------------------------------------------------------------------------

/// hat: R^3 -> so(3), the skew matrix with hat(a) b = a x b (the paper's (1), with its typo fixed).
Matrix3 hat(const Vector3& w);
/// vee: so(3) -> R^3, inverse of hat (reads the skew part; no symmetry check).
Vector3 vee(const Matrix3& W);
/// exp on SO(3) (Rodrigues), numerically safe near zero.
Matrix3 so3_exp(const Vector3& w);
/// log on SO(3), numerically safe near zero and near pi.
Vector3 so3_log(const Matrix3& R);
/// Rotation angle of R in [0, pi]; lets callers of cay_inv detect poses near angle pi.
double so3_angle(const Matrix3& R);

// ---- SE(3) ----------------------------------------------------------------------------------

/// hat: R^6 -> se(3), V = (omega, nu) -> [hat(omega) nu; 0 0].
Matrix4 hat6(const Vector6& V);
/// vee: se(3) -> R^6, inverse of hat6.
Vector6 vee6(const Matrix4& X);
/// Adjoint Ad_g, mapping body twists of h to body twists of g h^-1 ...: Ad_g V = (g hat(V) g^-1)^vee.
/// In (omega, nu) order: [R 0; hat(p) R  R].
Matrix6 Ad(const Pose& g);
/// adjoint ad_V, with ad_V W = [hat(V), hat(W)]^vee. In (omega, nu) order: [hat(w) 0; hat(v) hat(w)].
Matrix6 ad(const Vector6& V);
/// exp on SE(3).
Pose se3_exp(const Vector6& V);
/// log on SE(3), inverse of se3_exp.
Vector6 se3_log(const Pose& g);

/// The Cayley map cay: R^6 -> SE(3), paper (8): cay(V) = (I - hat6(V)/2)^-1 (I + hat6(V)/2).
///
/// The rotation block is exactly (8). The translation block is (I - hat(w)/2)^-1 nu
///   = (4 nu + 2 w x nu + w (w . nu)) / (4 + |w|^2),
/// i.e. (8) as printed plus the term w w^T nu / (4 + |w|^2). The printed block drops that term,
/// and then neither (19) (under any trivialization) nor the printed cay^-1 matches it; with the
/// term, (19), (20), cay^-1 and cay(-V) = cay(V)^-1 all hold exactly (see geometry_test.cpp).
Pose cay(const Vector6& V);
/// The Cayley map on SO(3): R^3 -> SO(3) (the rotation block of (8)).
Matrix3 cay_so3(const Vector3& w);
/// Inverse of cay_so3: w = 2 vee(R - R^T) / (1 + tr R) = 2 tan(theta/2) axis; requires R != -I.
Vector3 cay_so3_inv(const Matrix3& R);
/// The inverse Cayley map cay^-1: SE(3) -> R^6 (paper, after (8)); requires R != -I (rotation
/// angle < pi). Near angle pi the result grows without bound; callers that can meet such poses
/// must check so3_angle first.
/// The linear part is 2 (I + R)^-1 p = (I - hat(w)/2) p: the paper prints (I + R)^-1 p, which
/// is off by a factor 2 for the cay of (8) (it would return nu/2).
Vector6 cay_inv(const Pose& g);
/// The trivialized Cayley derivative dcay(V), paper (19).
///
/// Convention: (19) is the RIGHT-trivialized derivative,
///   d/ds cay(V + s dV)|_{s=0} = hat6(dcay(V) dV) cay(V).
/// The left-trivialized one is obtained by flipping the sign of the argument,
///   d/ds cay(V + s dV)|_{s=0} = cay(V) hat6(dcay(-V) dV),
/// because cay(-V) = cay(V)^-1 gives dcay(-V) = Ad(cay(-V)) dcay(V). The left form
/// cay(V) hat6(dcay(V) dV) does NOT hold for (19). This is also what makes the paper's cost
/// gradient (17) right: differentiating Delta(s) = cay^-1(g_d^-1 g cay(s V)) needs the
/// left-trivialized inverse at Delta, i.e. dcay^-1(-Delta).
Matrix6 dcay(const Vector6& V);
/// Its inverse dcay^-1(V), paper (20); same (right) trivialization as dcay.
Matrix6 dcay_inv(const Vector6& V);

// ---- The paper's overloaded operators (13), (14) --------------------------------------------

/// Retract: g + V = g cay(V) (14).
Pose retract(const Pose& g, const Vector6& V);
/// Lift: g_b - g_a = cay^-1(g_a^-1 g_b) (13).
Vector6 lift(const Pose& g_b, const Pose& g_a);

inline Pose operator+(const Pose& g, const Vector6& V) { return retract(g, V); }
inline Pose operator-(const Pose& g, const Vector6& V) { return retract(g, -V); }
inline Vector6 operator-(const Pose& g_b, const Pose& g_a) { return lift(g_b, g_a); }

// ---- Quaternions ------------------------------------------------------------------------------

/// Rotation matrix from a quaternion given as (w, x, y, z); the quaternion is normalized first.
Matrix3 rotation_from_wxyz(double w, double x, double y, double z);
/// The heading (z-y-x Euler yaw, rotation about the world's third axis) of a quaternion
/// (w, x, y, z) [rad, in (-pi, pi]]: in ENU about z up, in NED about z down.
double yaw_from_wxyz(const Eigen::Vector4d& q);
/// Unit quaternion (w, x, y, z) with w >= 0 from a rotation matrix.
Eigen::Vector4d wxyz_from_rotation(const Matrix3& R);

}  // namespace osprey::geometry
