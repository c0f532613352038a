// The one exception type of the multibody library: a robot description or model file that cannot
// be used. Messages name the file (with line and column where one is known), say what was
// expected, and suggest the nearest valid name when a name was wrong.
#pragma once

#include <stdexcept>
#include <string>

namespace osprey::multibody {

/// Thrown for every rejected robot description, URDF file or model YAML file.
class ModelError : public std::runtime_error {
 public:
  explicit ModelError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace osprey::multibody
