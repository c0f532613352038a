// Numbers as text for log lines, messages, CSV cells and override text: one formatter, so that a
// number reads the same in every plugin's log. Each function is exactly printf's conversion (and
// iostream's, at the same precision), but independent of the C locale: a host that sets LC_NUMERIC
// for a GUI still writes '.' and the same bytes.
//
//   format_significant(v, 6)   printf "%.6g"   (std::ostream with precision(6), its default)
//   format_fixed(v, 3)         printf "%.3f"
//   format_scientific(v, 3)    printf "%.3e"
//   format_exact(v)            printf "%.17g"  (reads back to the same double)
//   format_exact_list(v)       "[a, b, c]" of format_exact
#pragma once

#include <charconv>
#include <string>

namespace osprey {

/// `v` with `digits` significant digits, fixed or scientific notation whichever is shorter, trailing
/// zeros dropped (printf "%.<digits>g"; digits < 1 counts as 1, as in printf).
inline std::string format_significant(double v, int digits = 6) {
  char buf[64];  // sign, 17 digits, point, exponent: far below 64 for digits <= 40
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

/// `v` with `decimals` digits after the point (printf "%.<decimals>f").
inline std::string format_fixed(double v, int decimals) {
  char buf[400];  // DBL_MAX has 309 digits before the point
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

/// `v` as d.ddde+XX with `decimals` digits after the point (printf "%.<decimals>e").
inline std::string format_scientific(double v, int decimals) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, decimals);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

/// `v` with 17 significant digits: the text reads back to exactly the same double (printf "%.17g").
inline std::string format_exact(double v) { return format_significant(v, 17); }

/// A YAML flow list "[a, b, c]" of format_exact numbers (graph and problem override text); `values`
/// is anything with size() and operator[] (an Eigen vector or segment, a std::vector).
template <class Values>
std::string format_exact_list(const Values& values) {
  std::string s = "[";
  for (decltype(values.size()) i = 0; i < values.size(); ++i) s += (i ? ", " : "") + format_exact(values[i]);
  return s + "]";
}

}  // namespace osprey
