// `osprey vision detect`: JSON lines for rendered images with known poses, and exit code 2 with
// the file and field named for a corrupt image, a calibration with a missing field and a marker
// set with fewer than four LEDs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "test_support.hpp"
#include "vision_test_support.hpp"

namespace osprey::test {
namespace {

using Json = nlohmann::json;

std::vector<Json> json_lines(const std::string& output) {
  std::vector<Json> out;
  std::stringstream ss(output);
  std::string line;
  while (std::getline(ss, line))
    if (!line.empty() && line[0] == '{') out.push_back(Json::parse(line));
  return out;
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

TEST(VisionCli, DetectPrintsOneJsonLinePerImage) {
  TempDir dir;
  const CameraModel cam = load_camera_model(default_camera_file());
  const auto markers = led_markers::load_marker_set(default_markers_file());
  std::mt19937_64 rng(3);
  std::vector<geometry::Pose> truths;
  std::string images;
  for (int k = 0; k < 3; ++k) {
    const geometry::Pose g = random_view(0.8 + 0.7 * k, cam, rng);
    truths.push_back(g);
    const cv::Mat image = led_markers::render_frame(markers, cam, {led_markers::SceneSample{g, {}, {}}}, {}, rng);
    const auto file = dir.path() / ("frame" + std::to_string(k) + ".png");
    ASSERT_TRUE(cv::imwrite(file.string(), image));
    images += " " + quoted(file);
  }
  const cv::Mat dark(cam.height, cam.width, CV_8UC1, cv::Scalar(8));
  ASSERT_TRUE(cv::imwrite((dir.path() / "dark.png").string(), dark));
  images += " " + quoted(dir.path() / "dark.png");

  const CommandResult r = run_cli("vision detect --camera " + quoted(default_camera_file()) + " --markers " +
                                  quoted(default_markers_file()) + images);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<Json> lines = json_lines(r.output);
  ASSERT_EQ(lines.size(), 4u) << r.output;
  for (int k = 0; k < 3; ++k) {
    const Json& j = lines[static_cast<std::size_t>(k)];
    ASSERT_TRUE(j["found"].get<bool>()) << j.dump();
    const Eigen::Vector3d p(j["position"][0], j["position"][1], j["position"][2]);
    const Eigen::Vector4d q(j["orientation"][0], j["orientation"][1], j["orientation"][2], j["orientation"][3]);
    const geometry::Pose& g = truths[static_cast<std::size_t>(k)];
    EXPECT_LT((p - g.p).norm(), 0.01 * g.p.norm()) << j.dump();
    EXPECT_LT(angle_deg(rotation_of(q), g.R), 1.0) << j.dump();
    EXPECT_GE(q[0], 0.0);
    EXPECT_EQ(j["leds_used"].get<int>(), 6);
    EXPECT_LT(j["reprojection_error_px"].get<double>(), 0.5);
  }
  EXPECT_FALSE(lines[3]["found"].get<bool>());
  EXPECT_TRUE(lines[3]["position"].is_null());
  EXPECT_EQ(lines[3]["leds_used"].get<int>(), 0);
}

TEST(VisionCli, CorruptImageIsExitTwoNamingTheFile) {
  TempDir dir;
  const auto bad = dir.write("broken.png", "\x89PNG\r\n\x1a\n this is not the rest of a PNG");
  const CommandResult r = run_cli("vision detect --camera " + quoted(default_camera_file()) + " --markers " +
                                  quoted(default_markers_file()) + " " + quoted(bad));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("broken.png: cannot decode the image"), std::string::npos) << r.output;
}

TEST(VisionCli, WrongImageSizeIsExitTwo) {
  TempDir dir;
  const auto file = dir.path() / "small.png";
  ASSERT_TRUE(cv::imwrite(file.string(), cv::Mat(100, 120, CV_8UC1, cv::Scalar(0))));
  const CommandResult r = run_cli("vision detect --camera " + quoted(default_camera_file()) + " --markers " +
                                  quoted(default_markers_file()) + " " + quoted(file));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("small.png: the image is 120x100"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("image_width, image_height"), std::string::npos) << r.output;
}

TEST(VisionCli, CalibrationWithAMissingFieldIsExitTwo) {
  TempDir dir;
  const auto calib = dir.write("calib.yaml", R"(%YAML:1.0
---
image_width: 640
image_height: 480
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
)");
  const cv::Mat dark(480, 640, CV_8UC1, cv::Scalar(8));
  ASSERT_TRUE(cv::imwrite((dir.path() / "dark.png").string(), dark));
  const CommandResult r = run_cli("vision detect --camera " + quoted(calib) + " --markers " +
                                  quoted(default_markers_file()) + " " + quoted(dir.path() / "dark.png"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("calib.yaml: field 'camera_matrix' is missing"), std::string::npos) << r.output;
}

TEST(VisionCli, MarkerSetWithThreeLedsIsExitTwo) {
  TempDir dir;
  const auto markers = dir.write("three.yaml", R"(name: too_few
leds:
  - {position: [0.04, -0.09, 0.06]}
  - {position: [0.04, 0.10, -0.015]}
  - {position: [0.04, -0.045, -0.095]}
grasp_point: {position: [0, 0, 0]}
)");
  const cv::Mat dark(480, 640, CV_8UC1, cv::Scalar(8));
  ASSERT_TRUE(cv::imwrite((dir.path() / "dark.png").string(), dark));
  const CommandResult r = run_cli("vision detect --camera " + quoted(default_camera_file()) + " --markers " +
                                  quoted(markers) + " " + quoted(dir.path() / "dark.png"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("three.yaml:3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("field 'leds': has 3 LEDs"), std::string::npos) << r.output;
}

TEST(VisionCli, MissingFilesAndBadOverridesAreExitTwo) {
  const std::string base = "vision detect --camera " + quoted(default_camera_file()) + " --markers ";
  const CommandResult no_markers = run_cli(base + "/nonexistent/markers.yaml x.png");
  EXPECT_EQ(no_markers.exit_code, 2) << no_markers.output;
  EXPECT_NE(no_markers.output.find("/nonexistent/markers.yaml"), std::string::npos) << no_markers.output;
  const CommandResult no_image = run_cli(base + quoted(default_markers_file()) + " /nonexistent/frame.png");
  EXPECT_EQ(no_image.exit_code, 2) << no_image.output;
  EXPECT_NE(no_image.output.find("/nonexistent/frame.png: image file not found"), std::string::npos) << no_image.output;
  const CommandResult bad_set = run_cli(base + quoted(default_markers_file()) + " --set treshold=3 x.png");
  EXPECT_EQ(bad_set.exit_code, 2) << bad_set.output;
  EXPECT_NE(bad_set.output.find("did you mean 'threshold'"), std::string::npos) << bad_set.output;
}

}  // namespace
}  // namespace osprey::test
