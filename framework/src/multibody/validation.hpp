// Checks of a robot description, shared by the URDF loader and the Model constructor. Internal
// header.
#pragma once

#include <string>

#include "osprey/multibody/description.hpp"

namespace osprey::multibody::detail {

/// Empty if `inertia` is physically valid; else what is wrong with it: negative or non-finite mass,
/// rotational inertia not symmetric, not positive definite (for positive mass), violating the
/// triangle inequality J_a + J_b >= J_c of its principal moments, or non-zero for zero mass.
std::string inertia_problem(const InertiaDescription& inertia);

/// Empty if R is a rotation matrix (orthonormal, det +1, to 1e-6); else what is wrong.
std::string rotation_problem(const Eigen::Matrix3d& R);

/// "<source>: " (the file it came from), or "robot description '<name>': " without one.
std::string where(const RobotDescription& d);

/// Throws ModelError(where(d) + message).
[[noreturn]] void fail(const RobotDescription& d, const std::string& message);

/// Checks every body, joint, rotor and frame of `d` and returns the index of its tip frame in
/// d.frames. @throws ModelError naming the first problem (and the nearest frame name for an
/// unknown tip link).
int validate_description(const RobotDescription& d);

}  // namespace osprey::multibody::detail
