#include "plant_messages.hpp"

#include "osprey/geometry/lie.hpp"
#include "osprey/state_view.hpp"

namespace osprey::sim_mujoco {

msg::MultibodyState truth_state(const Plant& plant, Time t) {
  msg::MultibodyState m;
  m.stamp = t;
  m.x.resize(flat_state_size(plant.num_joints()));
  plant.flat_state(m.x);
  return m;
}

msg::JointState joint_state(const Plant& plant, Time t) {
  const int n = plant.num_joints();
  msg::JointState m;
  m.stamp = t;
  m.position.resize(n);
  m.velocity.resize(n);
  plant.joint_positions(m.position);
  plant.joint_velocities(m.velocity);
  m.torque = plant.joint_torques();
  return m;
}

msg::GripperState gripper_state(const Plant& plant, Time t) {
  msg::GripperState m;
  m.stamp = t;
  m.opening = plant.gripper_opening();
  m.closed = plant.gripper_closed();
  m.held = plant.object_held();
  return m;
}

msg::Pose object_pose(const Plant& plant, Time t) {
  msg::Pose m;
  m.stamp = t;
  const geometry::Pose g = plant.object_pose();
  m.position = g.p;
  m.orientation = geometry::wxyz_from_rotation(g.R);
  return m;
}

msg::RotorState rotor_state(const Plant& plant, Time t) {
  msg::RotorState m;
  m.stamp = t;
  m.speeds = plant.rotor_speeds();
  return m;
}

}  // namespace osprey::sim_mujoco
