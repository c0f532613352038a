// Robot description: plain data for a floating-base tree of rigid bodies plus rotors.
//
// This is what a loader produces (see loader.hpp) and what Model (model.hpp) is built from; it can
// also be filled in by hand. Nothing here is validated until a Model is built from it.
//
// Conventions: SI units, angles in radians. Every body has a link frame; inertial quantities and
// joint axes are expressed in the body's own link frame. Equation numbers refer to
// shared/paper/aerial-pick-and-place-nmpc.txt.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "osprey/geometry/lie.hpp"

namespace osprey::multibody {

/// The joint that attaches a body to its parent. Fixed joints do not appear: loaders merge
/// fixed-jointed links into their parent body (see FrameDescription).
enum class JointType {
  kRevolute,   ///< rotation about `axis`; r is an angle [rad], the input a torque [N m]
  kPrismatic,  ///< translation along `axis`; r is a length [m], the input a force [N]
};

/// Mass properties of one body, all in its link frame.
struct InertiaDescription {
  double mass = 0.0;                                     ///< [kg], >= 0
  Eigen::Vector3d com = Eigen::Vector3d::Zero();         ///< centre of mass [m]
  Eigen::Matrix3d rotational = Eigen::Matrix3d::Zero();  ///< about the COM [kg m^2], SPD if mass > 0
};

/// One rigid body of the tree. bodies[0] is the floating base; every other body hangs from a
/// 1-DoF joint on its parent, and its parent comes earlier in RobotDescription::bodies.
struct BodyDescription {
  std::string name;  ///< link name (also a frame name)
  int parent = -1;   ///< index into RobotDescription::bodies; -1 for the base only
  std::string joint_name;
  JointType joint_type = JointType::kRevolute;
  /// Pose of this body's link frame in the parent's link frame when the joint is at zero.
  geometry::Pose joint_origin;
  /// Unit joint axis in this body's link frame (URDF convention: the joint frame is the child
  /// link frame).
  Eigen::Vector3d joint_axis = Eigen::Vector3d::UnitZ();
  double position_lower = -std::numeric_limits<double>::infinity();  ///< [rad] or [m]
  double position_upper = std::numeric_limits<double>::infinity();   ///< [rad] or [m]
  double velocity_limit = std::numeric_limits<double>::infinity();   ///< [rad/s] or [m/s]
  double effort_limit = 0.0;  ///< torque [N m] / force [N] limit of the joint actuator, > 0
  InertiaDescription inertia;
};

/// A named frame rigidly attached to a body: every URDF link gets one (links merged through fixed
/// joints are reachable only as frames).
struct FrameDescription {
  std::string name;
  int body = 0;              ///< index into RobotDescription::bodies
  geometry::Pose placement;  ///< pose of the frame in the body's link frame
};

/// A rotor fixed to the base body. Its thrust is k_t * Omega^2 along `axis`, its drag (reaction)
/// moment on the base is spin * k_m * Omega^2 along `axis`.
struct RotorDescription {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< rotor hub in the base link frame [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     ///< unit thrust direction, base link frame
  /// +1 or -1: the sign of the reaction moment about `axis`. A propeller turning clockwise seen
  /// from the tip of `axis` (angular velocity along -axis) pushes the body along +axis: spin = +1.
  int spin = 1;
  double thrust_constant = 0.0;  ///< k_t [N/(rad/s)^2]
  double moment_constant = 0.0;  ///< k_m [N m/(rad/s)^2]
  double min_speed = 0.0;        ///< [rad/s]
  double max_speed = 0.0;        ///< [rad/s]
};

/// A complete robot: bodies (a tree in topological order), frames, rotors and the tip frame.
struct RobotDescription {
  std::string name;
  std::string source;  ///< file(s) it was loaded from, used in error messages; may be empty
  std::vector<BodyDescription> bodies;
  std::vector<FrameDescription> frames;
  std::vector<RotorDescription> rotors;
  std::string tip_frame;  ///< name of the gripper tip frame; must be one of `frames`
  /// PX4's thrust curve factor THR_MDL_FAC, f in [0, 1]: a rotor commanded to the normalised
  /// throttle u in [0, 1] gives the fraction (1 - f) u + f u^2 of its thrust at max_speed
  /// (osprey/multibody/thrust_curve.hpp). 0, PX4's default, is a linear curve.
  double thrust_curve_factor = 0.0;
};

}  // namespace osprey::multibody
