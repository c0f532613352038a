// A plugin's `model` parameter (docs/plugins.md, "The model parameter"): the model YAML (URDF +
// rotors) that every plugin takes under that name. This loads it for the plugins that compute on
// the multibody model itself (the simulator, the estimator, the controllers); the components that
// compute with a dynamics-model plugin load it through osprey/nested_model.hpp.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_error.hpp"
#include "osprey/params.hpp"
#include "osprey/value.hpp"

namespace osprey::multibody {

/// The robot description of parameter `key`. A relative path is relative to the file that sets it
/// (path parameters arrive resolved; a plain string one may not). A rejected model is an
/// InputError at the parameter's file:line: "parameter 'model': <the model's error>".
inline RobotDescription load_model_param(const Params& p, const std::string& key = "model") {
  const SourceLocation& where = p.where(key);
  std::filesystem::path file = p.get_string(key);
  if (file.is_relative() && where.known() && where.line > 0)
    file = std::filesystem::path(where.file).parent_path() / file;
  try {
    return load_model(file);
  } catch (const ModelError& e) {
    throw InputError(where, "parameter '" + key + "': " + e.what());
  }
}

/// The multibody model of `description` (what load_model_param returned for parameter `key`) with
/// gravity `gravity` (world frame); a description the model refuses is an InputError as above.
inline Model model_from_param(const Params& p, RobotDescription description, const Eigen::Vector3d& gravity,
                              const std::string& key = "model") {
  try {
    return Model(std::move(description), gravity);
  } catch (const ModelError& e) {
    throw InputError(p.where(key), "parameter '" + key + "': " + e.what());
  }
}

/// The multibody model of parameter `key` with gravity `gravity` (world frame); errors as above.
inline Model model_from_param(const Params& p, const Eigen::Vector3d& gravity, const std::string& key = "model") {
  return model_from_param(p, load_model_param(p, key), gravity, key);
}

/// The same with standard gravity.
inline Model model_from_param(const Params& p, const std::string& key = "model") {
  return model_from_param(p, Eigen::Vector3d(0.0, 0.0, -kStandardGravity), key);
}

}  // namespace osprey::multibody
