// Motive's up axis and osprey's world frame (DESIGN.md: world z up; x forward, y left): the one
// place NatNet's axes become osprey's, for positions and orientations, both ways.
//
// Motive streams Y-up by default (x, y up, z; right-handed). Its Z-up setting, and osprey, use
// (x, -z_yup, y_yup): the rotation C = Rx(+90 deg),
//
//       [1 0  0]
//   C = [0 0 -1]      p_osprey = C p_motive,   R_osprey = C R_motive C^T.
//       [0 1  0]
//
// A quaternion q = (w, v) of R becomes (w, C v): the same angle about the mapped axis. So a body
// yawed about Motive's Y (up) is yawed about osprey's z, and a roll about x stays a roll about x.
// (Converting the position only and leaving the quaternion in Y-up, as some ROS drivers did, gives
// an attitude about the wrong axes; tests/unit/natnet_up_axis_test.cpp checks the quaternion.)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string_view>

#include "osprey/natnet/protocol.hpp"

namespace osprey::natnet {

enum class UpAxis { Y, Z };

/// "y" or "z"; false otherwise.
inline bool parse_up_axis(std::string_view text, UpAxis& out) {
  if (text == "y" || text == "Y") {
    out = UpAxis::Y;
    return true;
  }
  if (text == "z" || text == "Z") {
    out = UpAxis::Z;
    return true;
  }
  return false;
}

/// A position of the stream (up axis `up`) in osprey's world.
inline Eigen::Vector3d to_world(UpAxis up, const Eigen::Vector3d& p) {
  if (up == UpAxis::Z) return p;
  return {p.x(), -p.z(), p.y()};
}
/// A world position in the stream's axes (the emulator's side).
inline Eigen::Vector3d from_world(UpAxis up, const Eigen::Vector3d& p) {
  if (up == UpAxis::Z) return p;
  return {p.x(), p.z(), -p.y()};
}
/// An orientation (w, x, y, z) of the stream in osprey's world: C q C^T.
inline Eigen::Vector4d to_world(UpAxis up, const Eigen::Vector4d& q) {
  const Eigen::Vector3d v = to_world(up, Eigen::Vector3d(q[1], q[2], q[3]));
  return {q[0], v.x(), v.y(), v.z()};
}
inline Eigen::Vector4d from_world(UpAxis up, const Eigen::Vector4d& q) {
  const Eigen::Vector3d v = from_world(up, Eigen::Vector3d(q[1], q[2], q[3]));
  return {q[0], v.x(), v.y(), v.z()};
}

/// A rigid body's pose in osprey's world: position [m], orientation (w, x, y, z) normalized with
/// w >= 0 (msg::Pose's convention). A zero quaternion (Motive's for an untracked body) stays
/// the identity.
struct WorldPose {
  Eigen::Vector3d position;
  Eigen::Vector4d orientation;
};
inline WorldPose to_world(UpAxis up, const RigidBody& b) {
  WorldPose out;
  out.position = to_world(up, Eigen::Vector3d(b.position[0], b.position[1], b.position[2]));
  Eigen::Vector4d q(b.orientation[3], b.orientation[0], b.orientation[1], b.orientation[2]);  // qw first
  const double n = q.norm();
  if (!(n > 1e-9))
    q = Eigen::Vector4d(1, 0, 0, 0);
  else
    q /= n;
  if (q[0] < 0) q = -q;
  out.orientation = to_world(up, q);
  return out;
}
/// A world pose as a rigid body of the stream (the emulator's side): qx qy qz qw.
inline void from_world(UpAxis up, const Eigen::Vector3d& position, const Eigen::Vector4d& orientation, RigidBody& b) {
  const Eigen::Vector3d p = from_world(up, position);
  const Eigen::Vector4d q = from_world(up, orientation);
  for (int i = 0; i < 3; ++i) b.position[static_cast<std::size_t>(i)] = static_cast<float>(p[i]);
  b.orientation = {static_cast<float>(q[1]), static_cast<float>(q[2]), static_cast<float>(q[3]),
                   static_cast<float>(q[0])};
}

}  // namespace osprey::natnet
