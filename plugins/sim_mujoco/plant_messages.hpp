// The simulated plant's state as the messages sim_mujoco publishes at its node rate (ground truth,
// before any sensor noise).
#pragma once

#include "osprey/messages/actuators.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/time.hpp"
#include "plant.hpp"

namespace osprey::sim_mujoco {

/// The flat state x = (p, quat wxyz, r, omega, nu, r_dot) of the base link.
msg::MultibodyState truth_state(const Plant& plant, Time t);
/// Joint positions, velocities and applied torques.
msg::JointState joint_state(const Plant& plant, Time t);
/// Opening, closed, held.
msg::GripperState gripper_state(const Plant& plant, Time t);
/// The object's body frame (its centre); only for a plant with an object.
msg::Pose object_pose(const Plant& plant, Time t);
/// Actual rotor speeds.
msg::RotorState rotor_state(const Plant& plant, Time t);

}  // namespace osprey::sim_mujoco
