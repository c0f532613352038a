// joint_pid: the arm's joint controller (paper §IV-B: "the desired joint angles and velocities for
// the arm are achieved through the PID controller on the servo motors"). It samples the joint part
// of the reference trajectory (angles r, rates r_dot, and the joint torques of the reference
// controls as feed-forward) and either forwards it to position servos or closes a PID loop here.
//
//   output: position  JointCommand mode 0: position = r_ref (within the joint limits),
//                     velocity = r_dot_ref, torque = tau_ref (within the torque limits); the
//                     servo's own PID tracks them.
//   output: torque    JointCommand mode 1: torque = clamp(tau_ref + kp e + kd e_dot + I, +-limit),
//                     e = r_ref - r, e_dot = r_dot_ref - r_dot (measured), I = int ki e dt within
//                     +-integral_limit and frozen while the output saturates in e's direction.
//
// Gains left empty come from the model: for each joint the effective inertia I_j with the base
// floating and the other joints locked (the Schur complement of the base block of M(r), paper (4),
// at the neutral joint angles), kp = I_j w^2, kd = 2 I_j w (critically damped), ki = kp w / 4,
// w = natural_frequency. The inertias of an arm's joints differ by orders of magnitude (the
// hexarotor's wrist: 3e-5 kg m^2, its shoulder: 2e-2), so no single default suits every joint.
//
// Sampling: stage k valid at start + k dt; angles and rates linear between stages, torques of
// stage k held over [t_k, t_k+1) (as the discrete dynamics (7) apply u_k); before the start stage
// 0, after the end x_N with u_N-1. No reference yet: hold the first measured angles at rest.
// Torque mode without a fresh measurement (none within measurement_timeout_s): fall back to a
// position command at the reference, so that the servos hold the arm (safe with servo PIDs).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "osprey/families/node_families.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/plugin.hpp"
#include "osprey/reference_sampler.hpp"
#include "osprey/state_view.hpp"

namespace osprey::joint_pid {
namespace {

namespace mb = osprey::multibody;
using Eigen::VectorXd;

class JointPid final : public osprey::Controller {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "joint_pid";
    d.version = "1.0.0";
    d.description =
        "Arm joint control from the reference trajectory: forwards angle/rate/torque references to position servos, "
        "or closes a PID loop with torque feed-forward and sends torques";
    d.default_rate_hz = 250.0;
    d.params = {
        ParamSpec::path("model").describe("model YAML (URDF + rotors): joint count, joint limits, joint_torque_limits"),
        ParamSpec::string("output", "position")
            .one_of({"position", "torque"})
            .describe("position: the servos track the forwarded references; torque: PID here, torques out"),
        ParamSpec::reals("kp", std::vector<double>{})
            .range(0, 1e4)
            .describe("proportional gains [N m/rad]: one for every joint, one per joint, or empty: from the model "
                      "(natural_frequency)"),
        ParamSpec::reals("ki", std::vector<double>{})
            .range(0, 1e4)
            .describe("integral gains [N m/(rad s)]: one, one per joint, or empty: from the model"),
        ParamSpec::reals("kd", std::vector<double>{})
            .range(0, 1e4)
            .describe("derivative gains [N m s/rad]: one, one per joint, or empty: from the model"),
        ParamSpec::real("natural_frequency", 20.0)
            .range(0.1, 500)
            .describe("closed-loop natural frequency of the gains taken from the model [rad/s]"),
        ParamSpec::reals("integral_limit", std::vector<double>{})
            .range(0, 1e3)
            .describe("bound of each integral term [N m]: one, one per joint, or empty: half the joint's torque limit"),
        ParamSpec::real("measurement_timeout_s", 0.1)
            .range(1e-3, 10)
            .describe("torque mode: a joint state older than this is stale and the servos hold the reference [s]"),
    };
    d.reports = {
        {"references_received", "reference trajectories received"},
        {"references_rejected", "reference trajectories ignored as malformed"},
        {"joints_rejected", "joint states ignored as malformed"},
        {"saturated_steps", "torque-mode steps whose torque saturated"},
        {"fallback_steps", "torque-mode steps that fell back to a position command"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    model_.emplace(mb::model_from_param(p));
    const mb::Model& m = *model_;
    n_ = m.num_joints();
    if (n_ == 0) throw osprey::InputError(p.where("model"), "parameter 'model': the model has no joints to control");
    nr_ = m.num_rotors();
    nx_ = static_cast<int>(osprey::flat_state_size(n_));
    nu_ = m.num_controls();
    torque_mode_ = p.get_string("output") == "torque";
    torque_limit_ = m.control_upper_bound().tail(n_);
    // Gains from the model: effective inertia of each joint with the base floating.
    mb::Data data = m.create_data();
    m.compute_mass_matrix(data, m.neutral_state().r);
    const Eigen::MatrixXd& M = data.mass_matrix();
    const VectorXd inertia = (M.bottomRightCorner(n_, n_) -
                              M.bottomLeftCorner(n_, 6) * M.topLeftCorner(6, 6).ldlt().solve(M.topRightCorner(6, n_)))
                                 .diagonal();
    const double w = p.get_double("natural_frequency");
    kp_ = per_joint(p, "kp", inertia * (w * w));
    kd_ = per_joint(p, "kd", inertia * (2 * w));
    ki_ = per_joint(p, "ki", inertia * (w * w * w / 4));
    integral_limit_ = per_joint(p, "integral_limit", 0.5 * torque_limit_);
    measurement_timeout_ = osprey::from_seconds(p.get_double("measurement_timeout_s"));
    lower_ = m.joint_lower_limit();
    upper_ = m.joint_upper_limit();
    r_ref_.setZero(n_);
    rd_ref_.setZero(n_);
    tau_ref_.setZero(n_);
    r_.setZero(n_);
    rd_.setZero(n_);
    integral_.setZero(n_);
    hold_.setZero(n_);
    osprey::msg::JointCommand proto;
    proto.position.setZero(n_);
    proto.velocity.setZero(n_);
    proto.torque.setZero(n_);
    pool_.emplace(proto);
  }

  void DoStep(osprey::Time t) override {
    const double dt = have_step_ ? std::clamp(osprey::to_seconds(t - last_step_), 0.0, 0.1) : 0.0;
    have_step_ = true;
    last_step_ = t;
    while (auto m = joints_.take()) read_joints(*m);
    read_references(t);
    const osprey::msg::ReferenceTrajectory* ref = references_.active();
    if (ref) {
      sample(*ref, t);
    } else if (have_measurement_) {
      if (!hold_set_) {
        hold_ = r_;
        hold_set_ = true;
      }
      r_ref_ = hold_;
      rd_ref_.setZero();
      tau_ref_.setZero();
    } else {
      return;  // nothing to command yet
    }
    r_ref_ = r_ref_.cwiseMax(lower_).cwiseMin(upper_);
    tau_ref_ = tau_ref_.cwiseMax(-torque_limit_).cwiseMin(torque_limit_);

    auto cmd = pool_->acquire();
    cmd->stamp = t;
    cmd->position = r_ref_;
    cmd->velocity = rd_ref_;
    const bool fresh = have_measurement_ && t - last_measurement_ <= measurement_timeout_;
    if (torque_mode_ && fresh) {
      if (fallback_) {
        log().info("joint states fresh again: closing the torque loop");
        fallback_ = false;
      }
      cmd->mode = osprey::msg::JointControlMode::kTorque;
      for (int j = 0; j < n_; ++j) {
        const double e = r_ref_[j] - r_[j];
        const double e_dot = rd_ref_[j] - rd_[j];
        const double limit = torque_limit_[j];
        const double before = tau_ref_[j] + kp_[j] * e + kd_[j] * e_dot + integral_[j];
        // Conditional integration: no windup while the output saturates in the error's direction.
        if (!(std::abs(before) >= limit && before * e > 0)) {
          integral_[j] = std::clamp(integral_[j] + ki_[j] * e * dt, -integral_limit_[j], integral_limit_[j]);
        }
        const double tau = tau_ref_[j] + kp_[j] * e + kd_[j] * e_dot + integral_[j];
        if (std::abs(tau) > limit) ++saturated_steps_;
        cmd->torque[j] = std::clamp(tau, -limit, limit);
      }
    } else {
      if (torque_mode_) {
        ++fallback_steps_;
        if (!fallback_) {
          log().warn(
              "no fresh joint state within measurement_timeout_s: position command, the servos hold the reference");
          fallback_ = true;
        }
        // The integral is frozen, not reset: it still holds the load when the loop closes again.
      }
      cmd->mode = osprey::msg::JointControlMode::kPosition;
      cmd->torque = tau_ref_;
    }
    command_.publish(std::shared_ptr<const osprey::msg::JointCommand>(std::move(cmd)));
  }

  void DoDeactivate() override {
    auto report = [&](const char* key, std::int64_t value) { context().report(key, osprey::Value::from_int(value)); };
    report("references_received", references_.received());
    report("references_rejected", references_.rejected());
    report("joints_rejected", joints_rejected_);
    report("saturated_steps", saturated_steps_);
    report("fallback_steps", fallback_steps_);
  }

 private:
  /// A per-joint list: one value for every joint, one per joint, or empty for `fallback`.
  VectorXd per_joint(const osprey::Params& p, const char* name, const VectorXd& fallback) const {
    const std::vector<double> v = p.get_doubles(name);
    if (v.empty()) return fallback;
    if (v.size() != 1 && v.size() != static_cast<std::size_t>(n_))
      throw osprey::InputError(p.where(name), std::string("parameter '") + name + "' has " + std::to_string(v.size()) +
                                                  " values; expected 1 (every joint), " + std::to_string(n_) +
                                                  " (one per joint of the model) or none (from the model)");
    VectorXd out(n_);
    for (int j = 0; j < n_; ++j) out[j] = v.size() == 1 ? v[0] : v[static_cast<std::size_t>(j)];
    return out;
  }

  void read_joints(const osprey::msg::JointState& m) {
    const bool has_velocity = m.velocity.size() > 0;
    const bool ok = m.position.size() == n_ && (!has_velocity || m.velocity.size() == n_) &&
                    !(have_measurement_ && m.stamp <= last_measurement_) && m.position.allFinite() &&
                    m.velocity.allFinite();
    if (!ok) {
      if (joints_rejected_++ == 0)
        log().warn("ignoring a joint state: expected " + std::to_string(n_) +
                   " finite positions (and as many velocities, or none) in increasing time");
      return;
    }
    const double dt = have_measurement_ ? osprey::to_seconds(m.stamp - last_measurement_) : 0.0;
    for (int j = 0; j < n_; ++j) {
      const double position = m.position[j];
      if (has_velocity)
        rd_[j] = m.velocity[j];
      else
        rd_[j] = dt > 0 ? (position - r_[j]) / dt : 0.0;  // differentiate when no rates are measured
      r_[j] = position;
    }
    have_measurement_ = true;
    last_measurement_ = m.stamp;
  }

  void read_references(osprey::Time t) {
    references_.take_all(reference_, nx_, nu_, t, [this](const std::string& problem) {
      log().warn("ignoring a reference trajectory: " + problem);
    });
  }

  void sample(const osprey::msg::ReferenceTrajectory& ref, osprey::Time t) {
    const Eigen::Index nx = nx_;
    const Eigen::Index N = static_cast<Eigen::Index>(ref.horizon());
    const auto [k, alpha] = osprey::locate(ref, t);
    const Eigen::Index b = std::min(k + 1, N);
    const osprey::ConstStateView x_k(ref.states.segment(k * nx, nx)), x_b(ref.states.segment(b * nx, nx));
    r_ref_ = (1 - alpha) * x_k.joints() + alpha * x_b.joints();
    if (k < N) {
      rd_ref_ = (1 - alpha) * x_k.joint_velocities() + alpha * x_b.joint_velocities();
    } else {
      rd_ref_.setZero();  // after the end: x_N at rest
    }
    tau_ref_ = ref.controls.segment(std::min(k, N - 1) * nu_ + nr_, n_);
  }

  osprey::InputPort<osprey::msg::ReferenceTrajectory> reference_{*this, "reference",
                                                                 "trajectory whose joint part is tracked"};
  osprey::InputPort<osprey::msg::JointState> joints_{*this, "joints", "measured joint angles and rates (model order)"};
  osprey::OutputPort<osprey::msg::JointCommand> command_{*this, "command",
                                                         "joint command (mode, position, velocity, torque)"};

  std::optional<mb::Model> model_;
  std::optional<MessagePool<osprey::msg::JointCommand>> pool_;
  int n_ = 0, nr_ = 0, nx_ = 0, nu_ = 0;
  bool torque_mode_ = false;
  VectorXd kp_, ki_, kd_, integral_limit_, torque_limit_, lower_, upper_;
  osprey::Time measurement_timeout_ = 0;
  osprey::ReferenceQueue references_;
  VectorXd r_ref_, rd_ref_, tau_ref_, r_, rd_, integral_, hold_;
  bool have_step_ = false, have_measurement_ = false, hold_set_ = false, fallback_ = false;
  osprey::Time last_step_ = 0, last_measurement_ = 0;
  std::int64_t joints_rejected_ = 0, saturated_steps_ = 0, fallback_steps_ = 0;
};

}  // namespace
}  // namespace osprey::joint_pid

OSPREY_PLUGIN(osprey::joint_pid::JointPid)
