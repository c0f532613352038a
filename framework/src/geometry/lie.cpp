// SO(3) / SE(3) geometry with the Cayley map, paper §II-III. See lie.hpp for conventions.
//
// Everything works on fixed-size Eigen types so nothing here touches the heap; the functions are
// called inside the NMPC inner loops.
#include "osprey/geometry/lie.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace osprey::geometry {

namespace {

// Below this angle the closed-form coefficients lose digits to cancellation (1 - cos, x - sin)
// or divide 0 by 0; their Taylor series truncated after theta^6 are exact to double precision
// there (the first dropped term is < 1e-21).
constexpr double kSmallAngle = 1e-2;

// Past cos(theta) < this, sin(theta) is small enough that recovering the axis as
// vee(R - R^T) / (2 sin) loses digits; the symmetric part of R is used instead.
constexpr double kNearPiCos = -0.8;

// sin(t)/t.
double sinc(double t) {
  if (t < kSmallAngle) {
    const double t2 = t * t;
    return 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0));
  }
  return std::sin(t) / t;
}

// (1 - cos t)/t^2, written with the half angle so there is no cancellation for moderate t.
double one_minus_cos_over_t2(double t) {
  if (t < kSmallAngle) {
    const double t2 = t * t;
    return 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0));
  }
  const double s = std::sin(0.5 * t);
  return 2.0 * s * s / (t * t);
}

// (t - sin t)/t^3.
double t_minus_sin_over_t3(double t) {
  if (t < kSmallAngle) {
    const double t2 = t * t;
    return 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0));
  }
  return (t - std::sin(t)) / (t * t * t);
}

// (1 - (t/2) cot(t/2)) / t^2: the hat(w)^2 coefficient of the inverse SE(3) left Jacobian.
// Finite on [0, pi] (value 1/pi^2 at pi), which is all se3_log needs.
double inv_jacobian_coeff(double t) {
  if (t < kSmallAngle) {
    const double t2 = t * t;
    return 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0 + t2 * t2 * t2 / 1209600.0;
  }
  const double h = 0.5 * t;
  return (1.0 - h * std::cos(h) / std::sin(h)) / (t * t);
}

// Left Jacobian of SO(3): the translation of se3_exp is J(w) nu.
Matrix3 so3_left_jacobian(const Vector3& w) {
  const double t = w.norm();
  const Matrix3 W = hat(w);
  return Matrix3::Identity() + one_minus_cos_over_t2(t) * W + t_minus_sin_over_t3(t) * W * W;
}

}  // namespace

// ---- Pose ---------------------------------------------------------------------------------------

Matrix4 Pose::matrix() const {
  Matrix4 m = Matrix4::Identity();
  m.topLeftCorner<3, 3>() = R;
  m.topRightCorner<3, 1>() = p;
  return m;
}

Pose Pose::inverse() const {
  Pose g;
  g.R = R.transpose();
  g.p = -(g.R * p);
  return g;
}

Pose Pose::operator*(const Pose& h) const {
  Pose g;
  g.R = R * h.R;
  g.p = R * h.p + p;
  return g;
}

// ---- SO(3) --------------------------------------------------------------------------------------

Matrix3 hat(const Vector3& w) {
  Matrix3 W;
  W << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return W;
}

Vector3 vee(const Matrix3& W) {
  // Averaging both off-diagonal entries reads the skew part, so a slightly non-skew input (e.g.
  // R - I for a nearly-identity R) still yields the best skew fit.
  return 0.5 * Vector3(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
}

Matrix3 so3_exp(const Vector3& w) {
  const double t = w.norm();
  const Matrix3 W = hat(w);
  return Matrix3::Identity() + sinc(t) * W + one_minus_cos_over_t2(t) * W * W;
}

double so3_angle(const Matrix3& R) {
  // atan2 of (sin, cos) keeps full precision at both ends, unlike acos((tr R - 1)/2).
  const double s = vee(R).norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c);
}

Vector3 so3_log(const Matrix3& R) {
  const Vector3 s = vee(R);  // sin(theta) * axis
  const double c = 0.5 * (R.trace() - 1.0);
  const double sin_t = s.norm();
  const double t = std::atan2(sin_t, c);

  if (c > kNearPiCos) {
    // theta / sin(theta), via sinc so the theta -> 0 limit is handled by its Taylor branch.
    return s / sinc(t);
  }

  // Near pi: (R + R^T)/2 = c I + (1 - c) a a^T with 1 - c >= 1.8, so a a^T is well conditioned.
  // Take the column with the largest diagonal (>= 1/3) to avoid dividing by a small component.
  const Matrix3 aat = (0.5 * (R + R.transpose()) - c * Matrix3::Identity()) / (1.0 - c);
  Eigen::Index k = 0;
  aat.diagonal().maxCoeff(&k);
  Vector3 a = aat.col(k) / std::sqrt(std::max(aat(k, k), 0.0));
  a.normalize();
  // a a^T fixes the axis only up to sign; the skew part still carries the sign unless theta is
  // exactly pi, where both signs are the same rotation.
  if (a.dot(s) < 0.0) a = -a;
  return t * a;
}

// ---- SE(3) --------------------------------------------------------------------------------------

Matrix4 hat6(const Vector6& V) {
  Matrix4 X = Matrix4::Zero();
  X.topLeftCorner<3, 3>() = hat(V.head<3>());
  X.topRightCorner<3, 1>() = V.tail<3>();
  return X;
}

Vector6 vee6(const Matrix4& X) {
  Vector6 V;
  V.head<3>() = vee(X.topLeftCorner<3, 3>());
  V.tail<3>() = X.topRightCorner<3, 1>();
  return V;
}

Matrix6 Ad(const Pose& g) {
  Matrix6 A = Matrix6::Zero();
  A.topLeftCorner<3, 3>() = g.R;
  A.bottomLeftCorner<3, 3>() = hat(g.p) * g.R;
  A.bottomRightCorner<3, 3>() = g.R;
  return A;
}

Matrix6 ad(const Vector6& V) {
  const Matrix3 W = hat(V.head<3>());
  Matrix6 A = Matrix6::Zero();
  A.topLeftCorner<3, 3>() = W;
  A.bottomLeftCorner<3, 3>() = hat(V.tail<3>());
  A.bottomRightCorner<3, 3>() = W;
  return A;
}

Pose se3_exp(const Vector6& V) {
  const Vector3 w = V.head<3>();
  Pose g;
  g.R = so3_exp(w);
  g.p = so3_left_jacobian(w) * V.tail<3>();
  return g;
}

Vector6 se3_log(const Pose& g) {
  const Vector3 w = so3_log(g.R);
  const double t = w.norm();
  const Matrix3 W = hat(w);
  // Closed-form inverse of the left Jacobian, cheaper and better conditioned than inverting it.
  const Matrix3 J_inv = Matrix3::Identity() - 0.5 * W + inv_jacobian_coeff(t) * W * W;
  Vector6 V;
  V.head<3>() = w;
  V.tail<3>() = J_inv * g.p;
  return V;
}

// ---- Cayley map, paper (8), cay^-1, (19), (20) --------------------------------------------------

Matrix3 cay_so3(const Vector3& w) {
  // Paper (8), rotation block. Rational in w, so no small-angle branch is needed.
  const Matrix3 W = hat(w);
  return Matrix3::Identity() + (4.0 / (4.0 + w.squaredNorm())) * (W + 0.5 * W * W);
}

Vector3 cay_so3_inv(const Matrix3& R) {
  // Equal to [-2 (I + R)^-1 (I - R)]^vee for a rotation, without a 3x3 solve: for R = cay(w),
  // R - R^T = 8 hat(w) / (4 + |w|^2) and 1 + tr R = 16 / (4 + |w|^2).
  return 4.0 * vee(R) / (1.0 + R.trace());
}

Pose cay(const Vector6& V) {
  const Vector3 w = V.head<3>();
  const Vector3 nu = V.tail<3>();
  Pose g;
  g.R = cay_so3(w);
  // (I - hat(w)/2)^-1 nu, the translation of the matrix Cayley transform; see lie.hpp for why
  // this, not the printed block of (8), is the map that (19), (20) and cay^-1 belong to.
  g.p = (4.0 * nu + 2.0 * w.cross(nu) + w.dot(nu) * w) / (4.0 + w.squaredNorm());
  return g;
}

Vector6 cay_inv(const Pose& g) {
  Vector6 V;
  const Vector3 w = cay_so3_inv(g.R);
  V.head<3>() = w;
  // 2 (I + R)^-1 p; for R = cay(w), I + R = 2 (I - hat(w)/2)^-1, so this is (I - hat(w)/2) p.
  V.tail<3>() = g.p - 0.5 * w.cross(g.p);
  return V;
}

Matrix6 dcay(const Vector6& V) {
  // Paper (19).
  const Vector3 w = V.head<3>();
  const Matrix3 W = hat(w);
  const Matrix3 I = Matrix3::Identity();
  const double k = 1.0 / (4.0 + w.squaredNorm());
  Matrix6 D = Matrix6::Zero();
  D.topLeftCorner<3, 3>() = 2.0 * k * (2.0 * I + W);
  D.bottomLeftCorner<3, 3>() = k * hat(V.tail<3>()) * (2.0 * I + W);
  D.bottomRightCorner<3, 3>() = I + k * (2.0 * W + W * W);
  return D;
}

Matrix6 dcay_inv(const Vector6& V) {
  // Paper (20).
  const Vector3 w = V.head<3>();
  const Matrix3 I_minus_half_W = Matrix3::Identity() - 0.5 * hat(w);
  Matrix6 D = Matrix6::Zero();
  D.topLeftCorner<3, 3>() = I_minus_half_W + 0.25 * w * w.transpose();
  D.bottomLeftCorner<3, 3>() = -0.5 * I_minus_half_W * hat(V.tail<3>());
  D.bottomRightCorner<3, 3>() = I_minus_half_W;
  return D;
}

// ---- Retract / lift, paper (13), (14) -----------------------------------------------------------

Pose retract(const Pose& g, const Vector6& V) { return g * cay(V); }

Vector6 lift(const Pose& g_b, const Pose& g_a) { return cay_inv(g_a.inverse() * g_b); }

// ---- Quaternions --------------------------------------------------------------------------------

Matrix3 rotation_from_wxyz(double w, double x, double y, double z) {
  // Eigen's constructor takes (w, x, y, z) too, but its storage is (x, y, z, w); going through
  // the named constructor keeps the order explicit.
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
}

double yaw_from_wxyz(const Eigen::Vector4d& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

Eigen::Vector4d wxyz_from_rotation(const Matrix3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  // q and -q are the same rotation; w >= 0 makes the output unique (except at w == 0).
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

}  // namespace osprey::geometry
