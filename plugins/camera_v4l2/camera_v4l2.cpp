// camera_v4l2: a real camera read through OpenCV's cv::VideoCapture (V4L2 backend). Real time
// only: each step grabs the newest frame (the capture buffer is one frame deep, so a slow reader
// gets fresh frames, not a backlog) and stamps it with the executor's clock at the grab minus half
// the exposure (the middle of the exposure, as msg::CameraFrame requires).
#include <dlfcn.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <string>

#include "osprey/core/yaml_document.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/plugin.hpp"

namespace osprey::camera_v4l2 {
namespace {

/// OpenCV's videoio keeps its backend registry in static storage it never frees. When this
/// plugin is unloaded, libopencv_videoio would be unmapped with it and LeakSanitizer would report
/// that storage as leaked (19 allocations, 12.6 kB, at every `osprey plugins`). Keeping the
/// library mapped for the life of the process (RTLD_NODELETE on the already loaded library)
/// leaves it reachable. Hand-written: no packaged library offers this.
const bool kVideoioPinned = [] {
  Dl_info info{};
  const auto symbol = &cv::videoio_registry::getBackendName;
  void* address = nullptr;
  static_assert(sizeof(address) == sizeof(symbol));
  std::memcpy(&address, &symbol, sizeof(address));
  if (dladdr(address, &info) == 0 || info.dli_fname == nullptr) return false;
  return dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE) != nullptr;
}();

class CameraV4l2 final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "camera_v4l2";
    d.version = "1.0.0";
    d.description = "Real camera through OpenCV VideoCapture (V4L2); mono 8-bit frames with the calibration";
    d.default_rate_hz = 30.0;
    d.params = {
        ParamSpec::string("device", "/dev/video0").describe("V4L2 device path, or a camera index such as '0'"),
        ParamSpec::path("camera").describe("calibration of this camera (OpenCV YAML); sets the capture size"),
        ParamSpec::real("fps", 30.0).range(1, 1000).describe("requested frame rate [Hz]"),
        ParamSpec::real("exposure_s", 0.0)
            .range(0, 1)
            .describe("manual exposure [s] (0: the camera's automatic exposure)"),
        ParamSpec::boolean("mono", true).describe("convert colour frames to 8-bit grey"),
    };
    d.reports = {
        {"frames", "frames published"},
        {"grab_failures", "grabs the device did not answer"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    osprey::yaml::check_calibration_file(p.get_string("camera"));
    camera_ = load_camera_model(p.get_string("camera"));
    device_ = p.get_string("device");
    fps_ = p.get_double("fps");
    exposure_ = p.get_double("exposure_s");
    mono_ = p.get_bool("mono");
    if (!context().real_time())
      throw InputError(p.where("device"), "camera_v4l2 reads a real camera: run the graph in real time (--real-time)");
  }

  void DoActivate() override {
    const bool index = !device_.empty() && device_.find_first_not_of("0123456789") == std::string::npos;
    const bool opened = index ? capture_.open(std::stoi(device_), cv::CAP_V4L2) : capture_.open(device_, cv::CAP_V4L2);
    if (!opened) throw std::runtime_error("camera_v4l2: cannot open '" + device_ + "' through V4L2");
    capture_.set(cv::CAP_PROP_FRAME_WIDTH, camera_.width);
    capture_.set(cv::CAP_PROP_FRAME_HEIGHT, camera_.height);
    capture_.set(cv::CAP_PROP_FPS, fps_);
    capture_.set(cv::CAP_PROP_BUFFERSIZE, 1);
    if (exposure_ > 0) {
      capture_.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);           // V4L2: 1 = manual
      capture_.set(cv::CAP_PROP_EXPOSURE, exposure_ * 1e4);  // V4L2 units of 100 us
    }
    const int w = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
    const int h = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
    if (w != camera_.width || h != camera_.height)
      throw std::runtime_error("camera_v4l2: '" + device_ + "' delivers " + std::to_string(w) + "x" +
                               std::to_string(h) + " but the calibration is for " + std::to_string(camera_.width) +
                               "x" + std::to_string(camera_.height));
  }

  void DoStep(Time) override {
    if (!capture_.grab()) {
      if (failures_++ == 0) log().warn("camera_v4l2: grab failed on '" + device_ + "'");
      return;
    }
    const Time grabbed = context().now();
    auto f = std::make_shared<msg::CameraFrame>();
    cv::Mat raw;
    if (!capture_.retrieve(raw) || raw.empty()) {
      ++failures_;
      return;
    }
    if (mono_ && raw.channels() == 3)
      cv::cvtColor(raw, f->image, cv::COLOR_BGR2GRAY);
    else
      f->image = raw;
    f->stamp = grabbed - from_seconds(0.5 * exposure_);
    f->sequence = sequence_++;
    f->camera = camera_;
    f->exposure_s = exposure_;
    frame_.publish(std::shared_ptr<const msg::CameraFrame>(std::move(f)));
  }

  void DoDeactivate() override {
    capture_.release();
    context().report("frames", Value::from_int(sequence_));
    context().report("grab_failures", Value::from_int(failures_));
  }

 private:
  osprey::OutputPort<osprey::msg::CameraFrame> frame_{*this, "frame",
                                                      "camera frames; stamp = grab time - exposure / 2"};
  CameraModel camera_;
  std::string device_;
  double fps_ = 30, exposure_ = 0;
  bool mono_ = true;
  cv::VideoCapture capture_;
  std::int64_t sequence_ = 0, failures_ = 0;
};

}  // namespace
}  // namespace osprey::camera_v4l2

OSPREY_PLUGIN(osprey::camera_v4l2::CameraV4l2)
