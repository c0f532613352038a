// manual_reference: the paper's baseline (§IV-B), a hand-made reference as an operator scripts
// it: fly the base to a pre-grasp point with speed-scheduled waypoints (fast far away, slow close
// in), then extend the arm, then close in, one after the other. It answers the same goals as the
// nmpc component (msg::ManipulationGoal -> msg::ReferenceTrajectory + msg::PlannerStatus), so a
// mission runs unchanged on either. Segments are minimum-jerk (quintic) in position and joints;
// attitude level at the current heading; the controls are the hover controls of each stage's
// configuration (the decoupled approach: the arm's reaction is left to the feedback).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "osprey/component.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/nested_model.hpp"
#include "osprey/ocp/hover.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"

namespace {

using osprey::Time;
using osprey::msg::ManipulationGoal;
using osprey::msg::PlannerStatus;

/// Sets the quaternion of `x` to the level attitude of heading `yaw`.
void set_level(osprey::StateView x, double yaw) { x.quaternion() << std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2); }

/// One minimum-jerk segment: base from p0 to p1 and joints from r0 to r1 in `duration` seconds.
struct Segment {
  Eigen::Vector3d p0, p1;
  Eigen::VectorXd r0, r1;
  double duration = 1.0;
};

class ManualReference final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "manual_reference";
    d.version = "1.0.0";
    d.description =
        "The paper's manual baseline: sequential waypoints (fly to a pre-grasp point, extend the arm, close in) "
        "as minimum-jerk segments with scheduled speeds; answers the same goals as nmpc";
    d.default_rate_hz = 50.0;
    d.params = {
        osprey::NestedModel::model_param("model YAML (URDF + rotors): kinematics of the tip and the hover controls of "
                                         "the reference"),
        osprey::NestedModel::dynamics_model_param(),
        ParamSpec::string("tip_frame", "gripper_tip").describe("the gripper's tip frame"),
        ParamSpec::real("dt", 0.05).range(1e-3, 1.0).describe("stage spacing of the published reference [s]"),
        ParamSpec::reals("extended_joints", std::vector<double>{1.5707963267948966, 0.0})
            .describe("arm configuration for the grasp [rad] (joint 1 at pi/2: link 1 forward, joint 2 straight)"),
        ParamSpec::real("standoff_m", 0.3)
            .range(0.0, 10)
            .describe("pre-grasp point: this far back from the grasp position along the heading [m]"),
        ParamSpec::real("cruise_speed", 0.5).range(0.01, 20).describe("average speed of the far segments [m/s]"),
        ParamSpec::real("approach_speed", 0.1).range(0.005, 20).describe("average speed of the close-in segment [m/s]"),
        ParamSpec::real("arm_duration_s", 2.0).range(0.05, 60).describe("time to extend the arm [s]"),
        ParamSpec::real("pause_s", 0.5).range(0.0, 60).describe("pause after each segment (operator) [s]"),
        ParamSpec::real("min_segment_s", 1.0).range(0.01, 60).describe("shortest segment [s]"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    kin_ = osprey::NestedModel::create(context(), p, "tip_frame");
    if (!kin_.model->floating_base())
      throw osprey::InputError(p.where("model"), "manual_reference needs a floating-base model");
    n_ = kin_.model->nv() - 6;
    const std::vector<double> ext = p.get_doubles("extended_joints");
    if (static_cast<int>(ext.size()) != n_)
      throw osprey::InputError(p.where("extended_joints"),
                               "expected " + std::to_string(n_) + " joint angles, got " + std::to_string(ext.size()));
    extended_ = Eigen::Map<const Eigen::VectorXd>(ext.data(), n_);
    dt_ = p.get_double("dt");
    standoff_ = p.get_double("standoff_m");
    cruise_ = p.get_double("cruise_speed");
    approach_ = p.get_double("approach_speed");
    arm_s_ = p.get_double("arm_duration_s");
    pause_s_ = p.get_double("pause_s");
    min_s_ = p.get_double("min_segment_s");
  }

  void DoStep(Time t) override {
    if (auto s = state_.latest(); s && s->valid && s->x.size() == kin_.model->nx()) {
      x_ = s->x;
      have_state_ = true;
    }
    if (auto g = goal_.latest(); g && g->sequence > sequence_) {
      sequence_ = g->sequence;
      if (!have_state_) {
        code_ = PlannerStatus::kFailed;
      } else {
        try {
          plan(*g, t);
          code_ = PlannerStatus::kTracking;
        } catch (const std::exception& e) {
          code_ = PlannerStatus::kFailed;
          context().logger().warn("goal " + std::to_string(g->sequence) + ": " + e.what());
        }
      }
    }
    if (code_ == PlannerStatus::kTracking && t >= end_) code_ = PlannerStatus::kArrived;
    auto s = std::make_shared<PlannerStatus>();
    s->stamp = t;
    s->goal_sequence = sequence_;
    s->state = code_;
    s->time_to_go_s = code_ == PlannerStatus::kTracking ? osprey::to_seconds(end_ - t) : 0.0;
    s->solves = code_ == PlannerStatus::kIdle ? 0 : 1;
    s->planned_tip = planned_tip_;
    status_.publish(std::move(s));
  }

 private:
  /// World vector from the base origin to the tip at heading `yaw` with joints r, level.
  Eigen::Vector3d tip_offset(double yaw, const Eigen::VectorXd& r) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(kin_.model->nx());
    osprey::StateView level(x);
    set_level(level, yaw);
    level.joints() = r;
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    kin_.model->frame_pose(x, kin_.frame, p, R, *kin_.data);
    return p;
  }

  double cruise_time(double distance, double speed) const {
    return distance < 1e-9 ? 0.0 : std::max(min_s_, distance / speed);
  }

  void plan(const ManipulationGoal& g, Time t) {
    const osprey::ConstStateView start(x_);
    const Eigen::Vector3d p0 = start.position();
    const Eigen::Vector3d fwd = start.orientation().normalized() * Eigen::Vector3d::UnitX();
    yaw_ = std::atan2(fwd.y(), fwd.x());
    const Eigen::VectorXd r0 = start.joints();
    std::vector<Segment> segs;
    const auto add = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::VectorXd& ra,
                         const Eigen::VectorXd& rb, double duration) {
      if (duration > 0) segs.push_back({a, b, ra, rb, duration});
    };
    if (g.kind == ManipulationGoal::kTip && !g.holding) {
      // Operator script: pre-grasp point (arm as it is), extend the arm, close in slowly.
      const Eigen::Vector3d base_grasp = g.target - tip_offset(yaw_, extended_);
      const Eigen::Vector3d heading(std::cos(yaw_), std::sin(yaw_), 0.0);
      const Eigen::Vector3d pre = base_grasp - standoff_ * heading;
      add(p0, pre, r0, r0, cruise_time((pre - p0).norm(), cruise_));
      add(pre, pre, r0, extended_, arm_s_);
      add(pre, base_grasp, extended_, extended_, cruise_time(standoff_, approach_));
    } else if (g.kind == ManipulationGoal::kTip) {
      // Carrying: the arm stays; over the target first when far, then straight down.
      const Eigen::Vector3d base = g.target - tip_offset(yaw_, r0);
      const Eigen::Vector3d above = base + Eigen::Vector3d(0, 0, standoff_);
      if ((base - p0).head<2>().norm() > standoff_) {
        const Eigen::Vector3d up(p0.x(), p0.y(), std::max(p0.z(), above.z()));
        add(p0, up, r0, r0, cruise_time((up - p0).norm(), cruise_));
        add(up, above, r0, r0, cruise_time((above - up).norm(), cruise_));
        add(above, base, r0, r0, cruise_time(standoff_, approach_));
      } else {
        add(p0, base, r0, r0, cruise_time((base - p0).norm(), cruise_));
      }
    } else if (g.kind == ManipulationGoal::kBase) {
      add(p0, g.target, r0, r0, cruise_time((g.target - p0).norm(), cruise_));
    }
    if (segs.empty()) add(p0, p0, r0, r0, min_s_);
    publish(segs, t);
  }

  void publish(const std::vector<Segment>& segs, Time t) {
    double total = 0.0;
    for (const Segment& s : segs) total += s.duration + pause_s_;
    const int N = std::max(1, static_cast<int>(std::ceil(total / dt_)));
    const int nx = kin_.model->nx(), nu = kin_.model->nu();
    auto m = std::make_shared<osprey::msg::ReferenceTrajectory>();
    m->stamp = t;
    m->start = t;
    m->dt = dt_;
    m->nx = nx;
    m->nu = nu;
    m->sequence = ++reference_sequence_;
    m->states.resize(static_cast<Eigen::Index>(N + 1) * nx);
    m->controls.resize(static_cast<Eigen::Index>(N) * nu);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(nx), rest(nx);
    for (int k = 0; k <= N; ++k) {
      // Locate stage time in the segment list (pauses hold the segment's end).
      double tk = std::min(k * dt_, total), t0 = 0.0;
      const Segment* seg = &segs.back();
      double tau = 1.0;
      for (const Segment& s : segs) {
        if (tk <= t0 + s.duration + pause_s_ || &s == &segs.back()) {
          seg = &s;
          tau = std::clamp((tk - t0) / s.duration, 0.0, 1.0);
          break;
        }
        t0 += s.duration + pause_s_;
      }
      const double sv = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
      const double ds = tau >= 1.0 ? 0.0 : 30 * tau * tau * (1 - tau) * (1 - tau) / seg->duration;
      const Eigen::Vector3d p = seg->p0 + sv * (seg->p1 - seg->p0);
      const Eigen::Vector3d v = ds * (seg->p1 - seg->p0);
      osprey::StateView stage(x);
      stage.position() = p;
      set_level(stage, yaw_);
      stage.joints() = seg->r0 + sv * (seg->r1 - seg->r0);
      stage.angular_velocity().setZero();
      stage.linear_velocity() = R.transpose() * v;
      stage.joint_velocities() = ds * (seg->r1 - seg->r0);
      m->states.segment(static_cast<Eigen::Index>(k) * nx, nx) = x;
      if (k < N) {
        rest = x;
        rest.tail(kin_.model->nv()).setZero();
        m->controls.segment(static_cast<Eigen::Index>(k) * nu, nu) =
            osprey::ocp::hover_controls(*kin_.model, rest, dt_);
      }
    }
    Eigen::Matrix3d Rt;
    kin_.model->frame_pose(x, kin_.frame, planned_tip_, Rt, *kin_.data);
    end_ = t + osprey::from_seconds(N * dt_);
    reference_.publish(std::move(m));
  }

  osprey::InputPort<osprey::msg::MultibodyState> state_{*this, "state", "estimated state (flat x of the model)",
                                                        osprey::Need::Required};
  osprey::InputPort<ManipulationGoal> goal_{*this, "goal", "goals from the mission", osprey::Need::Required};
  osprey::OutputPort<osprey::msg::ReferenceTrajectory> reference_{*this, "reference", "the scripted trajectory"};
  osprey::OutputPort<PlannerStatus> status_{*this, "status", "planner state for the current goal, every step"};

  osprey::NestedModel kin_;  ///< the model, its workspace, the tip frame
  int n_ = 0;
  Eigen::VectorXd extended_, x_;
  double dt_ = 0.05, standoff_ = 0.3, cruise_ = 0.5, approach_ = 0.1, arm_s_ = 2, pause_s_ = 0.5, min_s_ = 1;
  bool have_state_ = false;
  std::int64_t sequence_ = 0, reference_sequence_ = 0;
  int code_ = PlannerStatus::kIdle;
  Time end_ = 0;
  double yaw_ = 0.0;
  Eigen::Vector3d planned_tip_ = Eigen::Vector3d::Zero();
};

}  // namespace

OSPREY_PLUGIN(ManualReference)
