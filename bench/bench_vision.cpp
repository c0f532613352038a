// Vision: led_markers' single-frame detection and pose (Vision::detect: blobs, correspondence,
// PnP, gating, covariance) on rendered 640x480 frames of the default marker set at 0.7-2.5 m,
// one of them with two distractor lights. One OpenCV thread: the target is 2 ms per frame on one
// core.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <random>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/families/vision.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/vision/led_renderer.hpp"
#include "osprey/vision/marker_set.hpp"

namespace {

namespace fs = std::filesystem;
namespace lm = osprey::led_markers;

fs::path source(const std::string& relative) { return fs::path(OSPREY_SOURCE_DIR) / relative; }

void BM_LedDetect(benchmark::State& state) {
  cv::setNumThreads(1);
  const osprey::CameraModel camera = osprey::load_camera_model(source("configs/cameras/firefly_640x480.yaml"));
  const fs::path markers_file = source("configs/markers/paper_bottle.yaml");
  const lm::MarkerSet markers = lm::load_marker_set(markers_file);

  osprey::PluginLoader loader(osprey::PluginLoader::default_search_path());
  osprey::StandaloneContext context(loader, "bench");
  osprey::Value spec = osprey::Value::make_map();
  spec.set("plugin", osprey::Value::from_string("led_markers"));
  osprey::Value params = osprey::Value::make_map();
  params.set("markers", osprey::Value::from_string(markers_file.string()));
  spec.set("params", params);
  osprey::PluginPtr<osprey::Vision> vision = context.create<osprey::Vision>(spec);

  // Frames: the object facing the camera within +-30 deg of yaw, at several ranges.
  std::mt19937_64 rng(5);
  std::vector<osprey::msg::CameraFrame> frames;
  const double ranges[] = {0.7, 1.0, 1.5, 2.0, 2.5, 1.2};
  for (int k = 0; k < 6; ++k) {
    lm::SceneSample s;
    const double yaw = (k - 2.5) * 0.2;
    Eigen::Matrix3d facing;
    facing.col(0) = Eigen::Vector3d(0, 0, -1);
    facing.col(1) = Eigen::Vector3d(1, 0, 0);
    facing.col(2) = Eigen::Vector3d(0, -1, 0);
    s.object_in_camera.R = facing * osprey::geometry::so3_exp(Eigen::Vector3d(0, 0, yaw));
    s.object_in_camera.p = Eigen::Vector3d(0.05 * (k - 2), 0.03 * (k % 3 - 1), ranges[k]);
    if (k == 5) {
      s.lights.push_back(lm::BackgroundLight{Eigen::Vector3d(-0.3, -0.2, 2.0), 0.003, 1.0});
      s.lights.push_back(lm::BackgroundLight{Eigen::Vector3d(0.4, 0.1, 3.0), 0.003, 1.0});
    }
    osprey::msg::CameraFrame f;
    f.sequence = k;
    f.image = lm::render_frame(markers, camera, {s}, lm::RenderOptions{}, rng);
    f.camera = camera;
    frames.push_back(f);
  }
  std::size_t i = 0;
  std::int64_t found = 0;
  for (auto _ : state) {
    const osprey::msg::Detection d = vision->detect(frames[i]);
    benchmark::DoNotOptimize(d);
    found += d.found ? 1 : 0;
    i = (i + 1) % frames.size();
  }
  state.counters["found_fraction"] =
      benchmark::Counter(static_cast<double>(found) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_LedDetect)->Name("BM_LedDetect/640x480")->Unit(benchmark::kMicrosecond);

}  // namespace
