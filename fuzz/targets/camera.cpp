// Camera calibrations (OpenCV YAML or XML, camera_folder, camera_synthetic, osprey vision): the
// input layer's pre-checks, then OpenCV's cv::FileStorage through load_camera_model.
#include "osprey/messages/camera.hpp"
#include "fuzz_target.hpp"
#include "osprey/core/yaml_document.hpp"

OSPREY_FUZZ_TARGET(camera) {
  namespace fz = osprey::fuzz;
  const auto file = fz::write_file("camera.yaml", input);
  fz::expect_clean([&] {
    osprey::yaml::check_calibration_file(file);
    osprey::load_camera_model(file);
  });
}
