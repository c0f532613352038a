// The outside input of camera_folder, apart from the plugin (so the fuzz target and the tests call
// it directly): the image files of a recording and their timestamps.csv.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "osprey/messages/camera.hpp"
#include "osprey/time.hpp"

namespace osprey::camera_folder {

/// Each of `files`' capture time relative to the first, from a timestamps file of lines
/// "file,stamp_s" (a header line, empty lines and '#' comments are allowed). Read through the input
/// layer (a regular file of bounded size). Throws InputError naming the file and line when a line
/// is malformed, a stamp is not finite, a file has no stamp or the stamps do not increase in
/// `files`' order.
std::vector<Time> read_frame_offsets(const std::filesystem::path& stamps_file,
                                     const std::vector<std::filesystem::path>& files);

/// One recorded frame decoded as it was stored (cv::IMREAD_UNCHANGED). Empty, with `problem` set,
/// when the file cannot be decoded or its size differs from `camera`'s; never throws on the file's
/// content.
cv::Mat decode_frame(const std::filesystem::path& file, const CameraModel& camera, std::string& problem);

}  // namespace osprey::camera_folder
