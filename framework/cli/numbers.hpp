// Checked numeric options: every number on the command line is finite and within a documented
// bound (docs/limits.md), so that `--duration 1e300`, `nan` or `-1` is an error, not a silent
// default or an overflowed clock.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

#include "osprey/format.hpp"

namespace osprey::cli {

/// A finite number in (0, hi], or [0, hi] with `zero_allowed`: "--duration: expected seconds in
/// (0, 3.15576e+07], got 'nan'".
inline CLI::Validator seconds_option(double hi, bool zero_allowed = false) {
  const std::string range = std::string(zero_allowed ? "[0, " : "(0, ") + format_significant(hi) + "]";
  return CLI::Validator(
      [hi, zero_allowed, range](std::string& text) -> std::string {
        double v = 0;
        const char* end = text.data() + text.size();
        const auto [p, ec] = std::from_chars(text.data(), end, v);
        const bool number = ec == std::errc() && p == end && std::isfinite(v);
        if (number && v <= hi && (v > 0 || (zero_allowed && v == 0))) return {};
        return "expected seconds in " + range + ", got '" + text + "'";
      },
      "SECONDS in " + range);
}

/// An integer in [lo, hi] (no sign for lo >= 0, no fraction, no exponent).
inline CLI::Validator integer_option(std::int64_t lo, std::int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::int64_t v = 0;
        const char* end = text.data() + text.size();
        const auto [p, ec] = std::from_chars(text.data(), end, v);
        if (ec == std::errc() && p == end && v >= lo && v <= hi) return {};
        return "expected an integer in " + range + ", got '" + text + "'";
      },
      "INT in " + range);
}

}  // namespace osprey::cli
