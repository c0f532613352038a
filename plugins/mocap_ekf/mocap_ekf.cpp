// mocap_ekf: the vehicle's state from motion capture and an IMU (error-state EKF, see
// error_state_ekf.hpp), plus the arm's joint states, as the flat multibody state x.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "error_state_ekf.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"

namespace osprey::mocap_ekf {
namespace {

namespace mb = osprey::multibody;

/// Layout of the `diagnostics` output.
constexpr int kDiagnosticsSize = 15 + 3 + 3 + 2;

class MocapEkf final : public osprey::Estimator {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mocap_ekf";
    d.version = "1.0.0";
    d.description =
        "Error-state EKF on SO(3) x R^3 (pose, world velocity, gyro and accelerometer biases) fusing delayed "
        "motion-capture poses at their stamps with IMU propagation; joint states passed through; publishes the "
        "flat multibody state x";
    d.default_rate_hz = 250.0;
    d.params = {
        ParamSpec::path("model").describe("model YAML (URDF + rotors): gives the joint count and neutral joint angles"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("gravity magnitude along -z [m/s^2]"),
        ParamSpec::real("gyro_noise_density", 3e-4).range(1e-8, 1).describe("gyro white noise [rad/s/sqrt(Hz)]"),
        ParamSpec::real("accel_noise_density", 2e-3)
            .range(1e-7, 10)
            .describe("accelerometer white noise [m/s^2/sqrt(Hz)]"),
        ParamSpec::real("gyro_bias_random_walk", 2e-5).range(0, 1).describe("gyro bias random walk [rad/s^2/sqrt(Hz)]"),
        ParamSpec::real("accel_bias_random_walk", 3e-4)
            .range(0, 10)
            .describe("accelerometer bias random walk [m/s^3/sqrt(Hz)]"),
        ParamSpec::real("mocap_position_std", 1e-3).range(1e-7, 1).describe("motion-capture position noise [m]"),
        ParamSpec::real("mocap_attitude_std", 5e-3).range(1e-7, 1).describe("motion-capture attitude noise [rad]"),
        ParamSpec::real("initial_velocity_std", 0.5)
            .range(1e-6, 100)
            .describe("velocity uncertainty at initialization [m/s]"),
        ParamSpec::real("initial_gyro_bias_std", 0.05)
            .range(1e-8, 10)
            .describe("gyro bias uncertainty at initialization [rad/s]"),
        ParamSpec::real("initial_accel_bias_std", 0.3)
            .range(1e-8, 100)
            .describe("accelerometer bias uncertainty at initialization [m/s^2]"),
        ParamSpec::real("gate_chi2", 33.1)
            .range(1, 1e12)
            .describe("outlier gate on the pose innovation's chi-square, 6 DoF (33.1: 1e-5 of good poses rejected; "
                      "22.46: 1e-3)"),
        ParamSpec::integer("reinit_after_rejections", 20)
            .range(1, 1e6)
            .describe("consecutive gate rejections after which the pose is re-initialized from motion capture"),
        ParamSpec::real("stale_timeout_s", 0.25)
            .range(1e-3, 60)
            .describe("output valid=false when no pose was fused (or no IMU / joint sample came) for this long [s]"),
        ParamSpec::integer("history_length", 1024)
            .range(16, 1e6)
            .describe("timeline entries (IMU samples + poses) kept for delayed poses; must cover latency x (IMU + "
                      "mocap rate)"),
        ParamSpec::real("joint_lowpass_hz", 0.0)
            .range(0, 1e4)
            .describe("first-order low-pass cutoff on joint positions and velocities [Hz]; 0 passes them through"),
    };
    d.reports = {
        {"imu_received", "IMU samples received"},
        {"imu_dropped", "IMU samples dropped by the input queue"},
        {"mocap_dropped", "mocap poses dropped by the input queue"},
        {"imu_rejected", "IMU samples rejected as malformed"},
        {"mocap_received", "mocap poses received"},
        {"mocap_malformed", "mocap poses rejected as malformed"},
        {"mocap_fused", "mocap poses fused"},
        {"mocap_outliers", "mocap poses rejected by the innovation gate"},
        {"mocap_too_old", "mocap poses older than the kept IMU history"},
        {"mocap_overflow", "mocap poses that overflowed the pending queue"},
        {"reinitializations", "filter reinitializations"},
        {"joints_rejected", "joint states rejected as malformed"},
        {"stale_steps", "steps without a fresh measurement"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    model_.emplace(mb::model_from_param(p));
    n_ = model_->num_joints();
    FilterParameters f;
    f.gravity = p.get_double("gravity");
    f.gyro_noise_density = p.get_double("gyro_noise_density");
    f.accel_noise_density = p.get_double("accel_noise_density");
    f.gyro_bias_random_walk = p.get_double("gyro_bias_random_walk");
    f.accel_bias_random_walk = p.get_double("accel_bias_random_walk");
    f.mocap_position_std = p.get_double("mocap_position_std");
    f.mocap_attitude_std = p.get_double("mocap_attitude_std");
    f.initial_velocity_std = p.get_double("initial_velocity_std");
    f.initial_gyro_bias_std = p.get_double("initial_gyro_bias_std");
    f.initial_accel_bias_std = p.get_double("initial_accel_bias_std");
    f.gate_chi2 = p.get_double("gate_chi2");
    f.reinit_after_rejections = static_cast<int>(p.get_int("reinit_after_rejections"));
    f.history_length = static_cast<int>(p.get_int("history_length"));
    ekf_.emplace(f);
    stale_timeout_ = osprey::from_seconds(p.get_double("stale_timeout_s"));
    joint_cutoff_hz_ = p.get_double("joint_lowpass_hz");

    const mb::State neutral = model_->neutral_state();
    r_ = neutral.r;
    r_dot_ = Eigen::VectorXd::Zero(n_);
    last_joint_position_ = r_;
    osprey::msg::MultibodyState proto;
    proto.x.setZero(osprey::flat_state_size(n_));
    state_pool_.emplace(proto);
    osprey::msg::Vector diag;
    diag.data.assign(kDiagnosticsSize, 0.0);
    diagnostics_pool_.emplace(diag);
  }

  void DoActivate() override {
    if (n_ > 0 && !joints_.connected())
      log().info("input 'joints' is not connected: publishing the neutral joint angles and zero joint rates");
    // Every IMU sample matters (they are integrated); a queue of one drops all but the newest
    // sample of each step when the IMU is faster than the node.
    if (imu_.depth() < 4)
      log().warn(
          "input 'imu' has queue depth " + std::to_string(imu_.depth()) +
          ": IMU samples beyond it per step are dropped (reported as imu_dropped); give the connection a depth of "
          "at least IMU rate / node rate + 1");
  }

  void DoStep(osprey::Time t) override {
    ErrorStateEkf& ekf = *ekf_;
    while (auto m = imu_.take()) {
      ekf.add_imu(m->stamp, m->angular_velocity, m->linear_acceleration);
    }
    while (auto m = mocap_.take()) read_mocap(*m);
    ekf.process();
    while (auto m = joints_.take()) read_joints(*m);
    if (!ekf.initialized() || !ekf.has_imu()) return;

    const bool pose_fresh = t - ekf.last_fused_mocap_time() <= stale_timeout_;
    const bool imu_fresh = t - ekf.latest_imu_time() <= stale_timeout_;
    const bool joints_fresh =
        n_ == 0 || !joints_.connected() || (have_joints_ && t - last_joint_stamp_ <= stale_timeout_);
    const bool valid = pose_fresh && imu_fresh && joints_fresh;
    if (!valid) ++stale_steps_;
    if (valid != was_valid_) {
      if (valid) {
        log().info("state valid");
      } else {
        log().warn(std::string("state stale: ") + (pose_fresh ? "" : "no motion-capture pose fused; ") +
                   (imu_fresh ? "" : "no IMU sample; ") + (joints_fresh ? "" : "no joint state; ") +
                   "within stale_timeout_s");
      }
      was_valid_ = valid;
    }

    // Extrapolate the newest posterior to the step time with the newest IMU sample.
    const double dt = std::clamp(osprey::to_seconds(t - ekf.time()), 0.0, osprey::to_seconds(stale_timeout_));
    ekf.extrapolate(ekf.state(), ekf.latest_angular_velocity(), ekf.latest_specific_force(), dt, output_);
    const Vector3 omega = ekf.latest_angular_velocity() - output_.gyro_bias;
    const Vector3 nu = output_.R.transpose() * output_.v;
    const Eigen::Vector4d q = osprey::geometry::wxyz_from_rotation(output_.R);

    std::shared_ptr<osprey::msg::MultibodyState> out = state_pool_->acquire();
    out->stamp = t;
    out->valid = valid;
    osprey::StateView x(out->x);
    x.position() = output_.p;
    x.quaternion() = q;
    x.joints() = r_;
    x.angular_velocity() = omega;
    x.linear_velocity() = nu;
    x.joint_velocities() = r_dot_;
    state_.publish(std::shared_ptr<const osprey::msg::MultibodyState>(std::move(out)));

    std::shared_ptr<osprey::msg::Vector> diag = diagnostics_pool_->acquire();
    diag->stamp = t;
    double* dd = diag->data.data();
    const Covariance& P = ekf.covariance();
    for (int i = 0; i < kErrorSize; ++i) dd[i] = std::sqrt(std::max(0.0, P(i, i)));
    for (int i = 0; i < 3; ++i) dd[15 + i] = output_.gyro_bias[i];
    for (int i = 0; i < 3; ++i) dd[18 + i] = output_.accel_bias[i];
    dd[21] = ekf.last_nis();
    dd[22] = osprey::to_seconds(t - ekf.last_fused_mocap_time());
    diagnostics_.publish(std::shared_ptr<const osprey::msg::Vector>(std::move(diag)));
  }

  void DoDeactivate() override {
    const FilterCounters& c = ekf_->counters();
    auto report = [&](const char* key, std::int64_t value) { context().report(key, osprey::Value::from_int(value)); };
    report("imu_received", c.imu_received);
    report("imu_dropped", static_cast<std::int64_t>(imu_.dropped()));
    report("mocap_dropped", static_cast<std::int64_t>(mocap_.dropped()));
    report("imu_rejected", c.imu_rejected);
    report("mocap_received", c.mocap_received);
    report("mocap_malformed", mocap_malformed_);
    report("mocap_fused", c.mocap_fused);
    report("mocap_outliers", c.mocap_outliers);
    report("mocap_too_old", c.mocap_too_old);
    report("mocap_overflow", c.mocap_overflow);
    report("reinitializations", c.reinitializations);
    report("joints_rejected", joints_rejected_);
    report("stale_steps", stale_steps_);
  }

 private:
  void read_mocap(const osprey::msg::Pose& m) {
    const Vector3& p = m.position;
    const Eigen::Vector4d& q = m.orientation;
    if (!p.allFinite() || !q.allFinite() || !(q.norm() > 1e-9)) {
      if (mocap_malformed_++ == 0)
        log().warn("ignoring a motion-capture pose with a non-finite position or a zero quaternion");
      return;
    }
    ekf_->add_mocap(m.stamp, p, osprey::geometry::rotation_from_wxyz(q[0], q[1], q[2], q[3]));
  }

  void read_joints(const osprey::msg::JointState& m) {
    const bool has_velocity = m.velocity.size() > 0;
    const bool sizes_ok = m.position.size() == n_ && (!has_velocity || m.velocity.size() == n_);
    const bool finite = sizes_ok && m.position.allFinite() && m.velocity.allFinite();
    if (!finite || (have_joints_ && m.stamp <= last_joint_stamp_)) {
      if (joints_rejected_++ == 0)
        log().warn("ignoring a joint state: expected " + std::to_string(n_) +
                   " finite positions (and as many velocities, or none) in increasing time");
      return;
    }
    if (!have_joints_) {
      for (int j = 0; j < n_; ++j) {
        r_[j] = m.position[j];
        r_dot_[j] = has_velocity ? m.velocity[j] : 0.0;
        last_joint_position_[j] = r_[j];
      }
    } else {
      const double dt = osprey::to_seconds(m.stamp - last_joint_stamp_);
      const double alpha = joint_cutoff_hz_ > 0 ? 1.0 - std::exp(-2.0 * std::numbers::pi * joint_cutoff_hz_ * dt) : 1.0;
      for (int j = 0; j < n_; ++j) {
        const double position = m.position[j];
        // Without measured velocities, differentiate the positions.
        const double velocity = has_velocity ? m.velocity[j] : (position - last_joint_position_[j]) / dt;
        r_[j] += alpha * (position - r_[j]);
        r_dot_[j] += alpha * (velocity - r_dot_[j]);
        last_joint_position_[j] = position;
      }
    }
    have_joints_ = true;
    last_joint_stamp_ = m.stamp;
  }

  osprey::InputPort<osprey::msg::Pose> mocap_{
      *this, "mocap", "motion-capture pose of the base link, stamped at measurement time", osprey::Need::Required};
  osprey::InputPort<osprey::msg::Imu> imu_{*this, "imu", "body-frame angular velocity and specific force",
                                           osprey::Need::Required};
  osprey::InputPort<osprey::msg::JointState> joints_{*this, "joints",
                                                     "measured joint positions and velocities (model order)"};
  osprey::OutputPort<osprey::msg::MultibodyState> state_{
      *this, "state", "x = (p, quat wxyz, r, omega, nu, r_dot); valid=false when stale"};
  osprey::OutputPort<osprey::msg::Vector> diagnostics_{
      *this, "diagnostics",
      "std devs of (dtheta, dp, dv, db_g, db_a) [15], b_g [3], b_a [3], last NIS, time since last fused pose [s]"};

  std::optional<mb::Model> model_;
  std::optional<ErrorStateEkf> ekf_;
  std::optional<MessagePool<osprey::msg::MultibodyState>> state_pool_;
  std::optional<MessagePool<osprey::msg::Vector>> diagnostics_pool_;
  int n_ = 0;
  osprey::Time stale_timeout_ = 0;
  double joint_cutoff_hz_ = 0.0;
  Eigen::VectorXd r_, r_dot_, last_joint_position_;
  bool have_joints_ = false;
  osprey::Time last_joint_stamp_ = 0;
  NominalState output_;
  bool was_valid_ = true;
  std::int64_t mocap_malformed_ = 0, joints_rejected_ = 0, stale_steps_ = 0;
};

}  // namespace
}  // namespace osprey::mocap_ekf

OSPREY_PLUGIN(osprey::mocap_ekf::MocapEkf)
