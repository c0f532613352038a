// Loading a RobotDescription from a URDF file and a model YAML file.
//
// Model YAML (paths relative to the YAML file):
//
//   name: quadrotor_arm            # optional, defaults to the URDF robot name
//   urdf: quadrotor_arm.urdf       # required
//   base_link: base_link           # required; must be the root link of the URDF tree
//   tip_link: gripper_tip          # required; any link (fixed-jointed links included)
//   rotor_defaults:                # optional; any rotor key, used where a rotor omits it
//     axis: [0, 0, 1]
//     thrust_constant: 1.4e-5      # k_t [N/(rad/s)^2]
//     moment_constant: 2.3e-7      # k_m [N m/(rad/s)^2]
//     min_speed: 0                 # [rad/s]
//     max_speed: 1070              # [rad/s]
//   rotors:                        # required; order = order of the controls u
//     - {name: front, position: [0.25, 0, 0], spin: 1}
//   joint_torque_limits:           # optional per joint; else the URDF <limit effort> if > 0
//     joint_1: 2.5
//   thrust_curve:                  # optional: PX4's thrust model of the rotors
//     thr_mdl_fac: 0.3             # PX4 THR_MDL_FAC in [0, 1] (default 0, linear); u = 1 is max_speed
//
// Every error is a ModelError whose message starts with "file:line:column:" (YAML) or "file:"
// (URDF), says what was expected and, for a wrong name, suggests the nearest valid one.
#pragma once

#include <filesystem>
#include <string>

#include "osprey/multibody/description.hpp"

namespace osprey::multibody {

/// Reads the tree of a URDF file rooted at `base_link`. Fixed joints are merged into the parent
/// body (mass properties combined, the link kept as a frame); revolute, continuous and prismatic
/// joints become bodies, in depth-first order. Rotors and the tip frame are left empty.
/// @throws ModelError on a missing or malformed file, an unsupported joint type (floating,
///         planar), a bad inertia (negative mass, not symmetric positive definite, violating the
///         triangle inequality), or a base link that is missing or not the root.
RobotDescription load_urdf(const std::filesystem::path& urdf_file, const std::string& base_link);

/// Reads a model YAML file (format above) and the URDF it names.
/// @throws ModelError on any problem in either file.
RobotDescription load_model(const std::filesystem::path& yaml_file);

/// Adds a point mass `mass` [kg] at the origin of frame `frame` to the body that frame is fixed to
/// (a held payload at the gripper tip): mass, centre of mass and rotational inertia are combined
/// by the parallel-axis theorem. Throws ModelError for an unknown frame or a negative mass.
void add_point_mass(RobotDescription& description, const std::string& frame, double mass);

/// The candidate closest to `name` by edit distance (empty if there are no candidates); used for
/// "did you mean" suggestions.
std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace osprey::multibody
