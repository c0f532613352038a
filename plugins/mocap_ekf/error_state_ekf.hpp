// Error-state EKF of a rigid body from an IMU (propagation) and motion-capture poses (updates),
// with delayed measurements fused at their own time stamps.
//
// Nominal state: attitude R (base link to world), position p and velocity v of the base link
// origin in the world frame, gyro bias b_g and accelerometer bias b_a (IMU body frame = base link
// frame). Error state (15): dx = (dtheta, dp, dv, db_g, db_a), angular part first as in the
// paper's tangent ordering; the attitude error is right-trivialized (body frame):
// R = R_hat Exp(dtheta), as the state manifold's x (+) dx. Velocity is kept in the world frame
// because the IMU kinematics are linear there; the node converts it to the body-fixed nu = R^T v.
//
// Continuous model (w_m, f_m the measured angular rate and specific force):
//   R' = R hat(w_m - b_g - n_g),  p' = v,  v' = R (f_m - b_a - n_a) + g,  b_g' = n_bg,  b_a' = n_ba.
// Between two IMU samples the measurements are interpolated linearly (trapezoid), the attitude
// is advanced by the exponential map and the velocity by the midpoint attitude.
//
// Delayed measurements: every IMU sample and every motion-capture pose becomes an entry of a
// time-ordered timeline (a fixed-capacity ring) that stores the filter's posterior at that time.
// A pose stamped t_m, arriving late, is inserted at t_m (with the IMU measurement interpolated
// there) and the filter is replayed from that entry to the newest IMU sample. A pose newer than
// the newest IMU sample waits (pending) until the IMU covers it; one older than the oldest stored
// posterior is dropped (counted). Each pose is gated once, when first fused (chi-square on its
// 6-DoF innovation); replays repeat that decision, so counts stay exact.
//
// Nothing allocates after construction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "osprey/time.hpp"

namespace osprey::mocap_ekf {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
inline constexpr int kErrorSize = 15;
using Covariance = Eigen::Matrix<double, kErrorSize, kErrorSize>;

/// Offsets of the blocks of the error state.
namespace block {
inline constexpr int kAttitude = 0;
inline constexpr int kPosition = 3;
inline constexpr int kVelocity = 6;
inline constexpr int kGyroBias = 9;
inline constexpr int kAccelBias = 12;
}  // namespace block

/// Noise model and tuning, SI units. Densities are continuous-time (per sqrt(Hz)).
struct FilterParameters {
  double gravity = 9.81;                 ///< [m/s^2], along -z of the world
  double gyro_noise_density = 3e-4;      ///< [rad/s/sqrt(Hz)]
  double accel_noise_density = 2e-3;     ///< [m/s^2/sqrt(Hz)]
  double gyro_bias_random_walk = 2e-5;   ///< [rad/s^2/sqrt(Hz)]
  double accel_bias_random_walk = 3e-4;  ///< [m/s^3/sqrt(Hz)]
  double mocap_position_std = 1e-3;      ///< [m]
  double mocap_attitude_std = 5e-3;      ///< [rad]
  double initial_velocity_std = 0.5;     ///< [m/s]
  double initial_gyro_bias_std = 0.05;   ///< [rad/s]
  double initial_accel_bias_std = 0.3;   ///< [m/s^2]
  double gate_chi2 = 33.1;               ///< chi-square threshold on the 6-DoF innovation
  int reinit_after_rejections = 20;      ///< consecutive rejections that re-initialize the pose
  int history_length = 1024;             ///< timeline entries (IMU samples + poses) kept
  int max_pending = 64;                  ///< poses waiting for IMU coverage
};

struct NominalState {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
  Vector3 v = Vector3::Zero();
  Vector3 gyro_bias = Vector3::Zero();
  Vector3 accel_bias = Vector3::Zero();
};

/// Counters for the run summary.
struct FilterCounters {
  std::int64_t imu_received = 0;
  std::int64_t imu_rejected = 0;  ///< out of order or not finite
  std::int64_t mocap_received = 0;
  std::int64_t mocap_fused = 0;        ///< accepted by the gate (initializations included)
  std::int64_t mocap_outliers = 0;     ///< rejected by the gate
  std::int64_t mocap_too_old = 0;      ///< older than the stored history
  std::int64_t mocap_overflow = 0;     ///< dropped because too many waited for IMU coverage
  std::int64_t reinitializations = 0;  ///< pose reset after consecutive rejections
};

class ErrorStateEkf {
 public:
  explicit ErrorStateEkf(const FilterParameters& parameters);

  /// Appends an IMU sample (body-frame angular velocity and specific force). Samples must come in
  /// increasing time; others are counted and ignored. Returns whether it was used.
  bool add_imu(Time t, const Vector3& angular_velocity, const Vector3& specific_force);
  /// Queues a motion-capture pose of the base link (world frame) measured at `t`. It is fused by
  /// the next process() once the IMU covers `t`.
  void add_mocap(Time t, const Vector3& position, const Matrix3& rotation);
  /// Fuses every queued pose the IMU covers (initializing from the first one), replaying the
  /// timeline from the oldest one fused.
  void process();

  bool initialized() const { return initialized_; }
  /// Time and posterior of the newest timeline entry (valid when initialized()).
  Time time() const;
  const NominalState& state() const;
  const Covariance& covariance() const;
  /// The newest IMU sample, for extrapolating the output past time().
  const Vector3& latest_angular_velocity() const { return latest_gyro_; }
  const Vector3& latest_specific_force() const { return latest_accel_; }
  bool has_imu() const { return has_imu_; }
  Time latest_imu_time() const { return latest_imu_time_; }
  /// Stamp of the newest pose that was fused; meaningful once initialized().
  Time last_fused_mocap_time() const { return last_fused_; }
  /// Normalized innovation squared of the last gated pose.
  double last_nis() const { return last_nis_; }
  const FilterCounters& counters() const { return counters_; }

  /// Nominal-only propagation (no covariance) of `x` over dt with constant measurements.
  void extrapolate(const NominalState& x, const Vector3& angular_velocity, const Vector3& specific_force, double dt,
                   NominalState& out) const;

 private:
  enum class Kind : std::uint8_t { Imu, PosePending, PoseAccepted, PoseRejected, PoseReinitialize, PoseInitialize };

  struct Entry {
    Time t = 0;
    Kind kind = Kind::Imu;
    bool has_state = false;
    Vector3 gyro = Vector3::Zero();  ///< IMU measurement at t (measured or interpolated)
    Vector3 accel = Vector3::Zero();
    Vector3 pose_p = Vector3::Zero();  ///< the pose measurement, for pose entries
    Matrix3 pose_R = Matrix3::Identity();
    NominalState x;
    Covariance P = Covariance::Zero();
  };
  struct Pending {
    Time t = 0;
    Vector3 p = Vector3::Zero();
    Matrix3 R = Matrix3::Identity();
  };

  // Timeline ring: logical index 0 is the oldest entry.
  std::size_t size() const { return count_; }
  Entry& at(std::size_t i) { return ring_[(head_ + i) % ring_.size()]; }
  const Entry& at(std::size_t i) const { return ring_[(head_ + i) % ring_.size()]; }
  void drop_oldest();
  /// Opens a slot at logical index i (shifting newer entries), dropping the oldest when full.
  /// Returns the slot's index after the drop.
  std::size_t insert_slot(std::size_t i);

  void replay(std::size_t from);
  void propagate(const Entry& from, Entry& to) const;
  void initialize_at(Entry& e, bool keep_velocity_and_biases);
  /// Gates and fuses e's pose into e's state; returns the normalized innovation squared.
  double innovation(const Entry& e, Eigen::Matrix<double, 6, 1>& residual, Eigen::Matrix<double, 6, 6>& S) const;
  void fuse(Entry& e, const Eigen::Matrix<double, 6, 1>& residual, const Eigen::Matrix<double, 6, 6>& S) const;

  FilterParameters params_;
  Eigen::Matrix<double, 6, 6> measurement_covariance_;
  Covariance initial_covariance_;
  std::vector<Entry> ring_;
  std::size_t head_ = 0, count_ = 0;
  std::vector<Pending> pending_;  // sorted by time, capacity max_pending
  bool initialized_ = false;
  bool has_imu_ = false;
  Time latest_imu_time_ = 0;
  Vector3 latest_gyro_ = Vector3::Zero(), latest_accel_ = Vector3::Zero();
  Time last_fused_ = 0;
  double last_nis_ = 0.0;
  int consecutive_rejections_ = 0;
  FilterCounters counters_;
  NominalState neutral_;
  Covariance zero_covariance_ = Covariance::Zero();
};

}  // namespace osprey::mocap_ekf
