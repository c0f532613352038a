// Generic numeric messages (mocks, diagnostics, simple signals).
#pragma once

#include <string_view>
#include <vector>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// A vector of doubles.
struct Vector {
  static constexpr std::string_view kTypeName = "osprey.msg.Vector";
  Time stamp = 0;
  std::vector<double> data;

  OSPREY_FIELDS(data)
};

/// One double.
struct Scalar {
  static constexpr std::string_view kTypeName = "osprey.msg.Scalar";
  Time stamp = 0;
  double value = 0.0;

  OSPREY_FIELDS(value)
};

}  // namespace osprey::msg
