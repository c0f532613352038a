// pick_and_place: the mission of the paper's experiment (§IV), as a state machine over a planner
// (nmpc or manual_reference, both answer msg::ManipulationGoal) and the gripper:
//   wait -> take_off -> approach -> grasp -> retrieve -> place -> release -> land -> done,
// with timeouts and an abort to a safe hover on any failure (README.md lists the checks).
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
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/nested_model.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"

namespace {

using osprey::Time;
using osprey::to_seconds;
using osprey::msg::ManipulationGoal;
using osprey::msg::PlannerStatus;

enum Phase : int { kWait = 0, kTakeOff, kApproach, kGrasp, kRetrieve, kPlace, kRelease, kLand, kDone, kAbort };

const char* phase_name(int p) {
  static const char* names[] = {"wait",  "take_off", "approach", "grasp", "retrieve",
                                "place", "release",  "land",     "done",  "abort"};
  return p >= 0 && p <= kAbort ? names[p] : "?";
}

Eigen::Vector3d vec3(const osprey::Params& p, const char* name) {
  const std::vector<double> v = p.get_doubles(name);
  return {v[0], v[1], v[2]};
}

class PickAndPlace final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "pick_and_place";
    d.version = "1.0.0";
    d.description =
        "Pick-and-place mission: take off, approach and grasp the object, retrieve it, place it, land; aborts to a "
        "safe hover on solver failure, a lost object, excessive tilt, a stale state or a timeout";
    d.default_rate_hz = 50.0;
    d.params = {
        osprey::NestedModel::model_param("model YAML (URDF + rotors) for the kinematics (tip position): the plant's"),
        osprey::NestedModel::dynamics_model_param(),
        ParamSpec::string("tip_frame", "gripper_tip").describe("the gripper's tip frame"),
        ParamSpec::reals("grasp_offset", std::vector<double>{0.0, 0.0, 0.0})
            .length(3)
            .describe("grasp point relative to the object's origin, world axes [m]: the tip goes there"),
        ParamSpec::real("cruise_height", 1.2).range(0.1, 100).describe("take-off target height of the base [m]"),
        ParamSpec::real("takeoff_duration_s", 2.0).range(0.1, 60).describe("planned take-off time [s]"),
        ParamSpec::real("approach_duration_s", 3.0)
            .range(0.1, 60)
            .describe("planned time from the approach start to the tip at the grasp point [s] (paper: 2-5 s)"),
        ParamSpec::real("grasp_tolerance_m", 0.03)
            .range(1e-4, 1)
            .describe("tip error below which the gripper closes [m]"),
        ParamSpec::real("settle_timeout_s", 2.0)
            .range(0, 60)
            .describe("time after a planned arrival to get within tolerance before the phase fails [s]"),
        ParamSpec::real("carry_tolerance_m", 0.08)
            .range(1e-4, 1)
            .describe(
                "tip error that counts as arrived at the lift point while carrying [m]: the payload loads the arm"),
        ParamSpec::integer("max_corrections", 2)
            .range(0, 20)
            .describe(
                "after a planned arrival outside tolerance, replan to the same target from where the vehicle is, up to "
                "this many times per phase (model mismatch, wind)"),
        ParamSpec::real("correction_duration_s", 1.5).range(0.1, 60).describe("planned time of a correction [s]"),
        ParamSpec::real("close_timeout_s", 1.0).range(0.01, 60).describe("time for the gripper to report held [s]"),
        ParamSpec::integer("grasp_attempts", 3)
            .range(1, 20)
            .describe(
                "closings before a grasp fails: a gripper that closes without holding (a gust moved the tip during the "
                "stroke) reopens and the tip goes back to the grasp point"),
        ParamSpec::real("lift_height", 0.3).range(0.0, 10).describe("retrieve: lift the tip this much [m]"),
        ParamSpec::real("retrieve_duration_s", 1.5).range(0.1, 60).describe("planned lift time [s]"),
        ParamSpec::reals("place_position").length(3).describe("where the object's origin is to be placed, world [m]"),
        ParamSpec::real("place_duration_s", 3.0).range(0.1, 60).describe("planned transfer time [s]"),
        ParamSpec::real("release_height_m", 0.02)
            .range(0.0, 1.0)
            .describe("place: the object is brought this far above place_position and dropped [m] (set down on the "
                      "drop-off while still held, its friction on the stand would hold the tip off target)"),
        ParamSpec::real("release_tolerance_m", 0.02)
            .range(1e-4, 1)
            .describe("place: tip error below which the gripper opens over the drop-off point [m]"),
        ParamSpec::real("place_tolerance_m", 0.05)
            .range(1e-4, 10)
            .describe("placed: the released object rests within this distance of place_position [m]"),
        ParamSpec::real("release_wait_s", 1.0).range(0.0, 60).describe("wait after opening before measuring [s]"),
        ParamSpec::reals("land_position").length(3).describe("base target of the landing phase, world [m]"),
        ParamSpec::real("land_duration_s", 3.0).range(0.1, 60).describe("planned landing time [s]"),
        ParamSpec::real("base_tolerance_m", 0.1)
            .range(1e-4, 10)
            .describe("base position tolerance of take-off and landing [m]"),
        ParamSpec::real("max_tilt_deg", 45.0).range(1, 90).describe("abort above this tilt [deg]"),
        ParamSpec::real("object_lost_m", 0.1)
            .range(1e-3, 10)
            .describe("abort when a held object is farther than this from the grasp point [m]"),
        ParamSpec::real("retarget_m", 0.03)
            .range(1e-4, 10)
            .describe("approach: send a new goal when the object estimate moves more than this [m]"),
        ParamSpec::real("phase_timeout_s", 15.0).range(0.1, 600).describe("abort when a phase lasts longer [s]"),
        ParamSpec::real("stale_timeout_s", 0.2)
            .range(0.0, 60)
            .describe("abort when the state is invalid this long [s]"),
        ParamSpec::real("abort_hold_s", 2.0)
            .range(0.0, 60)
            .describe("hover this long after an abort, then end the run [s]"),
        ParamSpec::boolean("stop_when_done", true).describe("end the run when the mission finishes or aborts"),
        ParamSpec::real("link_timeout_s", 1.0)
            .range(1e-3, 60)
            .describe("the link to the vehicle is lost when its last heartbeat (input `link`) is older than this [s]; "
                      "set from "
                      "deploy.failsafe.timeout_s when `link` is in deploy.failsafe.link_inputs"),
    };
    d.ports = {
        osprey::input_spec<osprey::msg::MultibodyState>("state", "estimated vehicle and arm state", true),
        osprey::input_spec<osprey::msg::Pose>("object", "object pose (ground truth or vision)", true),
        osprey::input_spec<osprey::msg::GripperState>("gripper", "gripper state: held only when physically held", true),
        osprey::input_spec<PlannerStatus>("planner", "status of the planner answering the goals", true),
        osprey::input_spec<osprey::msg::Vector>(
            "vehicle",
            "the vehicle's on-board failsafe status (link_failsafe: data[0] 2 hold, 3 land): pause, and "
            "wait for a resume command"),
        osprey::input_spec<osprey::msg::Scalar>("command",
                                                "value >= 1: resume from the vehicle's state (osprey mission resume)"),
        osprey::input_spec<osprey::msg::Scalar>(
            "link",
            "the vehicle's heartbeats (fed by the deployed process, deploy.failsafe.link_inputs): none for "
            "link_timeout_s pauses the mission until the link is back and a resume command arrives"),
        osprey::output_spec<ManipulationGoal>("goal", "goals for the planner"),
        osprey::output_spec<osprey::msg::GripperCommand>("gripper_command", "open / close"),
        osprey::output_spec<osprey::msg::MissionStatus>("status", "phase and live checks, every step"),
        osprey::output_spec<osprey::msg::Scalar>("vehicle_command",
                                                 "1 on a resume: the on-board failsafe passes references again"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    kin_ = osprey::NestedModel::create(context(), p, "tip_frame");
    grasp_offset_ = vec3(p, "grasp_offset");
    cruise_height_ = p.get_double("cruise_height");
    takeoff_s_ = p.get_double("takeoff_duration_s");
    approach_s_ = p.get_double("approach_duration_s");
    grasp_tol_ = p.get_double("grasp_tolerance_m");
    settle_s_ = p.get_double("settle_timeout_s");
    close_s_ = p.get_double("close_timeout_s");
    grasp_attempts_ = static_cast<int>(p.get_int("grasp_attempts"));
    release_tol_ = p.get_double("release_tolerance_m");
    release_height_ = p.get_double("release_height_m");
    carry_tol_ = p.get_double("carry_tolerance_m");
    max_corrections_ = static_cast<int>(p.get_int("max_corrections"));
    correction_s_ = p.get_double("correction_duration_s");
    lift_ = p.get_double("lift_height");
    retrieve_s_ = p.get_double("retrieve_duration_s");
    place_ = vec3(p, "place_position");
    place_s_ = p.get_double("place_duration_s");
    place_tol_ = p.get_double("place_tolerance_m");
    release_s_ = p.get_double("release_wait_s");
    land_ = vec3(p, "land_position");
    land_s_ = p.get_double("land_duration_s");
    base_tol_ = p.get_double("base_tolerance_m");
    max_tilt_deg_ = p.get_double("max_tilt_deg");
    lost_m_ = p.get_double("object_lost_m");
    retarget_m_ = p.get_double("retarget_m");
    phase_timeout_s_ = p.get_double("phase_timeout_s");
    stale_s_ = p.get_double("stale_timeout_s");
    abort_hold_s_ = p.get_double("abort_hold_s");
    stop_when_done_ = p.get_bool("stop_when_done");
    link_timeout_ = osprey::from_seconds(p.get_double("link_timeout_s"));
  }

  void DoStep(Time t) override {
    now_ = t;
    read_inputs(t);
    const bool link_down = link_lost(t);
    if (link_down && !link_paused_ && phase_ != kDone && phase_ != kAbort) {
      // This side lost the vehicle (it holds on board after its own timeout): what arrives from it
      // is stale, so pause rather than judge the mission on it.
      link_paused_ = true;
      if (!paused_) {
        paused_ = true;
        paused_in_ = phase_;
      }
      context().logger().warn(std::string("link to the vehicle lost in ") + phase_name(paused_in_) +
                              " (no heartbeat for " + osprey::format_significant(to_seconds(t - last_link_), 3) +
                              " s): paused; waiting for the link and a resume command");
    }
    if (vehicle_holds() || link_paused_) {
      // The vehicle holds on board (a lost link, or a ground restart): the mission pauses until a
      // resume command, then continues from the vehicle's state.
      if (!paused_) {
        paused_ = true;
        paused_in_ = phase_;
        context().logger().warn(std::string("the vehicle holds on board (failsafe) in ") + phase_name(phase_) +
                                ": paused; waiting for a resume command (osprey mission resume)");
      }
      if (resume_requested_ && link_down) {
        context().logger().warn("resume command ignored: the link to the vehicle is down");
      } else if (resume_requested_ && have_state_ && state_valid_ && have_object_ && have_gripper_) {
        resume_from_state(t);
      }
      resume_requested_ = false;
      publish_status(t);
      return;
    }
    if (resume_requested_) {
      context().logger().info("resume command ignored: the vehicle does not hold");
      resume_requested_ = false;
    }
    if (phase_ != kWait && phase_ != kDone && phase_ != kAbort) safety_checks(t);
    switch (phase_) {
      case kWait: wait(t); break;
      case kTakeOff: take_off(t); break;
      case kApproach: approach(t); break;
      case kGrasp: grasp(t); break;
      case kRetrieve: retrieve(t); break;
      case kPlace: place(t); break;
      case kRelease: release(t); break;
      case kLand: land(t); break;
      case kDone:
        if (stop_when_done_ && !stop_sent_ && finish_vehicle(t)) {
          stop_sent_ = true;
          context().request_stop(placed_,
                                 placed_ ? "mission complete" : "mission complete, object not placed within tolerance");
        }
        break;
      case kAbort:
        if (stop_when_done_ && !stop_sent_ && to_seconds(t - phase_start_) >= abort_hold_s_ && finish_vehicle(t)) {
          stop_sent_ = true;
          context().request_stop(false,
                                 "mission aborted in " + std::string(phase_name(aborted_in_)) + ": " + abort_reason_);
        }
        break;
    }
    publish_status(t);
  }

  void DoDeactivate() override {
    auto& c = context();
    c.report("phase", osprey::Value::from_string(phase_name(phase_)));
    c.report("success", osprey::Value::from_bool(phase_ == kDone && placed_));
    c.report("grasped", osprey::Value::from_bool(grasped_));
    c.report("time_to_grasp_s", osprey::Value::from_double(time_to_grasp_s_));
    c.report("tip_error_at_grasp_m", osprey::Value::from_double(tip_error_at_grasp_));
    c.report("placed", osprey::Value::from_bool(placed_));
    c.report("placement_error_m", osprey::Value::from_double(placement_error_));
    c.report("max_tilt_deg", osprey::Value::from_double(max_tilt_seen_));
    c.report("mission_time_s",
             osprey::Value::from_double(mission_start_ >= 0 ? to_seconds(now_ - mission_start_) : 0.0));
    c.report("abort_reason", osprey::Value::from_string(abort_reason_));
    c.report("corrections", osprey::Value::from_int(corrections_total_));
    c.report("grasp_attempts", osprey::Value::from_int(attempts_));
    c.report("resumes", osprey::Value::from_int(resumes_));
    if (phase_ == kAbort) c.report("aborted_in", osprey::Value::from_string(phase_name(aborted_in_)));
  }

 private:
  void read_inputs(Time t) {
    if (auto s = state_in_.latest(); s && static_cast<int>(s->x.size()) == kin_.model->nx()) {
      state_valid_ = s->valid && s->x.allFinite();
      if (state_valid_) {
        x_ = s->x;
        have_state_ = true;
        last_valid_state_ = t;
        Eigen::Matrix3d R;
        kin_.model->frame_pose(x_, kin_.frame, tip_pos_, R, *kin_.data);
        const osprey::ConstStateView state(x_);
        const double c = std::clamp((state.orientation().normalized() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0);
        tilt_deg_ = std::acos(c) * 180.0 / M_PI;
        speed_ = state.linear_velocity().norm();  // |nu|, the base's linear speed
      }
    }
    if (auto o = object_in_.latest()) {
      object_ = o->position;
      have_object_ = true;
    }
    if (auto g = gripper_in_.latest()) {
      held_ = g->held;
      have_gripper_ = true;
    }
    if (auto pl = planner_in_.latest()) planner_ = *pl;
    if (auto v = vehicle_in_.latest(); v && !v->data.empty()) vehicle_status_ = static_cast<int>(v->data[0]);
    while (auto c = command_in_.take())
      if (c->value >= 1.0) resume_requested_ = true;
    while (link_in_.take()) last_link_ = t;
  }

  /// The deployed process feeds `link` with the vehicle's heartbeats: lost when the last is older
  /// than link_timeout_s (not before the first: the run starts once the vehicle is there).
  bool link_lost(Time t) const { return link_in_.connected() && last_link_ >= 0 && t - last_link_ > link_timeout_; }

  /// True when the run may end. A deployed mission (its `vehicle` input fed by the vehicle) first
  /// tells the vehicle's process for kFinishLinger_s that the mission ended (vehicle_command 2).
  bool finish_vehicle(Time t) {
    if (!vehicle_in_.connected()) return true;
    if (finish_from_ < 0) {
      finish_from_ = t;
      context().logger().info("mission ended: telling the vehicle's process (vehicle_command 2)");
    }
    auto c = std::make_shared<osprey::msg::Scalar>();
    c->stamp = t;
    c->value = 2.0;
    vehicle_command_.publish(std::move(c));
    return to_seconds(t - finish_from_) >= kFinishLinger_s;
  }

  /// link_failsafe reports hold (2) or land (3). Once resumed, until the vehicle reports pass again
  /// (the resume crosses the link), an old hold status is not a new hold.
  bool vehicle_holds() {
    const bool holds = vehicle_status_ == 2 || vehicle_status_ == 3;
    if (!holds) {
      resume_sent_ = false;
      return false;
    }
    return !resume_sent_;
  }

  /// Resumes after an on-board hold from what the vehicle reports: holding the object, place it;
  /// the object on the drop-off, land; otherwise approach it (again).
  void resume_from_state(Time t) {
    paused_ = false;
    link_paused_ = false;
    resume_sent_ = true;
    ++resumes_;
    auto c = std::make_shared<osprey::msg::Scalar>();
    c->stamp = t;
    c->value = 1.0;
    vehicle_command_.publish(std::move(c));
    if (mission_start_ < 0) mission_start_ = t;
    const bool on_pad = (object_ - place_).norm() <= place_tol_;
    context().logger().info(std::string("resume commanded (paused in ") + phase_name(paused_in_) + "): " +
                            (held_    ? "the gripper holds the object: place"
                             : on_pad ? "the object is placed: land"
                                      : "approach"));
    if (held_) {
      grasped_ = true;
      send_goal(t, ManipulationGoal::kTip, drop_off_point(), place_s_);
      return enter(kPlace, t);
    }
    if (on_pad) {
      placed_ = true;
      placement_error_ = (object_ - place_).norm();
      send_goal(t, ManipulationGoal::kBase, land_, land_s_);
      return enter(kLand, t);
    }
    start_approach(t);
  }

  void safety_checks(Time t) {
    max_tilt_seen_ = std::max(max_tilt_seen_, tilt_deg_);
    if (tilt_deg_ > max_tilt_deg_)
      return abort(t, "tilt " + osprey::format_significant(tilt_deg_, 3) + " deg > max_tilt_deg " +
                          osprey::format_significant(max_tilt_deg_, 3));
    if (to_seconds(t - last_valid_state_) > stale_s_)
      return abort(t, "no valid state for " + osprey::format_significant(to_seconds(t - last_valid_state_), 3) + " s");
    if (to_seconds(t - phase_start_) > phase_timeout_s_)
      return abort(t, std::string(phase_name(phase_)) + " timed out after " +
                          osprey::format_significant(phase_timeout_s_, 3) + " s");
    if (goal_sequence_ > 0 && planner_.goal_sequence == goal_sequence_ && planner_.state == PlannerStatus::kFailed)
      return abort(t, "the planner failed on goal " + std::to_string(goal_sequence_) + " (solver status " +
                          std::to_string(planner_.solver_status) + ")");
    // An object that drops off its stand before it is held is a failed grasp, not a target to chase.
    if ((phase_ == kApproach || phase_ == kGrasp) && !held_ && object_.z() < object_on_stand_.z() - lost_m_)
      return abort(t, "the object fell off its stand (" +
                          osprey::format_significant(object_on_stand_.z() - object_.z(), 3) + " m down)");
    if ((phase_ == kRetrieve || phase_ == kPlace) &&
        (!held_ || (object_ - (tip_pos_ - grasp_offset_)).norm() > lost_m_))
      return abort(t, held_ ? "the object is " +
                                  osprey::format_significant((object_ - (tip_pos_ - grasp_offset_)).norm(), 3) +
                                  " m from the gripper"
                            : "the gripper lost the object");
  }

  void enter(int phase, Time t) {
    context().logger().info(std::string("phase ") + phase_name(phase_) + " -> " + phase_name(phase) +
                            " at t = " + osprey::format_significant(to_seconds(t), 3) + " s");
    phase_ = phase;
    phase_start_ = t;
    corrections_ = 0;
  }

  void abort(Time t, const std::string& reason) {
    if (phase_ == kAbort) return;
    abort_reason_ = reason;
    aborted_in_ = phase_;
    context().logger().warn("abort in " + std::string(phase_name(phase_)) + ": " + reason + "; holding a hover");
    send_goal(t, ManipulationGoal::kHold, Eigen::Vector3d::Zero(), 0.0);
    enter(kAbort, t);
  }

  void send_goal(Time t, int kind, const Eigen::Vector3d& target, double duration) {
    auto g = std::make_shared<ManipulationGoal>();
    g->stamp = t;
    g->sequence = ++goal_sequence_;
    g->kind = kind;
    g->target = target;
    g->duration_s = duration;
    g->holding = held_;
    goal_target_ = target;
    goal_.publish(std::move(g));
  }

  void gripper(Time t, bool close) {
    auto c = std::make_shared<osprey::msg::GripperCommand>();
    c->stamp = t;
    c->close = close;
    gripper_out_.publish(std::move(c));
  }

  /// The planner has answered the current goal and its planned arrival time has passed.
  bool planner_arrived() const {
    return planner_.goal_sequence == goal_sequence_ && planner_.state == PlannerStatus::kArrived;
  }
  double since_arrival(Time t) {
    if (!planner_arrived()) {
      arrived_at_ = -1;
      return -1.0;
    }
    if (arrived_at_ < 0) arrived_at_ = t;
    return to_seconds(t - arrived_at_);
  }

  /// Arrived outside tolerance and settled for a moment: plan again from here to the same target
  /// (kind and target of the current goal). False when the corrections are used up.
  bool correct(Time t, double arrived, int kind) {
    if (arrived < 0.5 || corrections_ >= max_corrections_) return false;
    ++corrections_;
    ++corrections_total_;
    context().logger().info(std::string(phase_name(phase_)) + ": correction " + std::to_string(corrections_) +
                            " to the same target");
    send_goal(t, kind, goal_target_, correction_s_);
    arrived_at_ = -1;
    return true;
  }

  void wait(Time t) {
    if (!(have_state_ && state_valid_ && have_object_ && have_gripper_)) return;
    mission_start_ = t;
    gripper(t, false);
    home_ = osprey::ConstStateView(x_).position();
    send_goal(t, ManipulationGoal::kBase, Eigen::Vector3d(home_.x(), home_.y(), cruise_height_), takeoff_s_);
    enter(kTakeOff, t);
  }

  void take_off(Time t) {
    const double arrived = since_arrival(t);
    const double err = (osprey::ConstStateView(x_).position() - goal_target_).norm();
    if (arrived >= 0 && err < base_tol_ && speed_ < 0.2) return start_approach(t);
    if (correct(t, arrived, ManipulationGoal::kBase)) return;
    if (arrived > settle_s_)
      abort(t, "take-off: base " + osprey::format_significant(err, 3) + " m from the target after the planned arrival");
  }

  void start_approach(Time t) {
    approach_start_ = t;
    object_on_stand_ = object_;
    aim_at_grasp_point(t, approach_s_);
    enter(kApproach, t);
  }

  /// A tip goal to the object's current grasp point, planned to arrive in `duration` seconds.
  void aim_at_grasp_point(Time t, double duration) {
    grasp_point_ = object_ + grasp_offset_;
    send_goal(t, ManipulationGoal::kTip, grasp_point_, duration);
    arrival_time_ = t + osprey::from_seconds(duration);
  }

  /// Where the tip releases the object: over place_position by release_height_m.
  Eigen::Vector3d drop_off_point() const { return place_ + grasp_offset_ + Eigen::Vector3d(0, 0, release_height_); }

  void approach(Time t) {
    // A moving object estimate (vision) retargets the planner with the remaining time.
    const Eigen::Vector3d point = object_ + grasp_offset_;
    const double to_go = to_seconds(arrival_time_ - t);
    if ((point - grasp_point_).norm() > retarget_m_ && to_go > 0.3) {
      grasp_point_ = point;
      send_goal(t, ManipulationGoal::kTip, grasp_point_, to_go);
    }
    const double err = (tip_pos_ - grasp_point_).norm();
    tip_error_ = err;
    const double arrived = since_arrival(t);
    if (arrived >= 0 && err < grasp_tol_) {
      tip_error_at_grasp_ = err;
      ++attempts_;
      gripper(t, true);
      return enter(kGrasp, t);
    }
    if (err >= grasp_tol_ && correct(t, arrived, ManipulationGoal::kTip)) return;
    if (arrived > settle_s_)
      abort(t, "approach: tip " + osprey::format_significant(err, 3) + " m from the grasp point " +
                   osprey::format_significant(settle_s_, 3) + " s after the planned arrival");
  }

  void grasp(Time t) {
    tip_error_ = (tip_pos_ - grasp_point_).norm();
    if (held_) {
      time_to_grasp_s_ = to_seconds(t - approach_start_);
      object_at_grasp_ = object_;
      send_goal(t, ManipulationGoal::kTip, tip_pos_ + Eigen::Vector3d(0, 0, lift_), retrieve_s_);
      return enter(kRetrieve, t);
    }
    if (to_seconds(t - phase_start_) <= close_s_) return;
    if (attempts_ >= grasp_attempts_)
      return abort(t, "the gripper closed but does not hold the object (" + std::to_string(attempts_) + " attempts)");
    // Reopen and bring the tip back to the grasp point; the time to grasp still counts from the
    // first approach.
    context().logger().info("grasp attempt " + std::to_string(attempts_) +
                            ": the gripper closed without the object; reopening");
    gripper(t, false);
    aim_at_grasp_point(t, correction_s_);
    arrived_at_ = -1;
    enter(kApproach, t);
  }

  void retrieve(Time t) {
    tip_error_ = (tip_pos_ - goal_target_).norm();
    const double arrived = since_arrival(t);
    // Grasped: held, and lifted with the gripper (an object knocked off the stand is not).
    if (held_ && object_.z() > object_at_grasp_.z() + 0.5 * lift_) grasped_ = true;
    if (arrived >= 0 && tip_error_ < carry_tol_) {
      if (!grasped_) return abort(t, "retrieve: the object did not rise with the gripper");
      send_goal(t, ManipulationGoal::kTip, drop_off_point(), place_s_);
      return enter(kPlace, t);
    }
    if (correct(t, arrived, ManipulationGoal::kTip)) return;
    if (arrived > settle_s_)
      abort(t, "retrieve: tip " + osprey::format_significant(tip_error_, 3) +
                   " m from the lift point after the planned arrival");
  }

  void place(Time t) {
    tip_error_ = (tip_pos_ - goal_target_).norm();
    const double arrived = since_arrival(t);
    if (arrived >= 0 && tip_error_ < release_tol_) {
      gripper(t, false);
      return enter(kRelease, t);
    }
    if (correct(t, arrived, ManipulationGoal::kTip)) return;
    if (arrived > settle_s_)
      abort(t, "place: tip " + osprey::format_significant(tip_error_, 3) +
                   " m from the drop-off point after the planned arrival");
  }

  void release(Time t) {
    if (to_seconds(t - phase_start_) < release_s_) return;
    placement_error_ = (object_ - place_).norm();
    placed_ = !held_ && placement_error_ <= place_tol_;
    if (held_) return abort(t, "release: the gripper still holds the object");
    send_goal(t, ManipulationGoal::kBase, land_, land_s_);
    enter(kLand, t);
  }

  void land(Time t) {
    const double arrived = since_arrival(t);
    const double err = (osprey::ConstStateView(x_).position() - land_).norm();
    tip_error_ = err;
    if (arrived >= 0 && err < base_tol_ && speed_ < 0.2) {
      enter(kDone, t);
      if (stop_when_done_ && !stop_sent_ && finish_vehicle(t)) {
        stop_sent_ = true;
        context().request_stop(placed_,
                               placed_ ? "mission complete" : "mission complete, object not placed within tolerance");
      }
      return;
    }
    if (correct(t, arrived, ManipulationGoal::kBase)) return;
    if (arrived > settle_s_)
      abort(t,
            "land: base " + osprey::format_significant(err, 3) + " m from the landing point after the planned arrival");
  }

  void publish_status(Time t) {
    auto s = std::make_shared<osprey::msg::MissionStatus>();
    s->stamp = t;
    s->phase = phase_;
    s->phase_time_s = to_seconds(t - phase_start_);
    s->tip_error_m = tip_error_;
    s->tilt_deg = tilt_deg_;
    s->tip = tip_pos_;
    s->object = object_;
    s->holding = held_;
    s->aborted = phase_ == kAbort;
    status_out_.publish(std::move(s));
  }

  osprey::InputPort<osprey::msg::MultibodyState> state_in_{*this, "state"};
  osprey::InputPort<osprey::msg::Pose> object_in_{*this, "object"};
  osprey::InputPort<osprey::msg::GripperState> gripper_in_{*this, "gripper"};
  osprey::InputPort<PlannerStatus> planner_in_{*this, "planner"};
  osprey::OutputPort<ManipulationGoal> goal_{*this, "goal"};
  osprey::OutputPort<osprey::msg::GripperCommand> gripper_out_{*this, "gripper_command"};
  osprey::OutputPort<osprey::msg::MissionStatus> status_out_{*this, "status"};
  osprey::OutputPort<osprey::msg::Scalar> vehicle_command_{*this, "vehicle_command"};
  osprey::InputPort<osprey::msg::Vector> vehicle_in_{*this, "vehicle"};
  osprey::InputPort<osprey::msg::Scalar> command_in_{*this, "command"};
  osprey::InputPort<osprey::msg::Scalar> link_in_{*this, "link"};

  osprey::NestedModel kin_;  ///< the model, its workspace, the tip frame

  Eigen::Vector3d grasp_offset_, place_, land_;
  double carry_tol_ = 0.08, cruise_height_ = 1.2, takeoff_s_ = 2, approach_s_ = 3, grasp_tol_ = 0.03, settle_s_ = 2,
         close_s_ = 1;
  double lift_ = 0.3, retrieve_s_ = 1.5, place_s_ = 3, place_tol_ = 0.05, release_s_ = 1, land_s_ = 3;
  double base_tol_ = 0.1, max_tilt_deg_ = 45, lost_m_ = 0.1, retarget_m_ = 0.03, phase_timeout_s_ = 15;
  double stale_s_ = 0.2, abort_hold_s_ = 2;
  bool stop_when_done_ = true;

  int phase_ = kWait, aborted_in_ = kWait;
  Time now_ = 0, phase_start_ = 0, mission_start_ = -1, approach_start_ = 0, arrival_time_ = 0;
  Time last_valid_state_ = 0, arrived_at_ = -1;
  Eigen::VectorXd x_;
  Eigen::Vector3d tip_pos_ = Eigen::Vector3d::Zero(), object_ = Eigen::Vector3d::Zero(),
                  home_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d grasp_point_ = Eigen::Vector3d::Zero(), goal_target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_at_grasp_ = Eigen::Vector3d::Zero(), object_on_stand_ = Eigen::Vector3d::Zero();
  bool have_state_ = false, state_valid_ = false, have_object_ = false, have_gripper_ = false, held_ = false;
  double tilt_deg_ = 0, speed_ = 0, tip_error_ = 0, max_tilt_seen_ = 0;
  PlannerStatus planner_;
  std::int64_t goal_sequence_ = 0;
  bool stop_sent_ = false;
  int max_corrections_ = 2, corrections_ = 0;
  std::int64_t corrections_total_ = 0;
  double correction_s_ = 1.5, release_tol_ = 0.02, release_height_ = 0.02;
  int grasp_attempts_ = 3, attempts_ = 0;

  bool grasped_ = false, placed_ = false;
  int vehicle_status_ = -1, paused_in_ = kWait;
  bool paused_ = false, resume_requested_ = false, resume_sent_ = false, link_paused_ = false;
  Time last_link_ = -1, link_timeout_ = 0;
  std::int64_t resumes_ = 0;
  Time finish_from_ = -1;
  static constexpr double kFinishLinger_s = 0.3;
  double time_to_grasp_s_ = 0, tip_error_at_grasp_ = 0, placement_error_ = 0;
  std::string abort_reason_;
};

}  // namespace

OSPREY_PLUGIN(PickAndPlace)
