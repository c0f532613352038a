// Generic numeric messages (mocks, diagnostics, simple signals).
#pragma once

#include <string_view>
#include <vector>

#include "osprey/time.hpp"

namespace osprey::msg {

/// A vector of doubles.
struct Vector {
  static constexpr std::string_view kTypeName = "osprey.msg.Vector";
  Time stamp = 0;
  std::vector<double> data;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("data", m.data);
  }
};

/// One double.
struct Scalar {
  static constexpr std::string_view kTypeName = "osprey.msg.Scalar";
  Time stamp = 0;
  double value = 0.0;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("value", m.value);
  }
};

}  // namespace osprey::msg
