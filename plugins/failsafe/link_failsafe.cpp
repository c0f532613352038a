// link_failsafe: the vehicle's on-board hold when the ground link is lost (docs/dds.md,
// "Failsafe"; README.md). References from the ground pass through while the link is up; when no
// reference or no heartbeat arrived within timeout_s it publishes a hold (or landing) reference
// at the estimated state, with the model's hover controls, and stays there until a command
// resumes it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "osprey/component.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/format.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/nested_model.hpp"
#include "osprey/ocp/hover.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"

namespace {

using osprey::Time;
using osprey::to_seconds;
using osprey::msg::ReferenceTrajectory;

using osprey::msg::FailsafeStatus;
using osprey::msg::MissionCommand;
constexpr int kStartup = FailsafeStatus::kStartup, kPass = FailsafeStatus::kPass, kHold = FailsafeStatus::kHold,
              kLand = FailsafeStatus::kLand;

class LinkFailsafe final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "link_failsafe";
    d.version = "1.0.0";
    d.description =
        "On-board failsafe: passes the ground's references through while the link is up; on a lost link holds a "
        "hover at the estimated state (or lands) until a resume command";
    d.default_rate_hz = 250.0;
    d.params = {
        osprey::NestedModel::model_param("model YAML (URDF + rotors) for the hover controls of the hold: the plant's"),
        osprey::NestedModel::dynamics_model_param(),
        ParamSpec::real("timeout_s", 0.5)
            .range(1e-3, 60)
            .describe(
                "link lost when the last reference or heartbeat is older than this [s] (set from deploy.failsafe)"),
        ParamSpec::string("action", "hold")
            .describe("on loss: hold (hover in place) or land (set from deploy.failsafe)"),
        ParamSpec::real("reference_timeout_s", 0.0)
            .range(0, 600)
            .describe(
                "also lost when the last reference is older than this [s]; 0: heartbeats only (planners that publish "
                "only on a new plan, like nmpc at an arrival, go quiet for seconds)"),
        ParamSpec::real("hold_duration_s", 2.0).range(0.1, 600).describe("length of the hold reference [s]"),
        ParamSpec::real("land_speed_mps", 0.3).range(0.01, 5).describe("land: descent speed [m/s]"),
        ParamSpec::real("land_height_m", 0.3).range(-100, 100).describe("land: base height to descend to, world z [m]"),
    };
    d.reports = {
        {"holds", "times the failsafe began a hold (or landing)"},
        {"resumes", "resume commands obeyed"},
        {"status", "final status: normal, hold or land"},
        {"first_hold_s", "time of the first hold [s], -1 without one"},
        {"last_heartbeat_before_hold_s", "time of the last heartbeat before the first hold [s], -1 without one"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    osprey::NestedModel nested = osprey::NestedModel::create(context(), p);
    model_context_ = std::move(nested.context);
    model_ = std::move(nested.model);
    timeout_ = osprey::from_seconds(p.get_double("timeout_s"));
    const std::string& action = p.get_string("action");
    if (action != "hold" && action != "land")
      throw osprey::InputError(p.where("action"), "action must be hold or land, got '" + action + "'");
    land_ = action == "land";
    hold_s_ = p.get_double("hold_duration_s");
    reference_timeout_ = osprey::from_seconds(p.get_double("reference_timeout_s"));
    land_speed_ = p.get_double("land_speed_mps");
    land_height_ = p.get_double("land_height_m");
    status_pool_.emplace(FailsafeStatus{});
  }

  void DoStep(Time t) override {
    while (auto h = link_in_.take()) last_heartbeat_ = h->stamp;
    if (auto s = state_in_.latest(); s && s->valid && s->x.size() == model_->nx() && s->x.allFinite()) state_ = s;
    bool resume = false;
    bool finished = false;
    while (auto c = command_in_.take()) {
      if (c->command == MissionCommand::kFinished)
        finished = true;
      else if (c->command == MissionCommand::kResume)
        resume = true;
    }
    if (finished && !stop_sent_) {
      stop_sent_ = true;
      context().request_stop(true, "the mission ended (command 2 from the ground)");
    }
    while (auto r = reference_in_.take()) {
      last_reference_ = r;
      last_reference_at_ = t;
      if (status_ == kPass) reference_out_.publish(r);
    }
    if (resume && (status_ == kHold || status_ == kLand)) resume_pending_ = true;
    const bool up = link_up(t);
    switch (status_) {
      case kStartup:
        if (up) {
          log_info("link up: passing the references through");
          status_ = kPass;
          if (last_reference_) reference_out_.publish(last_reference_);
        }
        break;
      case kPass:
        if (!up) enter_failsafe(t);
        break;
      case kHold:
      case kLand:
        if (resume_pending_ && up) {
          resume_pending_ = false;
          ++resumes_;
          status_ = kPass;
          log_info("resume commanded, link up: passing the references through");
        }
        break;
    }
    std::shared_ptr<FailsafeStatus> st = status_pool_->acquire();  // no allocation per step
    st->stamp = t;
    st->mode = status_;
    st->heartbeat_age_s = last_heartbeat_ >= 0 ? to_seconds(t - last_heartbeat_) : -1.0;
    st->reference_age_s = last_reference_at_ >= 0 ? to_seconds(t - last_reference_at_) : -1.0;
    status_out_.publish(std::move(st));
  }

  void DoDeactivate() override {
    auto& c = context();
    c.report("holds", osprey::Value::from_int(holds_));
    c.report("resumes", osprey::Value::from_int(resumes_));
    c.report("status", osprey::Value::from_string(FailsafeStatus::mode_name(status_)));
    c.report("first_hold_s", osprey::Value::from_double(first_hold_ >= 0 ? to_seconds(first_hold_) : -1.0));
    c.report("last_heartbeat_before_hold_s",
             osprey::Value::from_double(heartbeat_before_hold_ >= 0 ? to_seconds(heartbeat_before_hold_) : -1.0));
  }

 private:
  void log_info(const std::string& m) { context().logger().info(m); }

  /// A heartbeat younger than timeout_s (when heartbeats are fed) and, with reference_timeout_s,
  /// a reference younger than that.
  bool link_up(Time t) const {
    if (reference_timeout_ > 0 && (last_reference_at_ < 0 || t - last_reference_at_ > reference_timeout_)) return false;
    if (!link_in_.connected()) return true;
    return last_heartbeat_ >= 0 && t - last_heartbeat_ <= timeout_;
  }

  void enter_failsafe(Time t) {
    const double ref_age = last_reference_at_ >= 0 ? to_seconds(t - last_reference_at_) : -1.0;
    const double hb_age = last_heartbeat_ >= 0 ? to_seconds(t - last_heartbeat_) : -1.0;
    ++holds_;
    if (first_hold_ < 0) {
      first_hold_ = t;
      heartbeat_before_hold_ = last_heartbeat_;
    }
    status_ = land_ ? kLand : kHold;
    if (!state_) {
      context().logger().warn("link lost and no valid state: the controllers hold the last reference's end");
      return;
    }
    const Eigen::VectorXd x = osprey::ocp::level_at_rest(*model_, state_->x);
    const int nu = model_->nu();
    Eigen::VectorXd u;
    const double dt = 0.1;
    try {
      u = osprey::ocp::hover_controls(*model_, x, dt);
    } catch (const std::exception&) {
      // No exact hover (the model's bounds): the last reference's final controls.
      u = last_reference_ && last_reference_->controls.size() >= nu
              ? Eigen::VectorXd(last_reference_->controls.tail(nu))
              : Eigen::VectorXd::Zero(nu);
    }
    const Eigen::Vector3d p = osprey::ConstStateView(x).position();
    const double z0 = p.z();
    const double descent = land_ ? std::max(0.0, z0 - land_height_) : 0.0;
    const double duration = std::max(hold_s_, descent / land_speed_);
    const int N = std::max(2, static_cast<int>(std::ceil(duration / dt)));
    auto ref = std::make_shared<ReferenceTrajectory>();
    ref->stamp = t;
    ref->start = t;
    ref->dt = dt;
    ref->nx = model_->nx();
    ref->nu = nu;
    ref->sequence = (last_reference_ ? last_reference_->sequence : 0) + 1000000 + holds_;
    ref->states.resize(static_cast<Eigen::Index>(N + 1) * ref->nx);
    ref->controls.resize(static_cast<Eigen::Index>(N) * nu);
    for (int k = 0; k <= N; ++k) {
      Eigen::VectorXd xk = x;
      // A descent at land_speed_mps (z only, at rest at each stage: slow enough for hover controls).
      osprey::StateView(xk).position().z() = z0 - std::min(descent, land_speed_ * k * dt);
      ref->states.segment(static_cast<Eigen::Index>(k) * ref->nx, ref->nx) = xk;
      if (k < N) ref->controls.segment(static_cast<Eigen::Index>(k) * nu, nu) = u;
    }
    reference_out_.publish(std::move(ref));
    context().logger().warn(std::string("link lost (last heartbeat ") +
                            (hb_age >= 0 ? osprey::format_fixed(hb_age, 3) + " s ago" : "never") + ", last reference " +
                            (ref_age >= 0 ? osprey::format_fixed(ref_age, 3) + " s ago" : "never") +
                            "): " + (land_ ? "landing from" : "holding at") + " (" + osprey::format_fixed(p.x(), 3) +
                            ", " + osprey::format_fixed(p.y(), 3) + ", " + osprey::format_fixed(p.z(), 3) +
                            ") until a resume command");
  }

  osprey::InputPort<ReferenceTrajectory> reference_in_{*this, "ground_reference", "references from the ground planner",
                                                       osprey::Need::Required};
  osprey::InputPort<osprey::msg::MultibodyState> state_in_{*this, "state", "estimated state (the hold's pose)",
                                                           osprey::Need::Required};
  osprey::InputPort<osprey::msg::Scalar> link_in_{*this, "link", "peers' heartbeats (fed by the deployed process)"};
  osprey::InputPort<MissionCommand> command_in_{
      *this, "command", "from the mission: resume passing references, or finished (the mission ended: end the run)"};
  osprey::OutputPort<ReferenceTrajectory> reference_out_{*this, "reference", "to the tracking controllers"};
  osprey::OutputPort<FailsafeStatus> status_out_{*this, "status",
                                                 "mode (startup, pass, hold, land), heartbeat and reference ages"};
  std::optional<osprey::MessagePool<FailsafeStatus>> status_pool_;

  std::unique_ptr<osprey::Context> model_context_;  // outlives the model
  osprey::PluginPtr<osprey::DynamicsModel> model_;
  Time timeout_ = 0, reference_timeout_ = 0;
  bool land_ = false;
  double hold_s_ = 2.0, land_speed_ = 0.3, land_height_ = 0.3;

  int status_ = kStartup;
  bool resume_pending_ = false, stop_sent_ = false;
  Time last_heartbeat_ = -1, last_reference_at_ = -1, first_hold_ = -1, heartbeat_before_hold_ = -1;
  std::shared_ptr<const ReferenceTrajectory> last_reference_;
  std::shared_ptr<const osprey::msg::MultibodyState> state_;
  std::int64_t holds_ = 0, resumes_ = 0;
};

}  // namespace

OSPREY_PLUGIN(LinkFailsafe)
