// Reading sim_mujoco's parameters: rejections at the parameter's file:line, 3-vectors and the
// per-joint lists (one value for all joints or one per joint), the names in the messages, and the
// plant's configuration (physics, mismatch, scene, servos, gripper).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "osprey/multibody/model.hpp"
#include "osprey/params.hpp"
#include "osprey/time.hpp"
#include "osprey/value.hpp"
#include "plant.hpp"

namespace osprey::sim_mujoco {

/// "a, b, c".
inline std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// Rejects parameter `name` (its file, line and column come from the graph).
[[noreturn]] inline void reject(const Params& p, const std::string& name, const std::string& what) {
  throw InputError(p.where(name), "parameter '" + name + "': " + what);
}

inline Eigen::Vector3d vector3(const Params& p, const char* name) {
  const std::vector<double> v = p.get_doubles(name);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

/// A per-joint list of n: one value for every joint, or one per joint (`joint_names` for the message).
inline Eigen::VectorXd per_joint(const Params& p, const char* name, int n,
                                 const std::vector<std::string>& joint_names) {
  const std::vector<double> v = p.get_doubles(name);
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v[0]);
  if (static_cast<int>(v.size()) != n)
    reject(p, name,
           "expected 1 value (for every joint) or " + std::to_string(n) +
               " (one per joint: " + join_names(joint_names) + "), got " + std::to_string(v.size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

/// The physics step and the node's period, in ns.
struct StepTiming {
  Time dt_ns = 0;
  Time period = 0;
};

/// The timing of parameter `timestep` at node rate `rate_hz`: both whole numbers of nanoseconds,
/// the period a whole number of steps, the sensor rates at most one sample per step.
StepTiming step_timing(const Params& p, double rate_hz);

/// The plant of `robot` (validated as `model`) with the node's physics, mismatch, scene, servo and
/// gripper parameters; rejects a stand or pad below the ground.
PlantConfig plant_config(const Params& p, const multibody::RobotDescription& robot, const multibody::Model& model,
                         const std::vector<std::string>& joint_names);

}  // namespace osprey::sim_mujoco
