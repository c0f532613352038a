// The actuator commands sim_mujoco receives, checked and turned into the plant's inputs: a command
// with the wrong size or a non-finite entry is an error of its sender, reported with the names of
// the model's rotors or joints.
#pragma once

#include <string>
#include <vector>

#include "osprey/messages/actuators.hpp"
#include "plant.hpp"

namespace osprey::sim_mujoco {

/// Rotor speeds squared -> speed commands clamped into [min, max] of each rotor.
/// @throws std::runtime_error naming the field when the command does not fit the model.
void apply_rotor_command(const msg::RotorCommand& c, const std::vector<double>& rotor_min,
                         const std::vector<double>& rotor_max, const std::vector<std::string>& rotor_names,
                         PlantInputs& inputs);

/// Position mode (references, optional velocity and feedforward torque) or torque mode.
/// @throws std::runtime_error naming the field when the command does not fit the model.
void apply_joint_command(const msg::JointCommand& c, const std::vector<std::string>& joint_names, int n,
                         PlantInputs& inputs);

}  // namespace osprey::sim_mujoco
