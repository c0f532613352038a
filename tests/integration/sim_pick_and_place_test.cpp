// The main job's graphs end to end: MuJoCo plant, mocap_ekf, tracking controllers, planner and
// mission through the real loader and executor, in sim time.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/same_logs.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

TEST(SimPickAndPlace, ManualBaselinePicksAndPlacesInClosedLoop) {
  TempDir dir;
  CommandResult r;
  const nlohmann::json s = run_graph_cli("configs/graphs/sim_pick_and_place_manual.yaml", dir.path(), "", &r);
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

// The main job with the mismatch of the sweep's worst corner: 10 % more mass than the NMPC's model,
// the centre of mass 1 cm off, rotor noise. Replanning from the plan's own state leaves the offset
// to the tracker's integrators, so the tip is at the grasp point at the first planned arrival
// (3 s after the approach starts), not after corrections.
TEST(SimPickAndPlace, NmpcGraspsAtTheFirstArrivalDespiteMassMismatch) {
  TempDir dir;
  CommandResult r;
  const nlohmann::json s = run_graph_cli("configs/graphs/sim_pick_and_place.yaml", dir.path(),
                                         "--set plant.mass_scale=1.1 --set plant.base_com_offset=[0.01,-0.01,0.005] "
                                         "--set plant.rotor_noise=0.02",
                                         &r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(s["success"], true) << s.dump(2);
  EXPECT_LT(s["time_to_grasp_s"].get<double>(), 3.5) << s.dump(2);
  EXPECT_LT(s["tip_error_at_grasp_m"].get<double>(), 0.015);
  EXPECT_LT(s["placement_error_m"].get<double>(), 0.02);
  EXPECT_GE(s["nmpc_rate_hz"].get<double>(), 99.0);
  EXPECT_EQ(s["nmpc_failures"], 0);
  const nlohmann::json run = nlohmann::json::parse(read_file(dir.path() / "run.json"));
  EXPECT_GT(run["reports"]["planner"]["replans_from_plan"].get<int>(), 100);
}

TEST(SimPickAndPlace, TheSameSeedGivesAByteIdenticalLog) {
  TempDir a, b, c;
  run_graph_cli("configs/graphs/sim_pick_and_place_manual.yaml", a.path(),
                "--duration 4 --set plant.wind_gust_std=0.3");
  run_graph_cli("configs/graphs/sim_pick_and_place_manual.yaml", b.path(),
                "--duration 4 --set plant.wind_gust_std=0.3");
  run_graph_cli("configs/graphs/sim_pick_and_place_manual.yaml", c.path(),
                "--duration 4 --set plant.wind_gust_std=0.3 --set seed=2");
  EXPECT_GT(expect_same_logs(a.path(), b.path()), 10u);
  EXPECT_NE(read_file(a.path() / "log" / "plant.truth_state.csv"),
            read_file(c.path() / "log" / "plant.truth_state.csv"));
}

}  // namespace
}  // namespace osprey::test
