#include "recorded_frames.hpp"

#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "osprey/core/yaml_document.hpp"

namespace osprey::camera_folder {

namespace fs = std::filesystem;

namespace {

/// The stamp of each file name in `text`.
std::map<std::string, double> parse_stamps(const std::string& text, const std::string& file) {
  std::map<std::string, double> stamps;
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
    stamps[line.substr(0, comma)] = s;
  }
  return stamps;
}

}  // namespace

std::vector<Time> read_frame_offsets(const fs::path& stamps_file, const std::vector<fs::path>& files) {
  const std::string name = stamps_file.string();
  const std::map<std::string, double> stamps =
      parse_stamps(yaml::read_input_file(stamps_file, {"timestamps", "of lines 'file,stamp_s'"}), name);
  std::vector<Time> offsets;
  double first = 0, previous = -1e300;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto it = stamps.find(files[i].filename().string());
    if (it == stamps.end())
      throw InputError(name + ": no timestamp for '" + files[i].filename().string() +
                       "' (every image of the folder needs a line 'file,stamp_s')");
    if (i == 0) first = it->second;
    if (it->second <= previous)
      throw InputError(name + ": timestamps must increase in file-name order ('" + files[i].filename().string() + "')");
    previous = it->second;
    offsets.push_back(from_seconds(it->second - first));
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
