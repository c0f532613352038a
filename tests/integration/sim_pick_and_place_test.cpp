// The main job's graphs end to end: MuJoCo plant, mocap_ekf, tracking controllers, planner and
// mission through the real loader and executor, in sim time.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.hpp"

namespace osprey::test {
namespace {

nlohmann::json run_graph(const std::string& graph, const std::filesystem::path& out, const std::string& sets,
                         CommandResult* result = nullptr) {
  const CommandResult r = run_cli("run " + source_path(graph).string() + " --out " + out.string() + " " + sets);
  if (result) *result = r;
  const std::string text = read_file(out / "summary.json");
  return text.empty() ? nlohmann::json() : nlohmann::json::parse(text);
}

TEST(SimPickAndPlace, ManualBaselinePicksAndPlacesInClosedLoop) {
  TempDir dir;
  CommandResult r;
  const nlohmann::json s = run_graph("configs/graphs/sim_pick_and_place_manual.yaml", dir.path(), "", &r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(s["success"], true) << s.dump(2);
  EXPECT_EQ(s["grasped"], true);
  EXPECT_EQ(s["placed"], true);
  EXPECT_LT(s["tip_error_at_grasp_m"].get<double>(), 0.03);
  EXPECT_LT(s["placement_error_m"].get<double>(), 0.05);
  EXPECT_GT(s["real_time_factor"].get<double>(), 1.0);
  // The log has every stage of the loop.
  for (const char* topic : {"plant.truth_state", "estimator.state", "controller.rotors", "arm.command",
                            "planner.reference", "mission.status"})
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "log" / (std::string(topic) + ".csv"))) << topic;
}

TEST(SimPickAndPlace, TheSameSeedGivesAByteIdenticalLog) {
  TempDir a, b, c;
  run_graph("configs/graphs/sim_pick_and_place_manual.yaml", a.path(), "--duration 4 --set plant.wind_gust_std=0.3");
  run_graph("configs/graphs/sim_pick_and_place_manual.yaml", b.path(), "--duration 4 --set plant.wind_gust_std=0.3");
  run_graph("configs/graphs/sim_pick_and_place_manual.yaml", c.path(),
            "--duration 4 --set plant.wind_gust_std=0.3 --set seed=2");
  int compared = 0;
  for (const auto& e : std::filesystem::directory_iterator(a.path() / "log")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(read_file(e.path()), read_file(b.path() / "log" / name)) << name;
    ++compared;
  }
  EXPECT_GT(compared, 10);
  EXPECT_NE(read_file(a.path() / "log" / "plant.truth_state.csv"), read_file(c.path() / "log" / "plant.truth_state.csv"));
}

}  // namespace
}  // namespace osprey::test
