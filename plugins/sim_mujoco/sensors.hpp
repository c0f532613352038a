// The simulated vehicle's sensors: motion capture and IMU sampled on the physics grid at their own
// rates, with white noise, constant biases drawn once from the seed, and a latency before they are
// published; encoder noise on the joint state.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>

#include "noise.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/params.hpp"
#include "osprey/port.hpp"
#include "osprey/time.hpp"
#include "plant.hpp"

namespace osprey::sim_mujoco {

/// Random stream numbers (noise.hpp): fixed, so each source keeps its samples when others change.
enum Stream : std::uint64_t { kWind = 1, kRotorNoise, kMocap, kImuNoise, kImuBias, kJointNoise };

/// Messages held back until their stamp + latency, then published in order.
template <class T>
class DelayLine {
 public:
  void push(std::shared_ptr<T> message) { queue_.push_back(std::move(message)); }
  void publish_due(Time now, Time latency, OutputPort<T>& port) {
    while (!queue_.empty() && queue_.front()->stamp + latency <= now) {
      port.publish(std::shared_ptr<const T>(std::move(queue_.front())));
      queue_.pop_front();
    }
  }

 private:
  std::deque<std::shared_ptr<T>> queue_;
};

/// A sensor sampled at `rate_hz` on the physics grid: sample k is taken at the first physics
/// step at or after round(k * 1e9 / rate) ns.
class SampleClock {
 public:
  explicit SampleClock(double rate_hz = 1.0) : rate_(rate_hz) {}
  bool due(Time t) {
    if (t < next_) return false;
    // x + 0.5 truncated, not lround: the sample times stay bit-identical with the recorded runs.
    // NOLINTNEXTLINE(bugprone-incorrect-roundings)
    while (next_ <= t) next_ = static_cast<Time>(static_cast<double>(++k_) * (1e9 / rate_) + 0.5);
    return true;
  }

 private:
  double rate_;
  std::uint64_t k_ = 0;
  Time next_ = 0;
};

class Sensors {
 public:
  /// Rates, latencies, noise and biases from the node's parameters (mocap_*, imu_*, gyro_*,
  /// accel_*, joint_*_noise); the random streams from the node's seed.
  void configure(const Params& p, std::uint64_t seed);

  /// Due at physics time t (call once per physics step, in order).
  bool mocap_due(Time t) { return mocap_clock_.due(t); }
  bool imu_due(Time t) { return imu_clock_.due(t); }
  /// Samples the base pose with noise (queued for its latency).
  void sample_mocap(const Plant& plant, Time t);
  /// Samples gyro and accelerometer at the start of the step that began at t (queued).
  void sample_imu(const Plant& plant, Time t, double gravity);
  /// Adds the encoder noise to a joint state.
  void add_joint_noise(msg::JointState& m);
  /// Publishes the samples whose latency has passed at `now`.
  void publish_due(Time now, OutputPort<msg::Pose>& mocap, OutputPort<msg::Imu>& imu);

 private:
  std::optional<GaussianStream> mocap_rng_, imu_rng_, joint_rng_;
  SampleClock mocap_clock_, imu_clock_;
  Time mocap_latency_ = 0, imu_latency_ = 0;
  double mocap_position_noise_ = 0, mocap_orientation_noise_ = 0, gyro_noise_ = 0, accel_noise_ = 0;
  double joint_position_noise_ = 0, joint_velocity_noise_ = 0;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero(), accel_bias_ = Eigen::Vector3d::Zero();
  DelayLine<msg::Pose> mocap_queue_;
  DelayLine<msg::Imu> imu_queue_;
};

}  // namespace osprey::sim_mujoco
