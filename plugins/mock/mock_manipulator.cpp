// mock_manipulator: a perfect aerial manipulator for mission tests. Its state is the latest
// reference trajectory sampled at the current time (ideal tracking); an object sits at a fixed
// position until the gripper closes within tolerance of its grasp point, then moves with the tip
// until the gripper opens. Faults are injected by parameters: a gripper that never holds, an
// object knocked off its stand, a drop while carrying, a sudden tilt, a stale state.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/nested_model.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"

namespace {

using osprey::Time;

class MockManipulator final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_manipulator";
    d.version = "1.0.0";
    d.description =
        "Ideal aerial manipulator for mission tests: follows the reference exactly, holds an object when the gripper "
        "closes at it; injectable faults";
    d.default_rate_hz = 100.0;
    d.params = {
        osprey::NestedModel::model_param("model YAML (URDF + rotors): kinematics"),
        osprey::NestedModel::dynamics_model_param(),
        ParamSpec::string("tip_frame", "gripper_tip").describe("the gripper's tip frame"),
        ParamSpec::reals("initial_position").length(3).describe("base position at start [m]"),
        ParamSpec::reals("initial_joints", std::vector<double>{})
            .describe("joint angles at start (empty: neutral) [rad]"),
        ParamSpec::reals("object_position").length(3).describe("object origin on its stand [m]"),
        ParamSpec::reals("grasp_offset", std::vector<double>{0.0, 0.0, 0.0})
            .length(3)
            .describe("grasp point relative to the object origin [m]"),
        ParamSpec::real("grasp_tolerance_m", 0.05)
            .range(1e-4, 10)
            .describe("closing within this of the grasp point holds"),
        ParamSpec::boolean("never_hold", false).describe("fault: the gripper never holds"),
        ParamSpec::integer("miss_closings", 0)
            .range(0, 1000)
            .describe("fault: the first this many closings do not hold"),
        ParamSpec::real("knock_object_at_s", -1)
            .describe("fault: at this time the object falls off its stand (<0: off)"),
        ParamSpec::real("drop_at_s", -1).describe("fault: at this time a held object drops (<0: off)"),
        ParamSpec::real("tilt_at_s", -1).describe("fault: from this time the base is tilted by 60 deg (<0: off)"),
        ParamSpec::real("stale_at_s", -1).describe("fault: from this time the state is flagged invalid (<0: off)"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    kin_ = osprey::NestedModel::create(context(), p, "tip_frame");
    x_.resize(kin_.model->nx());
    kin_.model->neutral(x_);
    osprey::StateView x(x_);
    const auto v = p.get_doubles("initial_position");
    x.position() = Eigen::Vector3d(v[0], v[1], v[2]);
    const auto r = p.get_doubles("initial_joints");
    const int n = kin_.model->nv() - 6;
    if (!r.empty() && static_cast<int>(r.size()) != n)
      throw osprey::InputError(p.where("initial_joints"),
                               "expected " + std::to_string(n) + " joint angles, got " + std::to_string(r.size()));
    if (!r.empty()) x.joints() = Eigen::Map<const Eigen::VectorXd>(r.data(), n);
    const auto o = p.get_doubles("object_position");
    object_ = Eigen::Vector3d(o[0], o[1], o[2]);
    const auto g = p.get_doubles("grasp_offset");
    offset_ = Eigen::Vector3d(g[0], g[1], g[2]);
    tolerance_ = p.get_double("grasp_tolerance_m");
    never_hold_ = p.get_bool("never_hold");
    miss_closings_ = p.get_int("miss_closings");
    knock_at_ = p.get_double("knock_object_at_s");
    drop_at_ = p.get_double("drop_at_s");
    tilt_at_ = p.get_double("tilt_at_s");
    stale_at_ = p.get_double("stale_at_s");
  }

  void DoStep(Time t) override {
    const double ts = osprey::to_seconds(t);
    if (auto r = reference_.latest(); r && r->nx == kin_.model->nx() && r->horizon() > 0) sample(*r, t);
    Eigen::Vector3d tip;
    Eigen::Matrix3d R;
    kin_.model->frame_pose(x_, kin_.frame, tip, R, *kin_.data);
    if (auto c = command_.latest()) {
      if (c->close && !closed_ && !never_hold_ && (tip - (object_ + offset_)).norm() < tolerance_) {
        if (closings_++ >= miss_closings_) held_ = true;
      }
      if (!c->close) held_ = false;
      closed_ = c->close;
    }
    if (knock_at_ >= 0 && ts >= knock_at_ && !knocked_ && !held_) {
      knocked_ = true;
      object_ += Eigen::Vector3d(0.3, 0.0, -0.6);  // off the stand, on the floor
    }
    if (drop_at_ >= 0 && ts >= drop_at_ && held_) {
      held_ = false;
      dropped_ = true;
      object_.z() = 0.0;
    }
    if (held_) object_ = tip - offset_;

    auto s = std::make_shared<osprey::msg::MultibodyState>();
    s->stamp = t;
    s->x = x_;
    if (tilt_at_ >= 0 && ts >= tilt_at_) {
      const Eigen::Quaterniond q = osprey::ConstStateView(x_).orientation() *
                                   Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 3, Eigen::Vector3d::UnitX()));
      osprey::StateView(s->x).quaternion() << q.w(), q.x(), q.y(), q.z();
    }
    s->valid = !(stale_at_ >= 0 && ts >= stale_at_);
    state_.publish(std::move(s));
    auto o = std::make_shared<osprey::msg::Pose>();
    o->stamp = t;
    o->position = object_;
    object_out_.publish(std::move(o));
    auto gs = std::make_shared<osprey::msg::GripperState>();
    gs->stamp = t;
    gs->closed = closed_;
    gs->held = held_;
    gs->opening = closed_ ? 0.0 : 1.0;
    gripper_.publish(std::move(gs));
  }

 private:
  /// x = the reference at t: linear between stages (the quaternion renormalized), held at the ends.
  void sample(const osprey::msg::ReferenceTrajectory& r, Time t) {
    const auto N = r.horizon();
    const double f = std::clamp(osprey::to_seconds(t - r.start) / r.dt, 0.0, static_cast<double>(N));
    const auto k = std::min(static_cast<std::int64_t>(std::floor(f)), N - 1);
    const double w = f - static_cast<double>(k);
    const auto nx = static_cast<Eigen::Index>(r.nx);
    x_ = (1 - w) * r.states.segment(k * nx, nx) + w * r.states.segment((k + 1) * nx, nx);
    osprey::StateView(x_).quaternion().normalize();
  }

  osprey::InputPort<osprey::msg::ReferenceTrajectory> reference_{*this, "reference", "reference to follow exactly"};
  osprey::InputPort<osprey::msg::GripperCommand> command_{*this, "gripper_command", "open / close"};
  osprey::OutputPort<osprey::msg::MultibodyState> state_{*this, "state", "the state (the reference at t)"};
  osprey::OutputPort<osprey::msg::Pose> object_out_{*this, "object", "object pose (ground truth)"};
  osprey::OutputPort<osprey::msg::GripperState> gripper_{*this, "gripper", "gripper state"};

  osprey::NestedModel kin_;  ///< the model, its workspace, the tip frame
  Eigen::VectorXd x_;
  Eigen::Vector3d object_ = Eigen::Vector3d::Zero(), offset_ = Eigen::Vector3d::Zero();
  double tolerance_ = 0.05, knock_at_ = -1, drop_at_ = -1, tilt_at_ = -1, stale_at_ = -1;
  std::int64_t miss_closings_ = 0, closings_ = 0;
  bool never_hold_ = false, held_ = false, closed_ = false, knocked_ = false, dropped_ = false;
};

}  // namespace

OSPREY_PLUGIN(MockManipulator)
