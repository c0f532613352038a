#include "recorded_frames.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "osprey/core/limits.hpp"
#include "osprey/core/yaml_document.hpp"

namespace osprey::camera_folder {

namespace fs = std::filesystem;

namespace {

struct Stamp {
  double seconds = 0;
  int line = 0;
};

/// The stamp of each file name in `text`.
std::map<std::string, Stamp> parse_stamps(const std::string& text, const std::string& file) {
  std::map<std::string, Stamp> stamps;
  std::size_t start = 0;
  int number = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::size_t comma = line.find(',');
    double s = 0;
    try {
      if (comma == std::string::npos) throw std::invalid_argument("no comma");
      s = std::stod(line.substr(comma + 1));
    } catch (const std::exception&) {
      if (number == 1) continue;  // a header
      throw InputError(SourceLocation{file, number, 1}, "expected 'file,stamp_s', got '" + line + "'");
    }
    if (!std::isfinite(s)) throw InputError(SourceLocation{file, number, 1}, "stamp_s must be finite");
    stamps[line.substr(0, comma)] = {s, number};
  }
  return stamps;
}

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", s);
  return text;
}

}  // namespace

std::vector<Time> read_frame_offsets(const fs::path& stamps_file, const std::vector<fs::path>& files) {
  const std::string name = stamps_file.string();
  const std::map<std::string, Stamp> stamps =
      parse_stamps(yaml::read_input_file(stamps_file, {"timestamps", "of lines 'file,stamp_s'"}), name);
  std::vector<Time> offsets;
  double first = 0, previous = -1e300;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto it = stamps.find(files[i].filename().string());
    if (it == stamps.end())
      throw InputError(name + ": no timestamp for '" + files[i].filename().string() +
                       "' (every image of the folder needs a line 'file,stamp_s')");
    const SourceLocation where{name, it->second.line, 1};
    const double s = it->second.seconds;
    if (i == 0) first = s;
    if (s <= previous)
      throw InputError(where, "timestamps must increase in file-name order ('" + files[i].filename().string() + "')");
    previous = s;
    // A recording is at most a run long (limits.hpp): its offsets fit osprey::Time's nanoseconds.
    if (!(s - first <= limits::kMaxRunSeconds))
      throw InputError(where, "'" + files[i].filename().string() + "' is " + seconds_text(s - first) +
                                  " s after the first frame, more than a run's longest (" +
                                  seconds_text(limits::kMaxRunSeconds) + " s, one year)");
    offsets.push_back(from_seconds(s - first));
  }
  return offsets;
}

cv::Mat decode_frame(const fs::path& file, const CameraModel& camera, std::string& problem) {
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    problem = "cannot decode the image (" + e.err + ")";
    return {};
  }
  if (image.empty()) {
    problem = "cannot decode the image";
    return {};
  }
  if (image.cols != camera.width || image.rows != camera.height) {
    problem = "the image size differs from the calibration";
    return {};
  }
  return image;
}

}  // namespace osprey::camera_folder
