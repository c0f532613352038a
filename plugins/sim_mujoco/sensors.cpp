#include "sensors.hpp"

#include "osprey/geometry/lie.hpp"

namespace osprey::sim_mujoco {

void Sensors::configure(const Params& p, std::uint64_t seed) {
  mocap_clock_ = SampleClock(p.get_double("mocap_rate"));
  imu_clock_ = SampleClock(p.get_double("imu_rate"));
  mocap_latency_ = from_seconds(p.get_double("mocap_latency"));
  imu_latency_ = from_seconds(p.get_double("imu_latency"));
  mocap_position_noise_ = p.get_double("mocap_position_noise");
  mocap_orientation_noise_ = p.get_double("mocap_orientation_noise");
  gyro_noise_ = p.get_double("gyro_noise");
  accel_noise_ = p.get_double("accel_noise");
  joint_position_noise_ = p.get_double("joint_position_noise");
  joint_velocity_noise_ = p.get_double("joint_velocity_noise");
  mocap_rng_.emplace(seed, kMocap);
  imu_rng_.emplace(seed, kImuNoise);
  joint_rng_.emplace(seed, kJointNoise);
  GaussianStream bias(seed, kImuBias);
  gyro_bias_ = bias.vector3(p.get_double("gyro_bias"));
  accel_bias_ = bias.vector3(p.get_double("accel_bias"));
}

void Sensors::sample_mocap(const Plant& plant, Time t) {
  const geometry::Pose g = plant.base_pose();
  auto m = std::make_shared<msg::Pose>();
  m->stamp = t;
  m->position = g.p + mocap_rng_->vector3(mocap_position_noise_);
  const Eigen::Vector3d dtheta = mocap_rng_->vector3(mocap_orientation_noise_);
  m->orientation = geometry::wxyz_from_rotation(g.R * geometry::so3_exp(dtheta));
  mocap_queue_.push(std::move(m));
}

void Sensors::sample_imu(const Plant& plant, Time t, double gravity) {
  const Plant::StepStart& s = plant.last_step_start();
  auto m = std::make_shared<msg::Imu>();
  m->stamp = t;
  m->angular_velocity = s.omega_body + gyro_bias_ + imu_rng_->vector3(gyro_noise_);
  const Eigen::Vector3d specific_force = s.acceleration_world + Eigen::Vector3d(0, 0, gravity);
  m->linear_acceleration = s.R.transpose() * specific_force + accel_bias_ + imu_rng_->vector3(accel_noise_);
  imu_queue_.push(std::move(m));
}

void Sensors::add_joint_noise(msg::JointState& m) {
  for (Eigen::Index j = 0; j < m.position.size(); ++j) {
    m.position[j] += (*joint_rng_)(joint_position_noise_);
    m.velocity[j] += (*joint_rng_)(joint_velocity_noise_);
  }
}

void Sensors::publish_due(Time now, OutputPort<msg::Pose>& mocap, OutputPort<msg::Imu>& imu) {
  mocap_queue_.publish_due(now, mocap_latency_, mocap);
  imu_queue_.publish_due(now, imu_latency_, imu);
}

}  // namespace osprey::sim_mujoco
