// Named parts of the flat state of a floating-base model (osprey::msg::MultibodyState::x, the x of
// osprey::DynamicsModel), instead of offsets written by hand:
//   x = (p[3], quaternion (w, x, y, z)[4], r[n], omega[3], nu[3], r_dot[n]),  size 13 + 2n,
// p and the quaternion the pose of the base link frame in the world, r the joint positions, and
// v = (omega, nu, r_dot) the velocities, (omega, nu) body-fixed, ordered as the paper orders the
// tangent (§II). A view holds an Eigen::Ref: it copies nothing and writes through to x.
//
//   osprey::ConstStateView s(msg.x);          // read
//   const Eigen::Vector3d p = s.position();
//   osprey::StateView out(x);                 // write
//   out.joints() = r;  out.velocity().setZero();
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <type_traits>
#include <utility>

#include "osprey/check.hpp"

namespace osprey {

/// Size of the flat state of a floating-base model with `joints` joints: 13 + 2 joints.
constexpr Eigen::Index flat_state_size(Eigen::Index joints) { return 13 + 2 * joints; }

/// True if `size` is the size of a flat state (13 + 2n, n >= 0).
constexpr bool is_flat_state_size(Eigen::Index size) { return size >= 13 && (size - 13) % 2 == 0; }

/// The view; use StateView (writable) or ConstStateView (read-only) below.
template <class Vector>
class BasicStateView {
 public:
  /// A view of `x` (a vector, a Map or a contiguous segment of one); its size must be 13 + 2n
  /// (OSPREY_DEMAND: callers check a message's size first). A read-only view of an expression that
  /// is not contiguous memory holds a copy of it.
  // The requires-clause keeps the copy and move constructors: not the overload the check fears.
  template <class VectorLike>
  // NOLINTNEXTLINE(bugprone-forwarding-reference-overload)
  requires(!std::is_same_v<std::remove_cvref_t<VectorLike>, BasicStateView>) explicit BasicStateView(VectorLike&& x)
      : x_(std::forward<VectorLike>(x)), n_((x_.size() - 13) / 2) {
    OSPREY_DEMAND(is_flat_state_size(x_.size()), "a flat state has 13 + 2n entries, got " + std::to_string(x_.size()));
  }

  /// Number of joints n.
  Eigen::Index num_joints() const { return n_; }
  /// The whole of x.
  const Vector& x() const { return x_; }

  /// Base position p in the world [m].
  auto position() const { return x_.template segment<3>(0); }
  auto position() { return x_.template segment<3>(0); }
  /// Base orientation as a quaternion, in the order (w, x, y, z).
  auto quaternion() const { return x_.template segment<4>(3); }
  auto quaternion() { return x_.template segment<4>(3); }
  /// The same quaternion as an Eigen::Quaterniond (a copy, as stored: not normalized).
  Eigen::Quaterniond orientation() const { return Eigen::Quaterniond(x_[3], x_[4], x_[5], x_[6]); }
  /// The base attitude R (world from base) of the normalized quaternion: the same operations, so
  /// the same bits, as osprey::geometry::rotation_from_wxyz.
  Eigen::Matrix3d rotation() const { return orientation().normalized().toRotationMatrix(); }
  /// Joint positions r [rad or m], in the model's joint order.
  auto joints() const { return x_.segment(7, n_); }
  auto joints() { return x_.segment(7, n_); }
  /// The configuration q = (p, quaternion, r).
  auto configuration() const { return x_.head(7 + n_); }
  auto configuration() { return x_.head(7 + n_); }
  /// Body-fixed angular velocity omega of the base [rad/s].
  auto angular_velocity() const { return x_.template segment<3>(7 + n_); }
  auto angular_velocity() { return x_.template segment<3>(7 + n_); }
  /// Body-fixed linear velocity nu of the base [m/s].
  auto linear_velocity() const { return x_.template segment<3>(10 + n_); }
  auto linear_velocity() { return x_.template segment<3>(10 + n_); }
  /// The base twist V = (omega, nu), body-fixed.
  auto twist() const { return x_.template segment<6>(7 + n_); }
  auto twist() { return x_.template segment<6>(7 + n_); }
  /// Joint velocities r_dot.
  auto joint_velocities() const { return x_.segment(13 + n_, n_); }
  auto joint_velocities() { return x_.segment(13 + n_, n_); }
  /// All velocities v = (omega, nu, r_dot).
  auto velocity() const { return x_.tail(6 + n_); }
  auto velocity() { return x_.tail(6 + n_); }

 private:
  Vector x_;
  Eigen::Index n_;
};

/// A writable view of a flat state (writes go to the viewed vector).
using StateView = BasicStateView<Eigen::Ref<Eigen::VectorXd>>;
/// A read-only view of a flat state.
using ConstStateView = BasicStateView<Eigen::Ref<const Eigen::VectorXd>>;

}  // namespace osprey
