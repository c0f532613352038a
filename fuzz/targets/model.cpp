// Model files (osprey model info): MODEL_YAML #%% URDF, written as input/model.yaml and
// input/robot.urdf (`urdf: robot.urdf`). Loaded, built into a Model, and its hover controls
// computed (the checks `osprey model info` and the dynamics plugins make).
#include "osprey/multibody/model.hpp"
#include "fuzz_target.hpp"
#include "osprey/multibody/loader.hpp"

OSPREY_FUZZ_TARGET(model) {
  namespace fz = osprey::fuzz;
  namespace mb = osprey::multibody;
  const auto parts = fz::split_sections(input, 2);
  const auto file = fz::write_file("model.yaml", parts[0]);
  fz::write_file("robot.urdf", parts[1]);
  fz::expect_clean([&] {
    const mb::Model model(mb::load_model(file));
    mb::Data data = model.create_data();
    model.hover_controls(data, Eigen::VectorXd::Zero(model.num_joints()));
  });
}
