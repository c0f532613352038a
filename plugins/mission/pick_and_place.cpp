// pick_and_place: the mission of the paper's experiment (§IV), as a state machine over a planner
// (nmpc or manual_reference, both answer msg::ManipulationGoal) and the gripper:
//   wait -> take_off -> approach -> grasp -> retrieve -> place -> release -> land -> done,
// with timeouts and an abort to a safe hover on any failure (README.md lists the checks). This file
// is the plugin: parameters, ports, reports; mission_phases.* is the state machine.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mission_phases.hpp"
#include "osprey/component.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/format.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/nested_model.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"

namespace osprey::mission {
namespace {

using osprey::Time;
using osprey::msg::ManipulationGoal;
using osprey::msg::PlannerStatus;

Eigen::Vector3d vec3(const osprey::Params& p, const char* name) {
  const std::vector<double> v = p.get_doubles(name);
  return {v[0], v[1], v[2]};
}

class PickAndPlace final : public MissionPhases {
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
        ParamSpec::real("grasp_dwell_s", 0.0)
            .range(0.0, 10)
            .describe("approach: the tip stays within grasp_tolerance_m this long before the gripper closes [s] (a "
                      "vehicle under an autopilot's slower attitude loop is still pitching when the tip first "
                      "passes the grasp point: 0.5 m ahead, a 5 deg pitch moves it 4 cm)"),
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
        ParamSpec::real("planner_timeout_s", 0.5)
            .range(0.0, 60)
            .describe("deadline of the planner's status (input `planner`, every planner step): none for this long "
                      "aborts to a hover [s]; 0: no deadline"),
        ParamSpec::real("object_timeout_s", 0.0)
            .range(0.0, 60)
            .describe("approach: abort to a hover when the object estimate (input `object`) is older than this, e.g. "
                      "a camera that stopped [s]; 0: no check (a ground-truth object pose never stops)"),
        ParamSpec::real("abort_hold_s", 2.0)
            .range(0.0, 60)
            .describe("hover this long after an abort, then end the run [s]"),
        ParamSpec::real("engage_timeout_s", 20.0)
            .range(0.1, 600)
            .describe("with an autopilot (input `autopilot`): abort when it is not armed in OFFBOARD this long after "
                      "the mission asked it to engage [s]"),
        ParamSpec::string("state_loss_action", std::string("land"))
            .one_of({"hold", "land"})
            .describe("with an autopilot: when the state is invalid for stale_timeout_s (motion capture lost), the "
                      "autopilot takes over at once on its own estimate: land (NAV_LAND) or hold (AUTO.LOITER)"),
        ParamSpec::boolean("stop_when_done", true).describe("end the run when the mission finishes or aborts"),
        ParamSpec::real("link_timeout_s", 1.0)
            .range(1e-3, 60)
            .describe("the link to the vehicle is lost when its last heartbeat (input `link`) is older than this [s]; "
                      "set from "
                      "deploy.failsafe.timeout_s when `link` is in deploy.failsafe.link_inputs"),
    };
    d.reports = {
        {"phase", "final mission phase"},
        {"success", "the object was placed and the mission completed"},
        {"grasped", "the object was grasped"},
        {"time_to_grasp_s", "time from start to the grasp [s]"},
        {"tip_error_at_grasp_m", "gripper tip distance to the object at the grasp [m]"},
        {"placed", "the object was placed"},
        {"placement_error_m", "distance of the placed object to the drop-off [m]"},
        {"max_tilt_deg", "largest vehicle tilt seen [deg]"},
        {"mission_time_s", "time from start to the end of the mission [s]"},
        {"abort_reason", "why the mission aborted, empty otherwise"},
        {"corrections", "goal corrections sent"},
        {"grasp_attempts", "grasp attempts"},
        {"resumes", "resumes after a vehicle hold"},
        {"aborted_in", "phase the mission aborted in (only after an abort)"},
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
    planner_timeout_s_ = p.get_double("planner_timeout_s");
    object_timeout_s_ = p.get_double("object_timeout_s");
    abort_hold_s_ = p.get_double("abort_hold_s");
    stop_when_done_ = p.get_bool("stop_when_done");
    engage_timeout_s_ = p.get_double("engage_timeout_s");
    grasp_dwell_s_ = p.get_double("grasp_dwell_s");
    state_loss_land_ = p.get_string("state_loss_action") == "land";
    link_timeout_ = osprey::from_seconds(p.get_double("link_timeout_s"));
  }

  void DoStep(Time t) override {
    read_inputs(t);
    step_mission(t);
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
    if (const std::uint64_t n = object_in_.received(); n != object_received_) {
      object_received_ = n;
      last_object_ = t;
    }
    if (auto g = gripper_in_.latest()) {
      held_ = g->held;
      have_gripper_ = true;
    }
    if (auto pl = planner_in_.latest()) {
      planner_ = *pl;
      // A status with non-finite numbers is a planner that computes garbage (its reference too).
      planner_finite_ = std::isfinite(pl->time_to_go_s) && std::isfinite(pl->cost) && pl->planned_tip.allFinite();
    }
    if (const std::uint64_t n = planner_in_.received(); n != planner_received_) {
      planner_received_ = n;
      last_planner_ = t;
    }
    if (auto v = vehicle_in_.latest()) vehicle_holds_ = v->holds();
    while (auto c = command_in_.take())
      if (c->command == osprey::msg::MissionCommand::kResume) resume_requested_ = true;
    while (link_in_.take()) last_link_ = t;
    // The status is judged when it changes (the failure text is built once, not every step).
    if (auto sv = servos_in_.latest(); sv && (!have_servos_ || sv->data != last_servo_status_)) {
      last_servo_status_ = sv->data;
      servos_ok_ = true;
      servo_failure_.clear();
      for (std::size_t i = 0; i < sv->data.size(); ++i) {
        const double v = sv->data[i];
        if (v == 0.0) continue;
        servos_ok_ = false;
        if (servo_failure_.empty()) servo_failure_ = servo_problem(i, sv->data.size(), v);
      }
      have_servos_ = true;
    }
    if (auto a = autopilot_in_.latest()) {
      autopilot_ = *a;
      have_autopilot_ = true;
    }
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

  void publish_goal(std::shared_ptr<const ManipulationGoal> goal) override { goal_.publish(std::move(goal)); }
  void publish_gripper_command(std::shared_ptr<const osprey::msg::GripperCommand> command) override {
    gripper_out_.publish(std::move(command));
  }
  void publish_vehicle_command(std::shared_ptr<const osprey::msg::MissionCommand> command) override {
    vehicle_command_.publish(std::move(command));
  }
  void publish_autopilot_command(int command, Time t) override {
    auto c = std::make_shared<osprey::msg::VehicleCommand>();
    c->stamp = t;
    c->command = command;
    autopilot_command_.publish(std::move(c));
  }
  bool link_fed() const override { return link_in_.connected(); }
  bool autopilot_fed() const override { return autopilot_in_.connected(); }
  bool servos_fed() const override { return servos_in_.connected(); }

  /// "servo 3 of 3 (in id order): hardware error 0x20 (overload)" for the driver's servo_status value v.
  static std::string servo_problem(std::size_t i, std::size_t n, double v) {
    const std::string which = "servo " + std::to_string(i + 1) + " of " + std::to_string(n) + " (in id order): ";
    if (v == -1.0) return which + "no reply";
    if (v == -2.0) return which + "its setup failed";
    if (!(v > 0.0 && v < 256.0)) return which + "status " + osprey::format_significant(v, 4);
    const int bits = static_cast<int>(v);
    static constexpr std::pair<int, const char*> kErrors[] = {{0x01, "input voltage"},
                                                              {0x04, "overheating"},
                                                              {0x08, "motor encoder"},
                                                              {0x10, "electrical shock"},
                                                              {0x20, "overload"}};
    std::string names;
    for (const auto& [bit, name] : kErrors)
      if (bits & bit) names += (names.empty() ? "" : ", ") + std::string(name);
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", bits);
    return which + "hardware error " + hex + (names.empty() ? "" : " (" + names + ")");
  }
  bool vehicle_fed() const override { return vehicle_in_.connected(); }

  osprey::InputPort<osprey::msg::MultibodyState> state_in_{*this, "state", "estimated vehicle and arm state",
                                                           osprey::Need::Required};
  osprey::InputPort<osprey::msg::Pose> object_in_{*this, "object", "object pose (ground truth or vision)",
                                                  osprey::Need::Required};
  osprey::InputPort<osprey::msg::GripperState> gripper_in_{
      *this, "gripper", "gripper state: held only when physically held", osprey::Need::Required};
  osprey::InputPort<PlannerStatus> planner_in_{*this, "planner", "status of the planner answering the goals",
                                               osprey::Need::Required};
  osprey::InputPort<osprey::msg::FailsafeStatus> vehicle_in_{
      *this, "vehicle",
      "the vehicle's on-board failsafe status (link_failsafe): hold or land pauses, and waits for a resume command"};
  osprey::InputPort<osprey::msg::MissionCommand> command_in_{
      *this, "command", "resume: continue from the vehicle's state (osprey mission resume)"};
  osprey::InputPort<osprey::msg::Scalar> link_in_{
      *this, "link",
      "the vehicle's heartbeats (fed by the deployed process, deploy.failsafe.link_inputs): none for link_timeout_s "
      "pauses the mission until the link is back and a resume command arrives"};
  osprey::InputPort<osprey::msg::VehicleStatus> autopilot_in_{
      *this, "autopilot",
      "an autopilot driver's status (px4): the mission engages it before the take-off, aborts when it stops "
      "following the setpoints, and lands with the autopilot's landing"};
  osprey::InputPort<osprey::msg::Vector> servos_in_{
      *this, "servos",
      "the arm's servo status (dynamixel servo_status: 0 ok per servo): the mission starts when every servo is "
      "ready and aborts when one fails"};
  osprey::OutputPort<ManipulationGoal> goal_{*this, "goal", "goals for the planner"};
  osprey::OutputPort<osprey::msg::VehicleCommand> autopilot_command_{
      *this, "autopilot_command",
      "to the autopilot driver: engage (OFFBOARD, arm) before the take-off, land at the end"};
  osprey::OutputPort<osprey::msg::GripperCommand> gripper_out_{*this, "gripper_command", "open / close"};
  osprey::OutputPort<osprey::msg::MissionStatus> status_out_{*this, "status", "phase and live checks, every step"};
  osprey::OutputPort<osprey::msg::MissionCommand> vehicle_command_{
      *this, "vehicle_command", "resume: the on-board failsafe passes references again; finished: the mission ended"};

  std::vector<double> last_servo_status_;  ///< the servo status last judged
  osprey::NestedModel kin_;                ///< the model, its workspace, the tip frame
};

}  // namespace
}  // namespace osprey::mission

OSPREY_PLUGIN(osprey::mission::PickAndPlace)
