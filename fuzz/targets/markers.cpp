// Marker sets (led_markers, camera_synthetic, osprey vision): input/markers.yaml.
#include "fuzz_target.hpp"
#include "osprey/vision/marker_set.hpp"

OSPREY_FUZZ_TARGET(markers) {
  namespace fz = osprey::fuzz;
  const auto file = fz::write_file("markers.yaml", input);
  fz::expect_clean([&] { osprey::led_markers::load_marker_set(file); });
}
