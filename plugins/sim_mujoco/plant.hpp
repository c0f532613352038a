// The simulated plant: MuJoCo physics of the robot and scene of mjcf.hpp, plus what MuJoCo does
// not model: rotor speed dynamics, the servos' own PID loops, the gripper's grasp logic.
//
// Deterministic: no randomness inside (noise and wind come in through PlantInputs), no clock.
// MuJoCo stays behind this header (pimpl).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <stdexcept>
#include <string>

#include "mjcf.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/multibody/description.hpp"

namespace osprey::sim_mujoco {

/// The plant could not be built (MuJoCo refused the generated model) or cannot do what was asked.
class PlantError : public std::runtime_error {
 public:
  explicit PlantError(const std::string& message) : std::runtime_error(message) {}
};

struct ServoGains {
  Eigen::VectorXd kp;            ///< [N m/rad], one per joint
  Eigen::VectorXd ki;            ///< [N m/(rad s)]
  Eigen::VectorXd kd;            ///< [N m s/rad]
  Eigen::VectorXd torque_limit;  ///< [N m], > 0
};

struct PlantConfig {
  multibody::RobotDescription robot;
  MjcfOptions mjcf;
  double motor_time_constant = 0.02;  ///< first-order lag of every rotor's speed [s]; 0: none
  ServoGains servos;
  double grasp_tolerance = 0.02;     ///< tip to grasp point distance that grasps [m]
  double gripper_travel_time = 0.2;  ///< full open <-> closed stroke [s]; 0: instantaneous
  double max_velocity = 1e3;         ///< any |qvel| above this is divergence [m/s, rad/s]
};

/// Inputs held constant over one physics step.
struct PlantInputs {
  Eigen::VectorXd rotor_speed_command;  ///< [rad/s], within each rotor's limits
  Eigen::VectorXd rotor_gain;           ///< multiplies each rotor's thrust and drag (noise); 1 = nominal
  msg::JointControlMode joint_mode = msg::JointControlMode::kPosition;
  Eigen::VectorXd joint_position;  ///< references (position mode), size n
  Eigen::VectorXd joint_velocity;  ///< references (position mode), size n
  Eigen::VectorXd joint_torque;    ///< feedforward (position mode) or the torque (torque mode), size n
  bool gripper_close = false;
  Eigen::Vector3d base_force = Eigen::Vector3d::Zero();  ///< world frame, at the base's COM (wind) [N]
};

/// Rotor speeds and joint torques that hold the plant still at its current configuration.
struct HoverSolution {
  Eigen::VectorXd rotor_speeds;   ///< [rad/s]
  Eigen::VectorXd joint_torques;  ///< [N m]
};

class Plant {
 public:
  /// Generates the MJCF, loads it through MuJoCo's VFS, and puts the robot at the neutral pose.
  /// @throws PlantError with MuJoCo's message and the model's source if compilation fails.
  explicit Plant(PlantConfig config);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  const std::string& mjcf() const;
  const Mjcf& mjcf_info() const;
  int num_rotors() const;
  int num_joints() const;
  double timestep() const;

  /// Base pose, joint positions (size n) and rotor speeds (size rotors); zero velocities.
  void set_state(const geometry::Pose& base, const Eigen::VectorXd& r, const Eigen::VectorXd& rotor_speeds);
  /// Rotor speeds and joint torques that hold the current configuration still (MuJoCo's inverse
  /// dynamics at zero velocity and acceleration, solved for the rotor thrusts).
  /// @throws PlantError if the rotors cannot produce the needed wrench.
  HoverSolution hover() const;

  /// One physics step. Returns false when the physics diverged (non-finite or runaway state,
  /// MuJoCo warnings); error() says how. After a false return the plant must not be stepped.
  bool step(const PlantInputs& inputs);
  const std::string& error() const;

  // ---- the current state (after the last step) ----------------------------------------------
  double time() const;  ///< physics time since set_state [s]
  geometry::Pose base_pose() const;
  Eigen::Vector3d base_velocity_world() const;         ///< of the base link origin [m/s]
  Eigen::Vector3d base_angular_velocity_body() const;  ///< [rad/s]
  /// x = (p, quat wxyz, r, omega, nu, r_dot), osprey's flat state (msg::MultibodyState).
  void flat_state(Eigen::Ref<Eigen::VectorXd> x) const;
  void joint_positions(Eigen::Ref<Eigen::VectorXd> r) const;
  void joint_velocities(Eigen::Ref<Eigen::VectorXd> rdot) const;
  const Eigen::VectorXd& joint_torques() const;  ///< applied in the last step
  const Eigen::VectorXd& rotor_speeds() const;   ///< [rad/s]
  Eigen::Vector3d tip_position() const;

  /// At the start of the last step: the base link's orientation, body rates and the world
  /// acceleration of its origin under that step's inputs (what an IMU samples at that time).
  struct StepStart {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();
    Eigen::Vector3d acceleration_world = Eigen::Vector3d::Zero();
  };
  const StepStart& last_step_start() const;

  // ---- gripper and object -------------------------------------------------------------------
  bool has_object() const;
  double gripper_opening() const;  ///< 1 open, 0 closed
  bool gripper_closed() const;
  bool weld_active() const;
  /// The weld is active and the object's grasp point is within the grasp tolerance of the tip.
  bool object_held() const;
  int grasps() const;  ///< how many times the weld was activated
  geometry::Pose object_pose() const;
  Eigen::Vector3d grasp_point() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace osprey::sim_mujoco
