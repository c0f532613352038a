// The vision nodes in graphs and stepped by hand: camera_synthetic -> led_markers through the real
// loader and executor, camera_folder replaying recorded frames with their timestamps, and the
// led_markers tracker (world frame from the vehicle pose, dropouts bridged, then lost).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "../support/graph_run.hpp"
#include "node_harness.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/recorder.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/messages/detection.hpp"
#include "osprey/messages/pose.hpp"
#include "test_support.hpp"
#include "vision_test_support.hpp"

namespace osprey::test {
namespace {

std::string path_yaml(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

std::int64_t report_int(const RunResult& r, const std::string& node, const std::string& key) {
  return report(r, node, key).as_int();
}

geometry::Pose pose(const Eigen::Vector3d& p, const Eigen::Vector4d& q) { return geometry::Pose{rotation_of(q), p}; }

// Default extrinsics of both nodes: camera 12 cm ahead, 3 cm below the base, looking along +x.
geometry::Pose camera_in_base() { return pose({0.12, 0.0, -0.03}, {0.5, -0.5, 0.5, -0.5}); }

TEST(VisionGraph, SyntheticCameraToLedMarkers) {
  TempDir dir;
  const auto graph = dir.write("vision.yaml", R"(
osprey: 1
name: vision_synthetic
seed: 3
duration: 1.0
nodes:
  - name: camera
    plugin: camera_synthetic
    rate: 30
    params:
      camera: )" + path_yaml(default_camera_file()) +
                                                  R"(
      markers: )" + path_yaml(default_markers_file()) +
                                                  R"(
      vehicle_position: [-1.1, 0.1, 1.0]
      vehicle_orientation: [0.9990482, 0.0, 0.0, 0.0436194]
      object_position: [0.0, 0.0, 0.9]
      object_orientation: [0.0, 0.0, 0.0, 1.0]
      lights: [1.0, 0.6, 1.4, 1.5, -0.8, 0.5]
      reflection_gain: 0.3
  - name: vision
    plugin: led_markers
    rate: 30
    params:
      markers: )" + path_yaml(default_markers_file()) +
                                                  R"(
connections:
  - {from: camera.frame, to: vision.frame}
record: [vision.detection, vision.object_pose_camera]
)");
  const RunResult r = run_graph(graph, {}, dir.path() / "out");
  ASSERT_TRUE(r.success) << r.stop_reason;
  EXPECT_EQ(report_int(r, "camera", "frames"), 30);
  EXPECT_EQ(report_int(r, "vision", "frames"), 30);
  EXPECT_EQ(report_int(r, "vision", "detected"), 30);

  const geometry::Pose vehicle = pose({-1.1, 0.1, 1.0}, {0.9990482, 0.0, 0.0, 0.0436194});
  const geometry::Pose object = pose({0.0, 0.0, 0.9}, {0, 0, 0, 1});
  const geometry::Pose truth = (vehicle * camera_in_base()).inverse() * object;
  const TopicLog log = read_topic_log(dir.path() / "out" / "log" / "vision.detection.csv");
  ASSERT_EQ(log.rows.size(), 30u);
  for (const auto& row : log.rows) {
    EXPECT_EQ(row[log.column("status")], 1.0);
    const Eigen::Vector3d p(row[log.column("position_camera.0")], row[log.column("position_camera.1")],
                            row[log.column("position_camera.2")]);
    const Eigen::Vector4d q(row[log.column("orientation_camera.0")], row[log.column("orientation_camera.1")],
                            row[log.column("orientation_camera.2")], row[log.column("orientation_camera.3")]);
    EXPECT_LT((p - truth.p).norm(), 0.01);
    EXPECT_LT(angle_deg(rotation_of(q), truth.R), 1.0);
    EXPECT_EQ(row[log.column("markers_used")], 6.0);
  }
  EXPECT_EQ(read_topic_log(dir.path() / "out" / "log" / "vision.object_pose_camera.csv").rows.size(), 30u);
}

TEST(VisionGraph, FolderReplaysRecordedFramesWithTheirTimestamps) {
  TempDir dir;
  const CameraModel cam = load_camera_model(default_camera_file());
  const auto markers = led_markers::load_marker_set(default_markers_file());
  std::mt19937_64 rng(9);
  const std::filesystem::path frames = dir.path() / "frames";
  std::filesystem::create_directories(frames);
  std::string stamps = "file,stamp_s\n";
  const double recorded[] = {100.0, 100.04, 100.09, 100.2};
  const geometry::Pose g = random_view(1.2, cam, rng);  // a static scene: the tracker accepts every frame
  for (int k = 0; k < 4; ++k) {
    const cv::Mat image = led_markers::render_frame(markers, cam, {led_markers::SceneSample{g, {}, {}}}, {}, rng);
    const std::string name = "f" + std::to_string(k) + ".png";
    ASSERT_TRUE(cv::imwrite((frames / name).string(), image));
    stamps += name + "," + std::to_string(recorded[k]) + "\n";
  }
  std::ofstream(frames / "timestamps.csv") << stamps;
  const auto graph = dir.write("replay.yaml", R"(
osprey: 1
name: vision_replay
duration: 0.5
nodes:
  - name: camera
    plugin: camera_folder
    rate: 100
    params: {folder: )" + path_yaml(frames) +
                                                  ", camera: " + path_yaml(default_camera_file()) + R"(}
  - name: vision
    plugin: led_markers
    rate: 100
    params: {markers: )" + path_yaml(default_markers_file()) +
                                                  R"(}
connections:
  - {from: camera.frame, to: vision.frame}
record: [vision.detection]
)");
  const RunResult r = run_graph(graph, {}, dir.path() / "out");
  ASSERT_TRUE(r.success) << r.stop_reason;
  EXPECT_EQ(report_int(r, "camera", "frames"), 4);
  EXPECT_EQ(report_int(r, "vision", "detected"), 4);
  const TopicLog log = read_topic_log(dir.path() / "out" / "log" / "vision.detection.csv");
  ASSERT_EQ(log.rows.size(), 4u);
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(static_cast<Time>(log.rows[static_cast<std::size_t>(k)][0]), from_seconds(recorded[k] - recorded[0]));
}

TEST(VisionGraph, CameraFolderErrors) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "empty");
  const std::string err = configure_error("camera_folder", "{folder: " + path_yaml(dir.path() / "empty") +
                                                               ", camera: " + path_yaml(default_camera_file()) + "}");
  EXPECT_NE(err.find("no image files"), std::string::npos) << err;
}

TEST(VisionGraph, V4l2NeedsRealTime) {
  const std::string err = configure_error("camera_v4l2", "{camera: " + path_yaml(default_camera_file()) + "}");
  EXPECT_NE(err.find("real time"), std::string::npos) << err;
}

TEST(VisionTracker, WorldPoseThenDropoutThenLost) {
  const CameraModel cam = load_camera_model(default_camera_file());
  const auto markers = led_markers::load_marker_set(default_markers_file());
  NodeHarness node("led_markers", "{markers: " + path_yaml(default_markers_file()) + ", lost_timeout_s: 0.3}", 30.0);
  auto& frames = node.writer<msg::CameraFrame>("frame");
  auto& vehicle = node.writer<msg::Pose>("vehicle_pose");
  auto& world = node.reader<msg::Pose>("object_pose");
  auto& detections = node.reader<msg::Detection>("detection");
  node.activate();

  const geometry::Pose object = pose({0.0, 0.0, 0.9}, {0, 0, 0, 1});
  std::mt19937_64 rng(13);
  std::vector<msg::DetectionStatus> statuses;
  const Time period = 33'333'333;
  for (int k = 0; k < 40; ++k) {
    const Time t = k * period;
    // The vehicle flies towards the object at 0.5 m/s; the camera sees the object for the first
    // 15 frames, then nothing (the LEDs covered).
    const geometry::Pose g = pose({-1.6 + 0.5 * to_seconds(t), 0.05, 0.95}, {1, 0, 0, 0});
    msg::Pose vp;
    vp.stamp = t;
    vp.position = g.p;
    vp.orientation = Eigen::Vector4d(1, 0, 0, 0);
    vehicle.publish(vp);
    const geometry::Pose in_camera = (g * camera_in_base()).inverse() * object;
    std::vector<led_markers::SceneSample> scene;
    if (k < 15) scene.push_back(led_markers::SceneSample{in_camera, {}, {}});
    msg::CameraFrame f = make_frame(led_markers::render_frame(markers, cam, scene, {}, rng), cam, k);
    f.stamp = t;
    frames.publish(f);
    node.step(t);
    auto d = detections.take();
    ASSERT_TRUE(d) << "one detection message per frame";
    statuses.push_back(d->status);
    if (d->status == msg::DetectionStatus::kDetected) {
      ASSERT_TRUE(d->world_valid);
      EXPECT_LT((d->position_world - object.p).norm(), 0.01) << "frame " << k;
      EXPECT_LT(angle_deg(rotation_of(d->orientation_world), object.R), 1.0) << "frame " << k;
    }
  }
  for (int k = 0; k < 15; ++k) EXPECT_EQ(statuses[static_cast<std::size_t>(k)], msg::DetectionStatus::kDetected) << k;
  // 0.3 s of prediction at 30 Hz: frames 15..23 bridge the dropout (age <= 0.3 s), then lost.
  for (int k = 15; k <= 23; ++k)
    EXPECT_EQ(statuses[static_cast<std::size_t>(k)], msg::DetectionStatus::kPredicted) << k;
  for (int k = 24; k < 40; ++k) EXPECT_EQ(statuses[static_cast<std::size_t>(k)], msg::DetectionStatus::kLost) << k;
  // World poses while detected and predicted, none once lost; the static object's prediction stays put.
  std::size_t n = 0;
  while (auto p = world.take()) {
    ++n;
    EXPECT_LT((p->position - object.p).norm(), 0.02);
  }
  EXPECT_EQ(n, 24u);
  node.deactivate();
  EXPECT_EQ(node.report_int("lost_events"), 1);
}

}  // namespace
}  // namespace osprey::test
