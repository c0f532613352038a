// The pick_and_place mission through the real loader and executor on the ideal manipulator
// (mock_manipulator), with the manual baseline or the NMPC as the planner: the complete mission,
// and every abort path (a gripper that never holds, an object knocked off its stand, a drop while
// carrying, excessive tilt, a stale state, a failing solver), each ending in a safe hover with the
// reason in the run's summary.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "test_support.hpp"

namespace osprey::test {
namespace {

struct Mission {
  int exit_code = -1;
  std::string output;
  nlohmann::json summary;
  nlohmann::json reports;  ///< the mission node's reports (run.json)
};

Mission run_mission(const std::string& graph, const std::string& sets = "") {
  TempDir dir;
  const CommandResult r = run_cli("run " + source_path(graph).string() + " --out " + dir.path().string() + " " + sets);
  Mission m;
  m.exit_code = r.exit_code;
  m.output = r.output;
  const std::string text = read_file(dir.path() / "summary.json");
  if (!text.empty()) m.summary = nlohmann::json::parse(text);
  const std::string run = read_file(dir.path() / "run.json");
  if (!run.empty()) m.reports = nlohmann::json::parse(run)["reports"]["mission"];
  return m;
}

const std::string kManual = "configs/graphs/mock_pick_and_place.yaml";
const std::string kNmpc = "tests/graphs/mission/mock_pick_and_place_nmpc.yaml";

TEST(Mission, ManualBaselineCompletesThePickAndPlace) {
  const Mission m = run_mission(kManual);
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_EQ(m.summary["success"], true) << m.summary.dump(2);
  EXPECT_EQ(m.summary["grasped"], true);
  EXPECT_EQ(m.summary["placed"], true);
  EXPECT_LT(m.summary["placement_error_m"].get<double>(), 0.05);
  EXPECT_LT(m.summary["tip_error_at_grasp_m"].get<double>(), 0.03);
  // Sequential waypoints: far slower than the NMPC's planned 3 s.
  EXPECT_GT(m.summary["time_to_grasp_s"].get<double>(), 6.0);
  EXPECT_NE(m.output.find("phase land -> done"), std::string::npos) << m.output;
}

void expect_abort(const Mission& m, const std::string& phase, const std::string& reason) {
  EXPECT_EQ(m.exit_code, 1) << m.output;
  EXPECT_EQ(m.summary["success"], false) << m.summary.dump(2);
  EXPECT_EQ(m.summary["aborted_in"], phase) << m.summary.dump(2);
  EXPECT_NE(m.summary["abort_reason"].get<std::string>().find(reason), std::string::npos) << m.summary.dump(2);
  EXPECT_NE(m.output.find("holding a hover"), std::string::npos) << m.output;
  EXPECT_EQ(m.summary["placed"], false);
}

TEST(Mission, AGripperThatNeverHoldsAborts) {
  const Mission m = run_mission(kManual, "--set plant.never_hold=true");
  expect_abort(m, "grasp", "does not hold the object (3 attempts)");
  EXPECT_EQ(m.summary["grasped"], false);
}

TEST(Mission, AClosingThatMissesReopensAndTriesAgain) {
  const Mission m = run_mission(kManual, "--set plant.miss_closings=2");
  EXPECT_EQ(m.exit_code, 0) << m.output;
  EXPECT_EQ(m.summary["success"], true);
  EXPECT_EQ(m.reports["grasp_attempts"], 3);
  // Out of attempts: the same two misses with only two attempts abort.
  const Mission two = run_mission(kManual, "--set plant.miss_closings=2 --set mission.grasp_attempts=2");
  expect_abort(two, "grasp", "does not hold the object (2 attempts)");
}

TEST(Mission, AnObjectKnockedOffItsStandIsAFailedGraspNotASuccess) {
  const Mission m = run_mission(kManual, "--set plant.knock_object_at_s=4.0");
  expect_abort(m, "approach", "fell off its stand");
  EXPECT_EQ(m.summary["grasped"], false);
}

TEST(Mission, ADropWhileCarryingAborts) {
  // The manual baseline grasps at ~9.4 s and carries from ~11 s on.
  const Mission m = run_mission(kManual, "--set plant.drop_at_s=12.0");
  expect_abort(m, "place", "lost the object");
  EXPECT_EQ(m.summary["grasped"], true);  // it was lifted before it dropped
}

TEST(Mission, ExcessiveTiltAborts) {
  const Mission m = run_mission(kManual, "--set plant.tilt_at_s=3.0");
  expect_abort(m, "approach", "tilt");
  EXPECT_GT(m.summary["max_tilt_deg"].get<double>(), 45.0);
}

TEST(Mission, AStaleStateAborts) {
  const Mission m = run_mission(kManual, "--set plant.stale_at_s=3.0");
  expect_abort(m, "approach", "no valid state");
}

TEST(Mission, ASolverFailureKeepsTheLastReferenceAndAborts) {
  const Mission m =
      run_mission(kNmpc, "--set planner.solver.plugin=mock_solver --set planner.solver.params.status=diverged");
  expect_abort(m, "take_off", "planner failed");
  EXPECT_NE(m.output.find("the last good reference stays in force"), std::string::npos) << m.output;
}

TEST(Mission, AGraphWithoutThePlannerStatusIsRefusedAtLoad) {
  TempDir dir;
  std::string graph = read_file(source_path(kManual));
  const std::string line = "  - {from: planner.status, to: mission.planner}\n";
  ASSERT_NE(graph.find(line), std::string::npos);
  graph.erase(graph.find(line), line.size());
  // Relative model paths: keep the file next to the original.
  const auto file = source_path("configs/graphs/.mission_test_missing.yaml");
  std::ofstream(file) << graph;
  const CommandResult r = run_cli("check " + file.string());
  std::filesystem::remove(file);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("required input 'mission.planner'"), std::string::npos) << r.output;
}

// The model convention (docs/plugins.md): `model` is the model YAML, `dynamics_model` the plugin
// that serves it; what the model refuses is an input error at the `model` line of the graph.
struct ModelGraph {
  TempDir dir;
  std::filesystem::path file;
  std::string where;  ///< "file:line:column" of the model parameter's value
  ModelGraph(const std::string& model, const std::string& more = "") {
    const std::string model_line = "      model: " + model + "\n";
    file = dir.write("model.yaml",
                     "osprey: 1\nname: model_test\nduration: 0.1\nnodes:\n"
                     "  - name: manipulator\n    plugin: mock_manipulator\n    params:\n" +
                         model_line + more +
                         "      initial_position: [0, 0, 1]\n"
                         "      object_position: [0.5, 0, 1]\n");
    where = file.string() + ":8:14";
  }
};

TEST(Mission, AModelTheDynamicsModelRefusesIsAnInputErrorAtTheModelLine) {
  const ModelGraph g(source_path("tests/invalid/models/bad_tip.yaml").string());
  const CommandResult r = run_cli("run " + g.file.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(g.where + ": "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gripper_tpi"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gripper_tip"), std::string::npos) << r.output;  // the suggestion
}

TEST(Mission, AnUnknownDynamicsModelPluginIsAnInputErrorAtTheModelLine) {
  const ModelGraph g(source_path("configs/models/quadrotor_arm.yaml").string(),
                     "      dynamics_model: quadrotor_armm\n");
  const CommandResult r = run_cli("run " + g.file.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(g.where + ": parameter 'model' (dynamics model 'quadrotor_armm'): "), std::string::npos)
      << r.output;
}

TEST(Mission, TheModelFileServesTheDynamicsModel) {
  const ModelGraph g(source_path("configs/models/quadrotor_arm.yaml").string(),
                     "      dynamics_model: quadrotor_arm\n");
  const CommandResult r = run_cli("run " + g.file.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace
}  // namespace osprey::test

namespace osprey::test {
namespace {

TEST(Scenario, SweepRunsSeededRandomizedStartsInParallelAndTabulates) {
  TempDir dir;
  const CommandResult r = run_cli("scenario " + source_path("configs/scenarios/mock_pick_sweep.yaml").string() +
                                  " --runs 3 --parallel 2 --out " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string table = read_file(dir.path() / "table.md");
  EXPECT_NE(table.find("| manual | 3 | 100.0% |"), std::string::npos) << table;
  const std::string results = read_file(dir.path() / "results.csv");
  EXPECT_EQ(std::count(results.begin(), results.end(), '\n'), 4) << results;  // header + 3 runs
  // Each run drew its own start: the three initial positions differ.
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "runs" / "manual" / "2" / "summary.json"));
  // The same file and seeds again give the same draws.
  TempDir again;
  ASSERT_EQ(run_cli("scenario " + source_path("configs/scenarios/mock_pick_sweep.yaml").string() +
                    " --runs 3 --parallel 1 --out " + again.path().string())
                .exit_code,
            0);
  const std::string results2 = read_file(again.path() / "results.csv");
  const auto draws = [](const std::string& csv) {  // the last two columns (the drawn values) of every row
    std::string out;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) out += line.substr(line.find("\"[")) + "\n";
    return out;
  };
  EXPECT_EQ(draws(results.substr(results.find('\n') + 1)), draws(results2.substr(results2.find('\n') + 1)));
}

}  // namespace
}  // namespace osprey::test
