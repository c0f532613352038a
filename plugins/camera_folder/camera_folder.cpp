// camera_folder: replays recorded camera frames (image files in a folder, in name order) with
// their recorded timestamps, on the executor's clock.
//
// Timestamps: `timestamps.csv` in the folder, lines "file,stamp_s" (a header line is allowed),
// gives each image's capture time; the first image plays at the node's first step and the others
// at their offsets from it (a frame is published at the first step at or after its time).
// Without the file, one image per step. At the end: stop the run (stop_at_end) or loop.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "osprey/core/yaml_document.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/plugin.hpp"
#include "recorded_frames.hpp"

namespace osprey::camera_folder {
namespace {

namespace fs = std::filesystem;

class CameraFolder final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "camera_folder";
    d.version = "1.0.0";
    d.description = "Replays recorded frames (image files in a folder) with their timestamps (timestamps.csv)";
    d.default_rate_hz = 100.0;
    d.params = {
        ParamSpec::path("folder").describe("folder of image files (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm)"),
        ParamSpec::path("camera").describe("camera calibration of the recording (OpenCV YAML)"),
        ParamSpec::boolean("loop", false).describe("start again after the last frame"),
        ParamSpec::boolean("stop_at_end", false).describe("end the run after the last frame (when not looping)"),
        ParamSpec::real("exposure_s", 0.0).range(0, 1).describe("exposure time of the recording [s] (0: unknown)"),
    };
    d.reports = {
        {"frames", "frames published"},
        {"bad_frames", "files that could not be read as an image"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    osprey::yaml::check_calibration_file(p.get_string("camera"));
    camera_ = load_camera_model(p.get_string("camera"));
    const fs::path folder = p.get_string("folder");
    if (!fs::is_directory(folder))
      throw InputError(p.where("folder"), "parameter 'folder': '" + folder.string() + "' is not a folder");
    static const std::vector<std::string> kExtensions{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
    for (const auto& e : fs::directory_iterator(folder)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (e.is_regular_file() && std::find(kExtensions.begin(), kExtensions.end(), ext) != kExtensions.end())
        files_.push_back(e.path());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty())
      throw InputError(p.where("folder"), "parameter 'folder': no image files in '" + folder.string() + "'");
    const fs::path stamps = folder / "timestamps.csv";
    if (fs::exists(stamps)) offsets_ = read_frame_offsets(stamps, files_);
    loop_ = p.get_bool("loop");
    stop_at_end_ = p.get_bool("stop_at_end");
    exposure_ = p.get_double("exposure_s");
  }

  void DoStep(Time t) override {
    if (!started_) {
      started_ = true;
      start_ = t;
    }
    if (next_ >= files_.size()) {
      if (!loop_) {
        if (stop_at_end_ && !stop_requested_) {
          stop_requested_ = true;
          context().request_stop(true, "camera_folder: the last recorded frame was played");
        }
        return;
      }
      next_ = 0;
      start_ = t;
    }
    if (!offsets_.empty() && t - start_ < offsets_[next_]) return;  // not yet time for it
    const fs::path& file = files_[next_];
    const Time stamp = offsets_.empty() ? t : start_ + offsets_[next_];
    ++next_;
    auto f = std::make_shared<msg::CameraFrame>();
    f->stamp = stamp;
    f->sequence = sequence_;
    f->camera = camera_;
    f->exposure_s = exposure_;
    std::string problem;
    f->image = decode_frame(file, camera_, problem);
    if (f->image.empty()) {
      if (bad_++ == 0) log().warn(file.string() + ": " + problem + "; skipped");
      return;
    }
    ++sequence_;
    frame_.publish(std::shared_ptr<const msg::CameraFrame>(std::move(f)));
  }

  void DoDeactivate() override {
    context().report("frames", Value::from_int(sequence_));
    context().report("bad_frames", Value::from_int(bad_));
  }

 private:
  osprey::OutputPort<osprey::msg::CameraFrame> frame_{*this, "frame",
                                                      "recorded frames; stamp = first step + recorded offset"};
  CameraModel camera_;
  std::vector<fs::path> files_;
  std::vector<Time> offsets_;
  bool loop_ = false, stop_at_end_ = false, started_ = false, stop_requested_ = false;
  double exposure_ = 0;
  Time start_ = 0;
  std::size_t next_ = 0;
  std::int64_t sequence_ = 0, bad_ = 0;
};

}  // namespace
}  // namespace osprey::camera_folder

OSPREY_PLUGIN(osprey::camera_folder::CameraFolder)
