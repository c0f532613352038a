// camera_folder's recorded input: IMAGE #%% TIMESTAMPS. The image (any format OpenCV reads; the
// folder camera reads every file by its content) is decoded as the plugin does, against a 64x48
// calibration and against the image's own size (so that decoded images reach the size check's
// accepting side); TIMESTAMPS is the folder's timestamps.csv for the files frame.png and
// frame2.png.
// fuzz-options: -max_len=65536
#include "fuzz_target.hpp"
#include "recorded_frames.hpp"

OSPREY_FUZZ_TARGET(camera_folder) {
  namespace fz = osprey::fuzz;
  namespace cf = osprey::camera_folder;
  const auto parts = fz::split_sections(input, 2);
  const auto image = fz::write_file("frame.png", parts[0]);
  const auto stamps = fz::write_file("timestamps.csv", parts[1]);
  fz::expect_clean([&] {
    osprey::CameraModel camera;
    camera.width = 64;
    camera.height = 48;
    std::string problem;
    const cv::Mat decoded = cf::decode_frame(image, camera, problem);
    if (decoded.empty() && problem.empty()) throw std::logic_error("decode_frame: empty image without a problem");
    cf::read_frame_offsets(stamps, {image, image.parent_path() / "frame2.png"});
  });
}
