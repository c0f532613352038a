// The pick-and-place mission's state machine (the paper's experiment, §IV): the phases
//   wait -> take_off -> approach -> grasp -> retrieve -> place -> release -> land -> done,
// the safety checks that abort to a safe hover, and, in a split deployment, the pause on a lost
// link or an on-board hold and the resume from the vehicle's state. The plugin around it
// (pick_and_place.cpp) owns the ports: it reads the inputs into the state below and publishes what
// the machine sends through the publish_* hooks.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "osprey/component.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/time.hpp"

namespace osprey::mission {

enum Phase : int { kWait = 0, kTakeOff, kApproach, kGrasp, kRetrieve, kPlace, kRelease, kLand, kDone, kAbort };

/// "wait", "take_off", ... ("?" for another value).
const char* phase_name(int p);

class MissionPhases : public Component {
 protected:
  /// One step at t, after the plugin has read its inputs: the link's pause and resume, the safety
  /// checks, then the current phase.
  void step_mission(Time t);

  // What the mission sends goes out through the plugin's ports.
  virtual void publish_goal(std::shared_ptr<const msg::ManipulationGoal> goal) = 0;
  virtual void publish_gripper_command(std::shared_ptr<const msg::GripperCommand> command) = 0;
  virtual void publish_vehicle_command(std::shared_ptr<const msg::MissionCommand> command) = 0;
  /// A command to the autopilot's driver (msg::VehicleCommand kEngage, kLand).
  virtual void publish_autopilot_command(int command, Time t) = 0;
  /// The deployment feeds input `link` with the vehicle's heartbeats.
  virtual bool link_fed() const = 0;
  /// Input `autopilot` is connected to an autopilot driver's status (px4): the mission engages
  /// the autopilot (OFFBOARD, arm) before the take-off, watches that it stays engaged, and lands
  /// with the autopilot's own landing.
  virtual bool autopilot_fed() const = 0;
  /// Input `servos` is connected to the arm's servo driver's status: the mission waits until every
  /// servo is ready, and aborts when one fails.
  virtual bool servos_fed() const = 0;
  /// Input `vehicle` is connected to the vehicle's failsafe status.
  virtual bool vehicle_fed() const = 0;

  /// The deployed process feeds `link` with the vehicle's heartbeats: lost when the last is older
  /// than link_timeout_s (not before the first: the run starts once the vehicle is there).
  bool link_lost(Time t) const;
  /// True when the run may end. A deployed mission (its `vehicle` input fed by the vehicle) first
  /// tells the vehicle's process for kFinishLinger_s that the mission ended (vehicle_command 2).
  bool finish_vehicle(Time t);
  /// link_failsafe reports hold or land. Once resumed, until the vehicle reports pass again (the
  /// resume crosses the link), an old hold status is not a new hold.
  bool vehicle_holds();
  /// Resumes after an on-board hold from what the vehicle reports: holding the object, place it;
  /// the object on the drop-off, land; otherwise approach it (again).
  void resume_from_state(Time t);
  void safety_checks(Time t);
  void enter(int phase, Time t);
  void abort(Time t, const std::string& reason);
  void send_goal(Time t, int kind, const Eigen::Vector3d& target, double duration);
  void gripper(Time t, bool close);
  /// The planner has answered the current goal and its planned arrival time has passed.
  bool planner_arrived() const;
  double since_arrival(Time t);
  /// Arrived outside tolerance and settled for a moment: plan again from here to the same target
  /// (kind and target of the current goal). False when the corrections are used up.
  bool correct(Time t, double arrived, int kind);
  /// correct(), and when no correction is left and the arrival is `settle` seconds past: abort with
  /// "<what> <error> m from <where> after the planned arrival".
  void correct_or_abort(Time t, double arrived, int kind, double error, const std::string& what,
                        const std::string& where);
  void wait(Time t);
  /// With an autopilot: asks it to engage and true once it is armed in OFFBOARD; aborts when it
  /// refuses or does not answer within engage_timeout_s.
  bool autopilot_engaged(Time t);
  /// With an autopilot, in flight: the reason it no longer follows the setpoints, empty if it does.
  std::string autopilot_problem() const;
  /// Hands the vehicle to the autopilot's landing (NAV_LAND) once; true when it has disarmed on the
  /// ground.
  bool autopilot_landed(Time t);
  void take_off(Time t);
  void start_approach(Time t);
  /// A tip goal to the object's current grasp point, planned to arrive in `duration` seconds.
  void aim_at_grasp_point(Time t, double duration);
  /// Where the tip releases the object: over place_position by release_height_m.
  Eigen::Vector3d drop_off_point() const;
  void approach(Time t);
  void grasp(Time t);
  void retrieve(Time t);
  void place(Time t);
  void release(Time t);
  void land(Time t);

  // Settings (the plugin's parameters).
  Eigen::Vector3d grasp_offset_, place_, land_;
  double carry_tol_ = 0.08, cruise_height_ = 1.2, takeoff_s_ = 2, approach_s_ = 3, grasp_tol_ = 0.03, settle_s_ = 2,
         close_s_ = 1;
  double lift_ = 0.3, retrieve_s_ = 1.5, place_s_ = 3, place_tol_ = 0.05, release_s_ = 1, land_s_ = 3;
  double base_tol_ = 0.1, max_tilt_deg_ = 45, lost_m_ = 0.1, retarget_m_ = 0.03, phase_timeout_s_ = 15;
  double stale_s_ = 0.2, abort_hold_s_ = 2, planner_timeout_s_ = 0.5;
  bool planner_finite_ = true;
  std::uint64_t planner_received_ = 0;
  Time last_planner_ = -1;  ///< when the last planner status arrived (-1: none yet)
  double object_timeout_s_ = 0;
  std::uint64_t object_received_ = 0;
  Time last_object_ = -1;  ///< when the last object estimate arrived (-1: none yet)
  bool stop_when_done_ = true;
  double engage_timeout_s_ = 20.0;
  double grasp_dwell_s_ = 0.0;
  bool state_loss_land_ = true;  ///< with an autopilot, a lost state: land (else hold, AUTO.LOITER)
  enum Takeover { kTakeoverNone, kTakeoverHold, kTakeoverLand };
  Takeover takeover_ = kTakeoverNone;  ///< the abort hands the vehicle to the autopilot at once
  bool hold_sent_ = false;
  Time within_since_ = -1;        ///< approach: since when the tip has stayed within the grasp tolerance
  msg::VehicleStatus autopilot_;  ///< the driver's last status (when autopilot_fed())
  bool have_autopilot_ = false;
  bool have_servos_ = false, servos_ok_ = false;
  std::string servo_failure_;  ///< the first failed servo of the last servo status, empty if none
  Time servo_wait_from_ = -1;
  bool engage_sent_ = false;        ///< kEngage sent (once: the driver retries its commands itself)
  Time engage_from_ = -1;           ///< when the mission started waiting for the engagement
  bool autopilot_landing_ = false;  ///< kLand sent: the autopilot lands, setpoints are ignored
  Time landing_from_ = -1;
  static constexpr double kLandingTimeout_s = 30.0;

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
  msg::PlannerStatus planner_;
  std::int64_t goal_sequence_ = 0;
  bool stop_sent_ = false;
  int max_corrections_ = 2, corrections_ = 0;
  std::int64_t corrections_total_ = 0;
  double correction_s_ = 1.5, release_tol_ = 0.02, release_height_ = 0.02;
  int grasp_attempts_ = 3, attempts_ = 0;

  bool grasped_ = false, placed_ = false;
  int paused_in_ = kWait;
  bool vehicle_holds_ = false;  ///< the vehicle's failsafe status says hold or land
  bool paused_ = false, resume_requested_ = false, resume_sent_ = false, link_paused_ = false;
  Time last_link_ = -1, link_timeout_ = 0;
  std::int64_t resumes_ = 0;
  Time finish_from_ = -1;
  static constexpr double kFinishLinger_s = 0.3;
  double time_to_grasp_s_ = 0, tip_error_at_grasp_ = 0, placement_error_ = 0;
  std::string abort_reason_;
};

}  // namespace osprey::mission
