#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim_params.hpp"

namespace osprey::sim_mujoco {

void apply_rotor_command(const msg::RotorCommand& c, const std::vector<double>& rotor_min,
                         const std::vector<double>& rotor_max, const std::vector<std::string>& rotor_names,
                         PlantInputs& inputs) {
  const int nr = static_cast<int>(rotor_min.size());
  if (c.speeds_squared.size() != nr)
    throw std::runtime_error("rotor_command: speeds_squared has " + std::to_string(c.speeds_squared.size()) +
                             " entries, the model has " + std::to_string(nr) + " rotors (" + join_names(rotor_names) +
                             ")");
  for (int k = 0; k < nr; ++k) {
    const double s = c.speeds_squared[k];
    if (!std::isfinite(s))
      throw std::runtime_error("rotor_command: speeds_squared[" + std::to_string(k) + "] is not finite");
    const std::size_t ku = static_cast<std::size_t>(k);
    inputs.rotor_speed_command[k] = std::clamp(std::sqrt(std::max(0.0, s)), rotor_min[ku], rotor_max[ku]);
  }
}

void apply_joint_command(const msg::JointCommand& c, const std::vector<std::string>& joint_names, int n,
                         PlantInputs& inputs) {
  using Mode = msg::JointControlMode;
  auto check = [&](const Eigen::VectorXd& v, const char* field, bool required) {
    if (v.size() == 0 && !required) return false;
    if (v.size() != n)
      throw std::runtime_error(std::string("joint_command: ") + field + " has " + std::to_string(v.size()) +
                               " entries, the model has " + std::to_string(n) + " joints (" + join_names(joint_names) +
                               ")" + (required ? "" : "; leave it empty for zero"));
    for (int j = 0; j < n; ++j)
      if (!std::isfinite(v[j]))
        throw std::runtime_error(std::string("joint_command: ") + field + "[" + std::to_string(j) + "] is not finite");
    return true;
  };
  if (c.mode == Mode::kTorque) {
    check(c.torque, "torque", true);
    inputs.joint_mode = Mode::kTorque;
    inputs.joint_torque = c.torque;
  } else if (c.mode == Mode::kPosition) {
    check(c.position, "position", true);
    inputs.joint_mode = Mode::kPosition;
    inputs.joint_position = c.position;
    if (check(c.velocity, "velocity", false))
      inputs.joint_velocity = c.velocity;
    else
      inputs.joint_velocity.setZero(n);
    if (check(c.torque, "torque", false))
      inputs.joint_torque = c.torque;
    else
      inputs.joint_torque.setZero(n);
  } else {
    throw std::runtime_error("joint_command: mode " + std::to_string(static_cast<std::int32_t>(c.mode)) +
                             " is neither position (0) nor torque (1)");
  }
}

}  // namespace osprey::sim_mujoco
