// Goals from a mission to a motion planner (the NMPC or a manual reference generator), and the
// planner's status. Planners answer a goal with msg::ReferenceTrajectory (osprey/messages/state.hpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// A manipulation goal. kind:
///   kTip   bring the gripper tip to `target` (world [m]) in `duration_s`, arriving at rest;
///   kBase  bring the base link origin to `target` in `duration_s`, arriving at rest and level;
///   kHold  hold the current pose (a safe hover; target and duration are ignored).
/// A planner acts on a goal once: a new goal has a larger `sequence`. `holding` tells the planner
/// that the gripper holds an object (a planner may then account for its mass).
struct ManipulationGoal {
  static constexpr std::string_view kTypeName = "osprey.msg.ManipulationGoal";
  static constexpr int kTip = 0;
  static constexpr int kBase = 1;
  static constexpr int kHold = 2;
  Time stamp = 0;
  std::int64_t sequence = 0;
  int kind = kHold;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double duration_s = 0.0;
  bool holding = false;

  OSPREY_FIELDS(sequence, kind, target, duration_s, holding)
};

/// A planner's state for the goal `goal_sequence`:
///   kIdle      no goal yet;   kPlanning  working on the first reference;
///   kTracking  a reference is out and the arrival time is ahead (time_to_go_s > 0);
///   kArrived   the reference's end time has passed (the planner holds its final state);
///   kFailed    no valid reference for this goal (the last good one stays in force).
/// Only deterministic quantities are published (no wall-clock solve times: a log must be
/// reproducible); solve-time statistics go to the run's summary.
struct PlannerStatus {
  static constexpr std::string_view kTypeName = "osprey.msg.PlannerStatus";
  static constexpr int kIdle = 0;
  static constexpr int kPlanning = 1;
  static constexpr int kTracking = 2;
  static constexpr int kArrived = 3;
  static constexpr int kFailed = 4;
  Time stamp = 0;
  std::int64_t goal_sequence = 0;
  int state = kIdle;
  double time_to_go_s = 0.0;
  std::int64_t solves = 0;                                ///< solves for this goal so far
  std::int64_t iterations = 0;                            ///< solver iterations of the last solve
  int solver_status = 0;                                  ///< osprey::SolverStatus of the last solve
  double cost = 0.0;                                      ///< cost of the last accepted solution
  Eigen::Vector3d planned_tip = Eigen::Vector3d::Zero();  ///< tip position at the reference's end

  OSPREY_FIELDS(goal_sequence, state, time_to_go_s, solves, iterations, solver_status, cost, planned_tip)
};

}  // namespace osprey::msg
