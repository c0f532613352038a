// osprey vision detect: runs a vision plugin's single-frame detection (Vision::detect, default
// led_markers) on image files, one JSON line per image (docs/vision.md). The plugin is loaded
// through the plugin loader like any other: the host never includes plugin code.
// Exit codes: 0 done (found or not), 2 invalid input (calibration, marker set, image, option).
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "command.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/vision.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/messages/detection.hpp"

namespace osprey::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

struct DetectArgs {
  std::string camera;
  std::string markers;
  std::string plugin = "led_markers";
  std::vector<std::string> images;
  std::vector<std::string> overrides;
  std::vector<std::string> plugin_path;
};

Json vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

cv::Mat read_image(const std::string& file) {
  if (!fs::is_regular_file(file)) throw InputError(file + ": image file not found");
  cv::Mat image;
  try {
    image = cv::imread(file, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(file + ": cannot decode the image (" + e.err + ")");
  }
  if (image.empty())
    throw InputError(file + ": cannot decode the image (corrupt, truncated or not an image format OpenCV reads)");
  if (image.depth() != CV_8U) {
    // 16-bit sensors: scale to 8 bits as the detector's thresholds are 8-bit.
    cv::Mat scaled;
    image.convertTo(scaled, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
    image = scaled;
  }
  return image;
}

int detect(const DetectArgs& a) {
  std::vector<fs::path> path(a.plugin_path.begin(), a.plugin_path.end());
  for (auto& p : PluginLoader::default_search_path()) path.push_back(p);
  PluginLoader loader(path);
  StandaloneContext context(loader, "vision");

  yaml::check_calibration_file(a.camera);
  const CameraModel camera = load_camera_model(a.camera);
  Value spec = Value::make_map();
  spec.set("plugin", Value::from_string(a.plugin));
  Value params = Value::make_map();
  params.set("markers", Value::from_string(fs::absolute(a.markers).string()));
  for (const std::string& o : a.overrides) {
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set '" + o + "': expected KEY=VALUE (a parameter of " + a.plugin + ")");
    params.set(o.substr(0, eq), parse_yaml_scalar(o.substr(eq + 1), "--set " + o.substr(0, eq)));
  }
  spec.set("params", params);

  PluginPtr<Vision> vision;
  try {
    vision = context.create<Vision>(spec);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()));  // a copy: the original's code lives in the plugin
  }
  std::int64_t sequence = 0;
  for (const std::string& file : a.images) {
    msg::CameraFrame frame;
    frame.sequence = sequence++;
    frame.image = read_image(file);
    frame.camera = camera;
    if (frame.image.cols != camera.width || frame.image.rows != camera.height)
      throw InputError(file + ": the image is " + std::to_string(frame.image.cols) + "x" +
                       std::to_string(frame.image.rows) + " but " + a.camera + " (image_width, image_height) is for " +
                       std::to_string(camera.width) + "x" + std::to_string(camera.height));
    msg::Detection d;
    try {
      d = vision->detect(frame);
    } catch (const InputError& e) {
      throw InputError(file + ": " + e.what());
    }
    Json j;
    j["image"] = file;
    j["found"] = d.found;
    if (d.found) {
      j["position"] = vec(d.position_camera);
      j["orientation"] = vec(d.orientation_camera);
      j["reprojection_error_px"] = d.reprojection_error_px;
      Eigen::VectorXd sd(6);
      for (int i = 0; i < 6; ++i) sd[i] = std::sqrt(std::max(0.0, d.covariance_camera(i, i)));
      j["std"] = vec(sd);
    } else {
      j["position"] = nullptr;
      j["orientation"] = nullptr;
      j["reprojection_error_px"] = nullptr;
      j["std"] = nullptr;
    }
    j["leds_used"] = d.markers_used;
    j["blobs"] = d.blobs;
    std::cout << j.dump() << "\n" << std::flush;
  }
  return 0;
}

}  // namespace

void add_vision_commands(CLI::App& app, Action& selected) {
  static DetectArgs args;
  CLI::App* vision = app.add_subcommand("vision", "Vision tools: single-frame detection on image files");
  vision->require_subcommand(1);
  CLI::App* sub = add_command(*vision, "detect",
                              "Detect the marker object in images; one JSON line per image: found, position [m] and "
                              "orientation (w, x, y, z) in the camera frame, reprojection error, LEDs used",
                              selected, [] { return detect(args); });
  sub->add_option("--camera", args.camera,
                  "Camera calibration (OpenCV YAML: camera_matrix, distortion_coefficients, image_width, image_height)")
      ->required();
  sub->add_option("--markers", args.markers, "Marker-set YAML (configs/markers/, docs/vision.md)")->required();
  sub->add_option("images", args.images, "Image files (PNG, JPEG, ... as OpenCV reads them)")->required();
  sub->add_option("--plugin", args.plugin, "Vision plugin (default led_markers)");
  sub->add_option("--set", args.overrides, "Plugin parameter: KEY=VALUE, e.g. threshold=60")->take_all();
  sub->add_option("--plugin-path", args.plugin_path, "Extra plugin directory, searched first");
}

}  // namespace osprey::cli
