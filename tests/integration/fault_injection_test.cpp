// Injected faults (docs/reliability.md, "Fault injection", "Faults and reactions") on the main
// job, configs/graphs/sim_pick_and_place.yaml, in sim time (the stalled planner in real time):
// each fault starts in the approach (take-off ends at about 1.8 s, the grasp is at 4.7 s) and the
// system's reaction is asserted from summary.json, run.json and the recorded log. No fault may
// leave a motor command non-finite: every run checks the whole actuator log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "osprey/core/recorder.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGraph = "configs/graphs/sim_pick_and_place.yaml";

struct FaultRun {
  TempDir dir;
  CommandResult cli;
  nlohmann::json summary, run;

  TopicLog log(const std::string& topic) const { return read_topic_log(dir.path() / "log" / (topic + ".csv")); }
};

/// `osprey run` of the main job with `args` (--fault ..., --duration ...).
void run_faulted(FaultRun& r, const std::string& args) {
  r.summary = run_graph_cli(kGraph, r.dir.path(), args, &r.cli);
  const std::string run = read_file(r.dir.path() / "run.json");
  ASSERT_FALSE(run.empty()) << r.cli.output;
  r.run = nlohmann::json::parse(run);
}

/// Every value of every actuator command the run recorded (rotors and arm, every shape's file) is
/// finite.
void expect_finite_actuators(const FaultRun& r) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(r.dir.path() / "log")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("controller.rotors", 0) != 0 && name.rfind("arm.command", 0) != 0) continue;
    const TopicLog log = read_topic_log(e.path());
    ++files;
    EXPECT_GT(log.rows.size(), 10u) << name;
    for (std::size_t i = 0; i < log.rows.size(); ++i)
      for (std::size_t c = 0; c < log.rows[i].size(); ++c)
        ASSERT_TRUE(std::isfinite(log.rows[i][c])) << name << " row " << i << " column " << log.columns[c];
  }
  EXPECT_GE(files, 2);
}

/// The run.json record of the only injected fault: it fired at `at`.
void expect_fired(const FaultRun& r, const std::string& kind, double at) {
  ASSERT_EQ(r.run["faults"].size(), 1u) << r.run.dump(2);
  const nlohmann::json& f = r.run["faults"][0];
  EXPECT_EQ(f["kind"], kind);
  ASSERT_TRUE(f["fired"].get<bool>()) << f.dump();
  EXPECT_NEAR(f["fired_at_s"].get<double>(), at, 0.011) << f.dump();
  EXPECT_GT(f["affected"].get<int>(), 0);
}

/// The base's true height and speed over the last `seconds` of the run: the vehicle holds (or
/// descends slowly), it does not fall or fly off.
void expect_holds_or_lands(const FaultRun& r, double seconds) {
  const TopicLog truth = r.log("plant.truth_state");
  ASSERT_FALSE(truth.rows.empty());
  const double end = truth.rows.back()[0];
  // x = (p, quaternion, r, omega, nu, r_dot): nu, the base's linear velocity, starts at 10 + n.
  const std::size_t x0 = truth.column("x.0");
  const std::size_t n = (truth.columns.size() - x0 - 1 - 13) / 2;  // the last column is `valid`
  const std::size_t z = x0 + 2, nu = x0 + 10 + n;
  for (const auto& row : truth.rows) {
    if (row[0] < end - seconds * 1e9) continue;
    EXPECT_GT(row[z], 0.2) << "t = " << row[0] * 1e-9;
    for (std::size_t i = 0; i < 3; ++i) EXPECT_LT(std::abs(row[nu + i]), 1.5) << "t = " << row[0] * 1e-9;
  }
}

/// The base's true world-frame vertical velocity and tilt from the vertical [rad] of a
/// plant.truth_state row (x = (p, quaternion wxyz, r, omega, nu, r_dot)).
struct TruthMotion {
  double vz = 0, tilt = 0;
};
TruthMotion truth_motion(const TopicLog& truth, const std::vector<double>& row) {
  const std::size_t x0 = truth.column("x.0");
  const std::size_t n = (truth.columns.size() - x0 - 1 - 13) / 2;
  const double w = row[x0 + 3], a = row[x0 + 4], b = row[x0 + 5], c = row[x0 + 6];
  // The third row of R(q): the world z components of the body axes.
  const double r20 = 2 * (a * c - w * b), r21 = 2 * (b * c + w * a), r22 = 1 - 2 * (a * a + b * b);
  const std::size_t nu = x0 + 10 + n;
  return {r20 * row[nu] + r21 * row[nu + 1] + r22 * row[nu + 2], std::acos(std::clamp(r22, -1.0, 1.0))};
}

/// The controller's landing on the IMU alone after the state was lost at `at` (inertial descent,
/// plugins/feedback_linearization, docs/reliability.md), asserted from the logs: descent speed,
/// touchdown speed (truth), tilt, finite commands, idle rotors and the base at rest on the ground;
/// with `steady` (the mission aborted: the planner holds) also the descent at 0.5 m/s in its
/// steady part and the arm's command held.
void expect_lands_on_the_imu(const FaultRun& r, double at, bool steady) {
  const nlohmann::json& controller = r.run["reports"]["controller"];
  EXPECT_GT(controller["descent_steps"].get<int>(), 0) << controller.dump();
  const double touchdown = controller["touchdown_s"].get<double>();
  EXPECT_GT(touchdown, at + 2.0) << controller.dump();
  EXPECT_LT(touchdown, at + 7.0) << controller.dump();
  expect_finite_actuators(r);

  // From the fault to touchdown: level within 10 degrees, never faster down than 0.7 m/s,
  // and (`steady`) in the steady part of the descent (from 1 s after it reached 0.45 m/s down to
  // 0.2 s before touchdown) at 0.5 m/s within 0.05.
  const TopicLog truth = r.log("plant.truth_state");
  const std::size_t z = truth.column("x.2");
  double max_down = 0, max_tilt = 0, z_at_fault = 0, touchdown_speed = 0, fast_since = -1;
  for (const auto& row : truth.rows) {
    const double t = row[0] * 1e-9;
    const TruthMotion m = truth_motion(truth, row);
    if (t <= at) z_at_fault = row[z];
    if (t < at || t > touchdown) continue;
    max_down = std::max(max_down, -m.vz);
    max_tilt = std::max(max_tilt, m.tilt);
    if (t >= touchdown - 0.1) touchdown_speed = std::max(touchdown_speed, -m.vz);
    if (fast_since < 0 && -m.vz > 0.45) fast_since = t;
    if (steady && fast_since > 0 && t > fast_since + 1.0 && t < touchdown - 0.2) {
      EXPECT_NEAR(-m.vz, 0.5, 0.05) << "t = " << t;
    }
  }
  if (steady) {
    EXPECT_GT(fast_since, 0);
  }
  EXPECT_LT(max_down, 0.7);
  EXPECT_LT(touchdown_speed, 0.7);
  EXPECT_GT(touchdown_speed, 0.3);  // it touched down descending, not hovering
  EXPECT_LT(max_tilt, 10.0 * std::numbers::pi / 180.0);
  EXPECT_GT(z_at_fault, 0.9);

  // After touchdown: the rotors at their minimum (0 for this model's rotors) to the end of the
  // run, the base on the ground at rest (it lies on the arm and a rotor disc: no landing legs).
  const TopicLog rotors = r.log("controller.rotors");
  std::size_t idle_rows = 0;
  for (const auto& row : rotors.rows) {
    if (row[0] * 1e-9 < touchdown) continue;
    ++idle_rows;
    for (std::size_t c = 1; c < row.size(); ++c) ASSERT_EQ(row[c], 0.0) << "t = " << row[0] * 1e-9;
  }
  EXPECT_GT(idle_rows, 250u);  // more than a second of idle
  for (const auto& row : truth.rows) {
    if (row[0] * 1e-9 < truth.rows.back()[0] * 1e-9 - 1.0) continue;
    EXPECT_LT(row[z], 0.15) << "t = " << row[0] * 1e-9;
    EXPECT_LT(std::abs(truth_motion(truth, row).vz), 0.02) << "t = " << row[0] * 1e-9;
  }

  // The arm holds its joints: its command after the fault stays where it was.
  if (!steady) return;
  const TopicLog arm = r.log("arm.command");
  const std::size_t q0 = arm.column("position.0");
  std::vector<double> held;
  for (const auto& row : arm.rows) {
    if (row[0] * 1e-9 <= at) {
      held = {row[q0], row[q0 + 1]};
      continue;
    }
    ASSERT_EQ(held.size(), 2u);
    for (std::size_t j = 0; j < 2; ++j) EXPECT_NEAR(row[q0 + j], held[j], 0.1) << "t = " << row[0] * 1e-9;
  }
}

/// Mocap stops at 3 s (1.1 m before the stand, flying toward it at 0.6 m/s) and at 4 s (the
/// gripper 10 cm from the object, over the stand): the estimate goes stale, the mission aborts,
/// and the controller lands on the IMU alone: it backs off 0.5 m, descends at 0.5 m/s and cuts the
/// rotors at touchdown. The mission's hold after the abort is lengthened so that the run lasts
/// past the landing.
TEST(FaultInjection, MocapThatStopsMarksTheEstimateStaleAndTheVehicleLandsOnTheImu) {
  for (const double at : {3.0, 4.0}) {
    SCOPED_TRACE("mocap stops at " + std::to_string(at) + " s");
    FaultRun r;
    run_faulted(r, "--set mission.abort_hold_s=8 --fault node=plant,port=mocap_pose,kind=stop_publishing,at=" +
                       std::to_string(at));
    EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
    expect_fired(r, "stop_publishing", at);
    EXPECT_EQ(r.summary["aborted_in"], "approach") << r.summary.dump(2);
    EXPECT_NE(r.summary["abort_reason"].get<std::string>().find("no valid state"), std::string::npos);
    const TopicLog state = r.log("estimator.state");
    const std::size_t valid = state.column("valid");
    for (const auto& row : state.rows)
      if (row[0] > (at + 0.3) * 1e9) {
        EXPECT_EQ(row[valid], 0.0) << "t = " << row[0] * 1e-9;
      }
    expect_lands_on_the_imu(r, at, true);
  }
}

/// An estimator that stops stepping (sim-time stall to the end): its last state, still marked
/// valid, gets older than the controller's state_timeout_s (0.1 s) and the controller lands on
/// its own IMU dead reckoning, anchored to that last state. (The planner goes on planning from the
/// frozen state, so the arm's reference moves: the descent's impact check must not take the arm's
/// reaction on the base for a touchdown.)
TEST(FaultInjection, AStalledEstimatorLeavesTheControllerLandingOnTheImu) {
  FaultRun r;
  run_faulted(r, "--set mission.abort_hold_s=8 --fault node=estimator,kind=stall,at=3,duration=30");
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  expect_fired(r, "stall", 3.0);
  expect_lands_on_the_imu(r, 3.0, false);
}

TEST(FaultInjection, ImuThatStopsMarksTheEstimateStaleAndTheVehicleHoldsOrLands) {
  FaultRun r;
  run_faulted(r, "--fault node=plant,port=imu,kind=stop_publishing,at=3");
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  expect_fired(r, "stop_publishing", 3.0);
  EXPECT_NE(r.summary["abort_reason"].get<std::string>().find("no valid state"), std::string::npos)
      << r.summary.dump(2);
  EXPECT_GT(r.run["reports"]["estimator"]["stale_steps"].get<int>(), 0);
  expect_finite_actuators(r);
  expect_holds_or_lands(r, 1.0);
}

TEST(FaultInjection, ACameraThatStopsMakesTheObjectEstimateStaleAndTheVehicleHolds) {
  FaultRun r;
  r.summary = run_graph_cli("configs/graphs/sim_pick_and_place_vision.yaml", r.dir.path(),
                            "--fault node=camera,port=frame,kind=stop_publishing,at=3", &r.cli);
  r.run = nlohmann::json::parse(read_file(r.dir.path() / "run.json"));
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  expect_fired(r, "stop_publishing", 3.0);
  EXPECT_EQ(r.summary["aborted_in"], "approach") << r.summary.dump(2);
  EXPECT_NE(r.summary["abort_reason"].get<std::string>().find("object estimate is stale"), std::string::npos);
  expect_finite_actuators(r);
  expect_holds_or_lands(r, 1.0);
}

TEST(FaultInjection, NonFinitePlannerOutputKeepsTheLastGoodPlanAndTheMissionAbortsToAHover) {
  FaultRun r;
  run_faulted(r, "--fault node=planner,kind=nan_output,at=3");
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  expect_fired(r, "nan_output", 3.0);
  EXPECT_EQ(r.summary["aborted_in"], "approach") << r.summary.dump(2);
  EXPECT_NE(r.summary["abort_reason"].get<std::string>().find("non-finite"), std::string::npos);
  // The trackers refused every poisoned reference and kept the last good one.
  EXPECT_GT(r.run["reports"]["controller"]["references_rejected"].get<int>(), 0) << r.run["reports"].dump(2);
  EXPECT_EQ(r.run["reports"]["controller"]["failsafe_steps"], 0);
  expect_finite_actuators(r);
  expect_holds_or_lands(r, 1.0);
}

// A fault inside the planner's solver (the faulty_solver wrapper around the real stagewise_newton,
// plugins/mock): from solve 120 on (in the approach, about 3 s) every solve diverges, returns a
// NaN state, or throws. The nmpc keeps the last good reference and reports failures; the mission
// aborts to a hover on the failed planner status; nothing non-finite reaches the motors.
TEST(FaultInjection, ASolverThatFailsKeepsTheLastGoodPlanAndTheMissionAbortsToAHover) {
  for (const std::string fault : {"diverge", "nan", "throw"}) {
    SCOPED_TRACE(fault);
    FaultRun r;
    run_faulted(r,
                "--set 'planner.solver={plugin: faulty_solver, params: {solver: {plugin: stagewise_newton}, "
                "fault: " +
                    fault + ", from_solve: 120}}'");
    EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
    EXPECT_EQ(r.summary["grasped"], false) << r.summary.dump(2);
    EXPECT_EQ(r.summary["aborted_in"], "approach") << r.summary.dump(2);
    EXPECT_NE(r.summary["abort_reason"].get<std::string>().find("planner"), std::string::npos) << r.summary.dump(2);
    EXPECT_GT(r.summary["nmpc_failures"].get<int>(), 0) << r.summary.dump(2);
    EXPECT_TRUE(r.run["failed_node"].is_null() || r.run["failed_node"] == "") << r.run.dump(2);
    EXPECT_EQ(r.run["reports"]["controller"]["failsafe_steps"], 0);
    const std::string log = read_file(r.dir.path() / "osprey.log");
    EXPECT_NE(log.find("the last good reference stays in force"), std::string::npos);
    EXPECT_NE(log.find(fault == "throw" ? "threw: injected solver fault" : "injected fault '" + fault + "'"),
              std::string::npos);
    expect_finite_actuators(r);
    expect_holds_or_lands(r, 1.0);
  }
}

// With replan_failure_timeout_s (the flight graph's 0.3 s), failed replans do not fail the goal at
// once: 20 faulty solves from solve 120 (10 replans, warm and cold, 0.1 s) are ridden out on the
// plan in force and the mission completes; replans that keep failing fail the goal after 0.3 s.
TEST(FaultInjection, ReplanFailuresWithinTheTimeoutAreRiddenOutAndBeyondItFailTheGoal) {
  {
    FaultRun r;
    run_faulted(r,
                "--set planner.replan_failure_timeout_s=0.3 --set 'planner.solver={plugin: faulty_solver, params: "
                "{solver: {plugin: stagewise_newton}, fault: diverge, from_solve: 120, solves: 20}}'");
    EXPECT_EQ(r.cli.exit_code, 0) << r.cli.output;
    EXPECT_EQ(r.summary["success"], true) << r.summary.dump(2);
    EXPECT_GT(r.summary["nmpc_failures"].get<int>(), 0) << r.summary.dump(2);
    const std::string log = read_file(r.dir.path() / "osprey.log");
    EXPECT_NE(log.find("replan failed: diverged"), std::string::npos) << log;
    EXPECT_NE(log.find("replanning again after"), std::string::npos) << log;
  }
  {
    FaultRun r;
    run_faulted(r,
                "--set planner.replan_failure_timeout_s=0.3 --set 'planner.solver={plugin: faulty_solver, params: "
                "{solver: {plugin: stagewise_newton}, fault: diverge, from_solve: 120}}'");
    EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
    EXPECT_EQ(r.summary["aborted_in"], "approach") << r.summary.dump(2);
    const std::string log = read_file(r.dir.path() / "osprey.log");
    EXPECT_NE(log.find("s: the goal fails"), std::string::npos) << log;
    expect_finite_actuators(r);
    expect_holds_or_lands(r, 1.0);
  }
}

TEST(FaultInjection, AControllerThatThrowsStopsTheGraphCleanlyNamingNodeAndPlugin) {
  FaultRun r;
  run_faulted(r, "--fault node=controller,kind=throw_in_step,at=3");
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  expect_fired(r, "throw_in_step", 3.0);
  EXPECT_EQ(r.run["failed_node"], "controller");
  const std::string reason = r.summary["stop_reason"];
  EXPECT_NE(reason.find("node 'controller' (plugin 'feedback_linearization') failed at t=3"), std::string::npos)
      << reason;
  EXPECT_NE(reason.find("injected fault throw_in_step"), std::string::npos) << reason;
  EXPECT_NEAR(r.summary["sim_time_s"].get<double>(), 3.0, 1e-9);
  // The nodes deactivated (they reported) and every log was closed readable.
  EXPECT_EQ(r.summary["grasped"], false);
  expect_finite_actuators(r);
}

TEST(FaultInjection, AThrowInConfigureFailsTheRunBeforeItStarts) {
  FaultRun r;
  r.summary = run_graph_cli(kGraph, r.dir.path(), "--fault node=estimator,kind=throw_in_configure", &r.cli);
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  EXPECT_NE(r.cli.output.find("node 'estimator' (plugin 'mocap_ekf') failed to configure: injected fault "
                              "throw_in_configure of estimator"),
            std::string::npos)
      << r.cli.output;
}

TEST(FaultInjection, MocapAtAWrongRateOrDelayedStillGraspsTheObject) {
  for (const char* fault : {"kind=wrong_rate,rate=20", "kind=delay,periods=3"}) {
    FaultRun r;
    run_faulted(r, std::string("--duration 5 --fault node=plant,port=mocap_pose,at=2,") + fault);
    EXPECT_EQ(r.cli.exit_code, 0) << r.cli.output;
    // Held at the end of the run (grasped counts only once the object rose, after 5 s).
    EXPECT_GT(r.summary["time_to_grasp_s"].get<double>(), 0.0) << fault << r.summary.dump(2);
    EXPECT_LT(r.summary["time_to_grasp_s"].get<double>(), 3.5) << fault;
    EXPECT_EQ(r.summary["abort_reason"], "") << fault;
    EXPECT_EQ(r.run["reports"]["estimator"]["stale_steps"], 0) << fault;
    EXPECT_TRUE(r.run["faults"][0]["fired"].get<bool>()) << fault;
    expect_finite_actuators(r);
  }
}

TEST(FaultInjection, AStalledPlannerInSimTimeMissesItsDeadlineAndTheMissionAbortsToAHover) {
  FaultRun r;
  run_faulted(r, "--fault node=planner,kind=stall,at=3,duration=1");
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  expect_fired(r, "stall", 3.0);
  EXPECT_EQ(r.run["faults"][0]["affected"], 100);  // 1 s of a 100 Hz node
  EXPECT_NE(r.summary["abort_reason"].get<std::string>().find("missed its deadline"), std::string::npos)
      << r.summary.dump(2);
  expect_finite_actuators(r);
  expect_holds_or_lands(r, 1.0);
}

// Real time on a loaded 2-core machine: generous bounds. The planner stalls for 1.5 s inside one
// step at 3 s; the mission's deadline (planner_timeout_s 0.5 s) aborts to a hover.
TEST(FaultInjection, AStalledPlannerInRealTimeIsDetectedByADeadlineAndTheVehicleHolds) {
  FaultRun r;
  run_faulted(r, "--real-time --duration 7 --fault node=planner,kind=stall,at=3,duration=1.5");
  EXPECT_EQ(r.cli.exit_code, 1) << r.cli.output;
  ASSERT_TRUE(r.run["faults"][0]["fired"].get<bool>()) << r.run.dump(2);
  EXPECT_NEAR(r.run["faults"][0]["fired_at_s"].get<double>(), 3.0, 0.5);
  const std::string reason = r.summary["abort_reason"];
  EXPECT_NE(reason.find("missed its deadline"), std::string::npos) << r.summary.dump(2);
  expect_finite_actuators(r);
  expect_holds_or_lands(r, 1.0);
}

TEST(FaultInjection, WithoutFaultsRunJsonHasNoFaultsEntry) {
  FaultRun r;
  run_faulted(r, "--duration 0.1");
  EXPECT_EQ(r.cli.exit_code, 0) << r.cli.output;
  EXPECT_FALSE(r.run.contains("faults"));
}

TEST(FaultInjection, CliFaultsAreValidatedLikeTheGraph) {
  const CommandResult r =
      run_cli("check " + source_path(kGraph).string() + " --fault node=plant,port=mocap_pos,kind=stop_publishing,at=4");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--fault #1 'node=plant,port=mocap_pos,kind=stop_publishing,at=4': node 'plant' (plugin "
                          "'sim_mujoco') has no output port 'mocap_pos' (did you mean 'mocap_pose'?)"),
            std::string::npos)
      << r.output;
  const CommandResult k = run_cli("check " + source_path(kGraph).string() + " --fault node=planner,kind=nan");
  EXPECT_EQ(k.exit_code, 2) << k.output;
  EXPECT_NE(k.output.find("unknown fault kind 'nan'"), std::string::npos) << k.output;
  const CommandResult s =
      run_cli("check " + source_path(kGraph).string() + " --set 'faults=[{node: plannr, kind: throw_in_step}]'");
  EXPECT_EQ(s.exit_code, 2) << s.output;
  EXPECT_NE(s.output.find("names unknown node 'plannr' (did you mean 'planner'?)"), std::string::npos) << s.output;
}

}  // namespace
}  // namespace osprey::test
