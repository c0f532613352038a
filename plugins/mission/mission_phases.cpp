#include "mission_phases.hpp"

#include <algorithm>
#include <cmath>

#include "osprey/format.hpp"
#include "osprey/state_view.hpp"

namespace osprey::mission {

using msg::ManipulationGoal;
using msg::PlannerStatus;

const char* phase_name(int p) {
  static const char* names[] = {"wait",  "take_off", "approach", "grasp", "retrieve",
                                "place", "release",  "land",     "done",  "abort"};
  return p >= 0 && p <= kAbort ? names[p] : "?";
}

void MissionPhases::step_mission(Time t) {
  now_ = t;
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
      if (takeover_ == kTakeoverHold && !hold_sent_) {
        hold_sent_ = true;
        context().logger().warn("handing the vehicle to the autopilot: AUTO.LOITER on its own estimate");
        publish_autopilot_command(msg::VehicleCommand::kHold, t);
      }
      if (takeover_ == kTakeoverLand && !autopilot_landed(t)) break;
      // With an autopilot that still flies the setpoints, the hover ends in its own landing.
      if (takeover_ == kTakeoverNone && to_seconds(t - phase_start_) >= abort_hold_s_ && autopilot_fed() &&
          (autopilot_landing_ || (autopilot_.armed && autopilot_.offboard)) && !autopilot_landed(t))
        break;
      if (stop_when_done_ && !stop_sent_ && to_seconds(t - phase_start_) >= abort_hold_s_ && finish_vehicle(t)) {
        stop_sent_ = true;
        context().request_stop(false,
                               "mission aborted in " + std::string(phase_name(aborted_in_)) + ": " + abort_reason_);
      }
      break;
  }
}

bool MissionPhases::link_lost(Time t) const { return link_fed() && last_link_ >= 0 && t - last_link_ > link_timeout_; }

bool MissionPhases::finish_vehicle(Time t) {
  if (!vehicle_fed()) return true;
  if (finish_from_ < 0) {
    finish_from_ = t;
    context().logger().info("mission ended: telling the vehicle's process (vehicle_command 2)");
  }
  auto c = std::make_shared<osprey::msg::MissionCommand>();
  c->stamp = t;
  c->command = osprey::msg::MissionCommand::kFinished;
  publish_vehicle_command(std::move(c));
  return to_seconds(t - finish_from_) >= kFinishLinger_s;
}

bool MissionPhases::vehicle_holds() {
  if (!vehicle_holds_) {
    resume_sent_ = false;
    return false;
  }
  return !resume_sent_;
}

void MissionPhases::resume_from_state(Time t) {
  paused_ = false;
  link_paused_ = false;
  resume_sent_ = true;
  ++resumes_;
  auto c = std::make_shared<osprey::msg::MissionCommand>();
  c->stamp = t;
  c->command = osprey::msg::MissionCommand::kResume;
  publish_vehicle_command(std::move(c));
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

void MissionPhases::safety_checks(Time t) {
  max_tilt_seen_ = std::max(max_tilt_seen_, tilt_deg_);
  if (tilt_deg_ > max_tilt_deg_)
    return abort(t, "tilt " + osprey::format_significant(tilt_deg_, 3) + " deg > max_tilt_deg " +
                        osprey::format_significant(max_tilt_deg_, 3));
  if (const std::string problem = autopilot_problem(); !problem.empty()) return abort(t, problem);
  if (servos_fed() && !servo_failure_.empty()) return abort(t, "the arm's " + servo_failure_);
  if (to_seconds(t - last_valid_state_) > stale_s_) {
    // Blind: with an autopilot, its own estimate takes over at once (hold or land).
    if (autopilot_fed()) takeover_ = state_loss_land_ ? kTakeoverLand : kTakeoverHold;
    return abort(t, "no valid state for " + osprey::format_significant(to_seconds(t - last_valid_state_), 3) + " s");
  }
  if (to_seconds(t - phase_start_) > phase_timeout_s_)
    return abort(t, std::string(phase_name(phase_)) + " timed out after " +
                        osprey::format_significant(phase_timeout_s_, 3) + " s");
  if (goal_sequence_ > 0 && planner_.goal_sequence == goal_sequence_ && planner_.state == PlannerStatus::kFailed)
    return abort(t, "the planner failed on goal " + std::to_string(goal_sequence_) + " (solver status " +
                        std::to_string(planner_.solver_status) + ")");
  if (!planner_finite_) return abort(t, "the planner reports non-finite numbers (time to go, cost or planned tip)");
  if (planner_timeout_s_ > 0 && last_planner_ >= 0 && to_seconds(t - last_planner_) > planner_timeout_s_)
    return abort(t, "the planner missed its deadline: no status for " +
                        osprey::format_significant(to_seconds(t - last_planner_), 3) + " s (planner_timeout_s " +
                        osprey::format_significant(planner_timeout_s_, 3) + ")");
  if (phase_ == kApproach && object_timeout_s_ > 0 && last_object_ >= 0 &&
      to_seconds(t - last_object_) > object_timeout_s_)
    return abort(t, "the object estimate is stale: none for " +
                        osprey::format_significant(to_seconds(t - last_object_), 3) + " s (object_timeout_s " +
                        osprey::format_significant(object_timeout_s_, 3) + ")");
  // An object that drops off its stand before it is held is a failed grasp, not a target to chase.
  if ((phase_ == kApproach || phase_ == kGrasp) && !held_ && object_.z() < object_on_stand_.z() - lost_m_)
    return abort(t, "the object fell off its stand (" +
                        osprey::format_significant(object_on_stand_.z() - object_.z(), 3) + " m down)");
  if ((phase_ == kRetrieve || phase_ == kPlace) && (!held_ || (object_ - (tip_pos_ - grasp_offset_)).norm() > lost_m_))
    return abort(t, held_ ? "the object is " +
                                osprey::format_significant((object_ - (tip_pos_ - grasp_offset_)).norm(), 3) +
                                " m from the gripper"
                          : "the gripper lost the object");
}

void MissionPhases::enter(int phase, Time t) {
  context().logger().info(std::string("phase ") + phase_name(phase_) + " -> " + phase_name(phase) +
                          " at t = " + osprey::format_significant(to_seconds(t), 3) + " s");
  phase_ = phase;
  phase_start_ = t;
  corrections_ = 0;
}

void MissionPhases::abort(Time t, const std::string& reason) {
  if (phase_ == kAbort) return;
  abort_reason_ = reason;
  aborted_in_ = phase_;
  context().logger().warn("abort in " + std::string(phase_name(phase_)) + ": " + reason + "; holding a hover");
  send_goal(t, ManipulationGoal::kHold, Eigen::Vector3d::Zero(), 0.0);
  enter(kAbort, t);
}

void MissionPhases::send_goal(Time t, int kind, const Eigen::Vector3d& target, double duration) {
  auto g = std::make_shared<ManipulationGoal>();
  g->stamp = t;
  g->sequence = ++goal_sequence_;
  g->kind = kind;
  g->target = target;
  g->duration_s = duration;
  g->holding = held_;
  goal_target_ = target;
  publish_goal(std::move(g));
}

void MissionPhases::gripper(Time t, bool close) {
  auto c = std::make_shared<osprey::msg::GripperCommand>();
  c->stamp = t;
  c->close = close;
  publish_gripper_command(std::move(c));
}

bool MissionPhases::planner_arrived() const {
  return planner_.goal_sequence == goal_sequence_ && planner_.state == PlannerStatus::kArrived;
}

double MissionPhases::since_arrival(Time t) {
  if (!planner_arrived()) {
    arrived_at_ = -1;
    return -1.0;
  }
  if (arrived_at_ < 0) arrived_at_ = t;
  return to_seconds(t - arrived_at_);
}

bool MissionPhases::correct(Time t, double arrived, int kind) {
  if (arrived < 0.5 || corrections_ >= max_corrections_) return false;
  ++corrections_;
  ++corrections_total_;
  context().logger().info(std::string(phase_name(phase_)) + ": correction " + std::to_string(corrections_) +
                          " to the same target");
  send_goal(t, kind, goal_target_, correction_s_);
  arrived_at_ = -1;
  return true;
}

void MissionPhases::correct_or_abort(Time t, double arrived, int kind, double error, const std::string& what,
                                     const std::string& where) {
  if (correct(t, arrived, kind)) return;
  if (arrived > settle_s_)
    abort(t, what + " " + osprey::format_significant(error, 3) + " m from " + where + " after the planned arrival");
}

void MissionPhases::wait(Time t) {
  if (!(have_state_ && state_valid_ && have_object_ && have_gripper_)) return;
  if (servos_fed() && !(have_servos_ && servos_ok_)) {  // the arm's servos first: their setup
    if (servo_wait_from_ < 0) servo_wait_from_ = t;
    if (to_seconds(t - servo_wait_from_) > engage_timeout_s_)
      abort(t, "the arm's servos are not ready after " + osprey::format_significant(engage_timeout_s_, 3) +
                   " s (engage_timeout_s): " + (have_servos_ ? servo_failure_ : std::string("no servo status")));
    return;
  }
  if (autopilot_fed() && !autopilot_engaged(t)) return;
  mission_start_ = t;
  gripper(t, false);
  home_ = osprey::ConstStateView(x_).position();
  send_goal(t, ManipulationGoal::kBase, Eigen::Vector3d(home_.x(), home_.y(), cruise_height_), takeoff_s_);
  enter(kTakeOff, t);
}

void MissionPhases::take_off(Time t) {
  const double arrived = since_arrival(t);
  const double err = (osprey::ConstStateView(x_).position() - goal_target_).norm();
  if (arrived >= 0 && err < base_tol_ && speed_ < 0.2) return start_approach(t);
  correct_or_abort(t, arrived, ManipulationGoal::kBase, err, "take-off: base", "the target");
}

void MissionPhases::start_approach(Time t) {
  approach_start_ = t;
  object_on_stand_ = object_;
  aim_at_grasp_point(t, approach_s_);
  enter(kApproach, t);
}

void MissionPhases::aim_at_grasp_point(Time t, double duration) {
  grasp_point_ = object_ + grasp_offset_;
  send_goal(t, ManipulationGoal::kTip, grasp_point_, duration);
  arrival_time_ = t + osprey::from_seconds(duration);
}

Eigen::Vector3d MissionPhases::drop_off_point() const {
  return place_ + grasp_offset_ + Eigen::Vector3d(0, 0, release_height_);
}

void MissionPhases::approach(Time t) {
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
  // Within tolerance for grasp_dwell_s without a break (the base settled, not passing through).
  if (arrived >= 0 && err < grasp_tol_) {
    if (within_since_ < 0) within_since_ = t;
  } else {
    within_since_ = -1;
  }
  if (within_since_ >= 0 && to_seconds(t - within_since_) >= grasp_dwell_s_) {
    within_since_ = -1;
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

void MissionPhases::grasp(Time t) {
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

void MissionPhases::retrieve(Time t) {
  tip_error_ = (tip_pos_ - goal_target_).norm();
  const double arrived = since_arrival(t);
  // Grasped: held, and lifted with the gripper (an object knocked off the stand is not).
  if (held_ && object_.z() > object_at_grasp_.z() + 0.5 * lift_) grasped_ = true;
  if (arrived >= 0 && tip_error_ < carry_tol_) {
    if (!grasped_) return abort(t, "retrieve: the object did not rise with the gripper");
    send_goal(t, ManipulationGoal::kTip, drop_off_point(), place_s_);
    return enter(kPlace, t);
  }
  correct_or_abort(t, arrived, ManipulationGoal::kTip, tip_error_, "retrieve: tip", "the lift point");
}

void MissionPhases::place(Time t) {
  tip_error_ = (tip_pos_ - goal_target_).norm();
  const double arrived = since_arrival(t);
  if (arrived >= 0 && tip_error_ < release_tol_) {
    gripper(t, false);
    return enter(kRelease, t);
  }
  correct_or_abort(t, arrived, ManipulationGoal::kTip, tip_error_, "place: tip", "the drop-off point");
}

void MissionPhases::release(Time t) {
  if (to_seconds(t - phase_start_) < release_s_) return;
  placement_error_ = (object_ - place_).norm();
  placed_ = !held_ && placement_error_ <= place_tol_;
  if (held_) return abort(t, "release: the gripper still holds the object");
  send_goal(t, ManipulationGoal::kBase, land_, land_s_);
  enter(kLand, t);
}

void MissionPhases::land(Time t) {
  const double arrived = since_arrival(t);
  const double err = (osprey::ConstStateView(x_).position() - land_).norm();
  tip_error_ = err;
  if (autopilot_landing_ || (arrived >= 0 && err < base_tol_ && speed_ < 0.2)) {
    if (autopilot_fed() && !autopilot_landed(t)) return;
    enter(kDone, t);
    if (stop_when_done_ && !stop_sent_ && finish_vehicle(t)) {
      stop_sent_ = true;
      context().request_stop(placed_,
                             placed_ ? "mission complete" : "mission complete, object not placed within tolerance");
    }
    return;
  }
  correct_or_abort(t, arrived, ManipulationGoal::kBase, err, "land: base", "the landing point");
}

bool MissionPhases::autopilot_engaged(Time t) {
  if (engage_from_ < 0) engage_from_ = t;
  const double waited = to_seconds(t - engage_from_);
  if (have_autopilot_ && autopilot_.engage_state == msg::VehicleStatus::kEngaged) {
    context().logger().info("the autopilot is armed in OFFBOARD after " + osprey::format_significant(waited, 3) +
                            " s: take-off");
    return true;
  }
  if (have_autopilot_ && autopilot_.connected && !engage_sent_) {
    engage_sent_ = true;
    context().logger().info("asking the autopilot to engage (setpoints for > 1 s, OFFBOARD, arm)");
    publish_autopilot_command(msg::VehicleCommand::kEngage, t);
  }
  if (engage_sent_ && autopilot_.engage_state == msg::VehicleStatus::kFailed) {
    abort(t, "the autopilot did not engage: command " + std::to_string(autopilot_.last_command) +
                 (autopilot_.last_result == msg::VehicleStatus::kResultTimeout
                      ? " timed out"
                      : " refused with MAV_RESULT " + std::to_string(autopilot_.last_result)) +
                 " (the px4 driver's log has PX4's reason)");
    return false;
  }
  if (waited > engage_timeout_s_)
    abort(t, std::string(!have_autopilot_ || !autopilot_.connected ? "no autopilot connected"
                                                                   : "the autopilot is not armed in OFFBOARD") +
                 " after " + osprey::format_significant(engage_timeout_s_, 3) + " s (engage_timeout_s)");
  return false;
}

std::string MissionPhases::autopilot_problem() const {
  if (!autopilot_fed() || autopilot_landing_) return {};
  if (!have_autopilot_ || !autopilot_.connected) return "the link to the autopilot is lost";
  if (!autopilot_.offboard)
    return "the autopilot left OFFBOARD (custom mode " + std::to_string(autopilot_.custom_mode) + ")";
  if (!autopilot_.armed) return "the autopilot disarmed";
  return {};
}

bool MissionPhases::autopilot_landed(Time t) {
  if (!autopilot_landing_) {
    autopilot_landing_ = true;
    landing_from_ = t;
    context().logger().info("handing over to the autopilot's landing (NAV_LAND)");
    publish_autopilot_command(msg::VehicleCommand::kLand, t);
  }
  if (have_autopilot_ && autopilot_.connected && !autopilot_.armed) {
    context().logger().info("the autopilot landed and disarmed " +
                            osprey::format_significant(to_seconds(t - landing_from_), 3) + " s after NAV_LAND");
    return true;
  }
  if (to_seconds(t - landing_from_) > kLandingTimeout_s) {
    context().logger().warn("the autopilot has not disarmed " + osprey::format_significant(kLandingTimeout_s, 3) +
                            " s after NAV_LAND: the mission ends, the autopilot keeps the vehicle");
    return true;
  }
  return false;
}

}  // namespace osprey::mission
