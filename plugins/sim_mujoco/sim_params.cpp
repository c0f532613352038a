#include "sim_params.hpp"

#include <cmath>

#include "osprey/format.hpp"

namespace osprey::sim_mujoco {

PlantConfig plant_config(const Params& p, const multibody::RobotDescription& robot, const multibody::Model& model,
                         const std::vector<std::string>& joint_names) {
  const int n = model.num_joints();
  PlantConfig config;
  config.robot = robot;
  MjcfOptions& o = config.mjcf;
  o.timestep = p.get_double("timestep");
  o.gravity = p.get_double("gravity");
  o.mismatch.mass_scale = p.get_double("mass_scale");
  o.mismatch.inertia_scale = p.get_double("inertia_scale");
  o.mismatch.base_com_offset = vector3(p, "base_com_offset");
  o.mismatch.thrust_scale = p.get_double("thrust_scale");
  o.mismatch.moment_scale = p.get_double("moment_scale");
  o.scene.ground = p.get_bool("ground");
  o.scene.object = p.get_bool("object");
  o.scene.object_mass = p.get_double("object_mass");
  o.scene.object_size = vector3(p, "object_size");
  o.scene.grasp_offset = vector3(p, "grasp_offset");
  o.scene.stand_position = vector3(p, "stand_position");
  o.scene.place_position = vector3(p, "place_position");
  const std::vector<double> stand = p.get_doubles("stand_size");
  o.scene.stand_size = Eigen::Vector2d(stand[0], stand[1]);
  for (const char* name : {"stand_position", "place_position"})
    if (vector3(p, name).z() < 0) reject(p, name, "the top face must be at z >= 0 (z = 0: on the ground)");
  o.propeller_radius = p.get_double("propeller_radius");
  o.joint_damping = p.get_double("joint_damping");
  o.joint_armature = p.get_double("joint_armature");
  config.motor_time_constant = p.get_double("motor_time_constant");
  config.servos.kp = per_joint(p, "servo_kp", n, joint_names);
  config.servos.ki = per_joint(p, "servo_ki", n, joint_names);
  config.servos.kd = per_joint(p, "servo_kd", n, joint_names);
  config.servos.torque_limit = model.control_upper_bound().tail(n);
  config.grasp_tolerance = p.get_double("grasp_tolerance");
  config.gripper_travel_time = p.get_double("gripper_travel_time");
  config.max_velocity = p.get_double("max_velocity");
  return config;
}

StepTiming step_timing(const Params& p, double rate_hz) {
  const double timestep = p.get_double("timestep");
  StepTiming out;
  out.dt_ns = from_seconds(timestep);
  if (std::abs(static_cast<double>(out.dt_ns) - timestep * 1e9) > 1e-6 * timestep * 1e9 || out.dt_ns <= 0)
    reject(p, "timestep", "must be a whole number of nanoseconds, got " + format_significant(timestep) + " s");
  const double rate = rate_hz;  // the node's rate
  if (!(rate > 0)) reject(p, "timestep", "the node needs a positive rate");
  const double period = 1e9 / rate;
  out.period = static_cast<Time>(std::llround(period));
  if (std::abs(period - static_cast<double>(out.period)) > 1e-6 || out.period % out.dt_ns != 0) {
    reject(p, "timestep",
           "the node's rate " + format_significant(rate) + " Hz (period " + format_significant(period) +
               " ns) is not a whole number of physics steps of " + format_significant(timestep) +
               " s; use a rate that divides " + format_significant(1.0 / timestep) +
               " Hz (e.g. 1000, 500, 250, 200, 100 Hz at 1 ms) or another timestep");
  }
  for (const char* name : {"mocap_rate", "imu_rate"})
    if (p.get_double(name) > 1.0 / timestep + 1e-9)
      reject(p, name,
             "at most 1 / timestep = " + format_significant(1.0 / timestep) + " Hz, got " +
                 format_significant(p.get_double(name)));
  return out;
}

}  // namespace osprey::sim_mujoco
