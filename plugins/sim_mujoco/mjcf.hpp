// MJCF text for the simulated plant: the robot of a RobotDescription (the same URDF + rotor YAML
// the dynamics models load) plus the grasping scene, generated in memory for MuJoCo's VFS.
//
// What the text contains (names are the ones Plant looks up):
//  - the robot: the base body with a free joint (kBaseJoint), every other body with a hinge or
//    slide joint named as in the URDF, mass properties from the description (after the mismatch
//    scalings), rotors as sites (rotor_site(i)) driven by site motors whose 6-D gear turns the
//    control (thrust [N]) into thrust along the rotor axis and drag moment about it, joint motors
//    (joint_actuator(name)), the gripper tip as a site (kTipSite);
//  - the scene: ground plane, a stand and a drop-off pad (static boxes), the object (a box with a
//    free joint, kObjectBody) with its grasp point as a site (kGraspSite), and an inactive weld
//    (kGraspWeld) between the tip's body and the object.
// Collisions are explicit <pair>s only: robot with ground, stand and pad; object with ground,
// stand and pad. The robot never collides with itself or with the object (the weld holds it).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "osprey/multibody/description.hpp"

namespace osprey::sim_mujoco {

inline constexpr const char* kBaseJoint = "osprey_base_free";
inline constexpr const char* kTipSite = "osprey_tip";
inline constexpr const char* kObjectBody = "osprey_object";
inline constexpr const char* kObjectJoint = "osprey_object_free";
inline constexpr const char* kGraspSite = "osprey_grasp_point";
inline constexpr const char* kGraspWeld = "osprey_grasp_weld";
/// MuJoCo refuses moving bodies without mass; massless links get this much [kg] (negligible next
/// to any real link, well above MuJoCo's mjMINVAL) and a matching minimum inertia.
inline constexpr double kMinimumBodyMass = 1e-6;
std::string rotor_site(std::size_t rotor);
std::string rotor_actuator(std::size_t rotor);
std::string joint_actuator(const std::string& joint);

/// Mass-property mismatch of the simulated robot against its description.
struct Mismatch {
  double mass_scale = 1.0;     ///< every robot body's mass (and, with it, its inertia tensor)
  double inertia_scale = 1.0;  ///< every robot body's rotational inertia, on top of mass_scale
  Eigen::Vector3d base_com_offset = Eigen::Vector3d::Zero();  ///< added to the base's COM [m]
  double thrust_scale = 1.0;                                  ///< k_t of every rotor
  double moment_scale = 1.0;                                  ///< k_m of every rotor
};

/// The grasping scene around the robot.
struct Scene {
  bool ground = true;                                               ///< ground plane at z = 0
  bool object = true;                                               ///< object, stand and drop-off pad
  double object_mass = 0.1;                                         ///< [kg]
  Eigen::Vector3d object_size = Eigen::Vector3d(0.05, 0.05, 0.06);  ///< box side lengths [m]
  Eigen::Vector3d grasp_offset = Eigen::Vector3d::Zero();  ///< grasp point from the object centre, object axes [m]
  /// Top-face centre of the stand the object starts on [m]; z = 0: no stand, on the ground.
  Eigen::Vector3d stand_position = Eigen::Vector3d(0.0, 0.0, 0.87);
  /// Top-face centre of the drop-off pad [m]; z = 0: no pad, the drop-off is on the ground.
  Eigen::Vector3d place_position = Eigen::Vector3d(1.5, 0.0, 0.87);
  Eigen::Vector2d stand_size = Eigen::Vector2d(0.2, 0.2);  ///< top-face side lengths of stand and pad [m]
};

struct MjcfOptions {
  double timestep = 1e-3;  ///< [s]
  double gravity = 9.81;   ///< along -z [m/s^2]
  Mismatch mismatch;
  Scene scene;
  double propeller_radius = 0.127;  ///< rotor disc geoms (contact and display only) [m]
  double joint_damping = 0.0;       ///< viscous joint damping [N m s/rad]
  double joint_armature = 0.0;      ///< reflected rotor inertia of the servos [kg m^2]
};

struct Mjcf {
  std::string xml;
  /// Links without mass that got MuJoCo's minimum (MuJoCo needs mass on every moving body).
  std::vector<std::string> massless_bodies;
  /// Name of the MuJoCo body that carries the tip frame (the weld's first body).
  std::string tip_body;
};

/// Generates the MJCF. The description must be valid (multibody::Model accepts it).
/// @throws std::invalid_argument if a robot name collides with a generated name.
Mjcf generate_mjcf(const multibody::RobotDescription& robot, const MjcfOptions& options);

}  // namespace osprey::sim_mujoco
