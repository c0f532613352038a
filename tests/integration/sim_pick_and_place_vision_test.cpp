// Issue 7 in the loop: configs/graphs/sim_pick_and_place_vision.yaml, the NMPC pick-and-place with
// the object's pose from camera_synthetic -> led_markers instead of ground truth, end to end through
// the CLI: the mission succeeds on vision alone, the object position it used at the grasp is the
// true one to 1 cm, and the same seed gives a byte-identical log.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <future>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/same_logs.hpp"
#include "osprey/core/recorder.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

constexpr const char* kGraph = "configs/graphs/sim_pick_and_place_vision.yaml";

nlohmann::json run_graph(const std::filesystem::path& out, const std::string& sets, CommandResult& result) {
  return run_graph_cli(kGraph, out, sets, &result);
}

Eigen::Vector3d vector_at(const TopicLog& log, std::size_t row, const std::string& field) {
  const auto& r = log.rows[row];
  return {r[log.column(field + ".0")], r[log.column(field + ".1")], r[log.column(field + ".2")]};
}

// The last row of `log` stamped at or before `stamp` (logs are in stamp order).
std::size_t row_at(const TopicLog& log, double stamp) {
  std::size_t i = 0;
  while (i + 1 < log.rows.size() && log.rows[i + 1][0] <= stamp) ++i;
  return i;
}

TEST(SimPickAndPlaceVision, NmpcPicksAndPlacesOnVisionAloneDeterministically) {
  TempDir a, b;
  // Two runs of the same seed side by side (separate processes: the wall time of one).
  CommandResult r, r_b;
  auto second = std::async(std::launch::async, [&] { return run_graph(b.path(), "", r_b); });
  const nlohmann::json s = run_graph(a.path(), "", r);
  second.get();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(r_b.exit_code, 0) << r_b.output;
  EXPECT_EQ(s["success"], true) << s.dump(2);
  EXPECT_EQ(s["grasped"], true);
  EXPECT_EQ(s["placed"], true);
  EXPECT_LE(s["time_to_grasp_s"].get<double>(), 5.0) << s.dump(2);
  EXPECT_LT(s["placement_error_m"].get<double>(), 0.05);
  EXPECT_EQ(s["nmpc_failures"], 0);
  // The camera saw the object through the mission: most frames measured (the track is lost only
  // while landing, beside and below the pad).
  const double frames = s["vision_frames"].get<double>();
  EXPECT_GT(frames, 500);
  EXPECT_GT(s["vision_detected"].get<double>(), 0.8 * frames) << s.dump(2);

  // At the grasp (the first mission status in phase 3: the gripper closing) the object position
  // the mission used is the plant's ground truth to 1 cm.
  const TopicLog status = read_topic_log(a.path() / "log" / "mission.status.csv");
  const TopicLog truth = read_topic_log(a.path() / "log" / "plant.object_pose.csv");
  std::size_t grasp = 0;
  while (grasp < status.rows.size() && status.rows[grasp][status.column("phase")] != 3.0) ++grasp;
  ASSERT_LT(grasp, status.rows.size()) << "the mission never closed the gripper";
  const double t = status.rows[grasp][0];
  const Eigen::Vector3d used = vector_at(status, grasp, "object");
  const Eigen::Vector3d true_position = vector_at(truth, row_at(truth, t), "position");
  EXPECT_LT((used - true_position).norm(), 0.01)
      << "used " << used.transpose() << ", true " << true_position.transpose();
  // The detections the mission saw came from the camera, not from a pass-through of the truth.
  EXPECT_GT((used - true_position).norm(), 0.0);

  // The same seed: every log byte-identical (the camera's noise and the detector included).
  EXPECT_GT(expect_same_logs(a.path(), b.path()), 10u);
  EXPECT_TRUE(std::filesystem::exists(a.path() / "log" / "vision.detection.csv"));
}

}  // namespace
}  // namespace osprey::test
