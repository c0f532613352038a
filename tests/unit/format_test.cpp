// osprey/format.hpp: each formatter writes exactly the bytes of the printf conversion it replaces
// (logs and CSV files stay byte-identical), for ordinary, tiny, huge and non-finite values.
#include "osprey/format.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string printf_text(const char* format, int precision, double v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, precision, v);
  return buf;
}

const std::vector<double>& values() {
  static const std::vector<double> v = {0.0,
                                        -0.0,
                                        1.0,
                                        -2.5,
                                        0.1,
                                        1.0 / 3.0,
                                        123456789.0,
                                        1e-7,
                                        6.02e23,
                                        -1e300,
                                        0.0005,
                                        9.9995,
                                        0.015,
                                        1e21,
                                        42.4242,
                                        1e-310,
                                        std::numeric_limits<double>::infinity(),
                                        -std::numeric_limits<double>::infinity(),
                                        std::numeric_limits<double>::quiet_NaN()};
  return v;
}

TEST(Format, SignificantIsPrintfG) {
  for (int digits : {1, 3, 6, 9, 17})
    for (double v : values()) EXPECT_EQ(osprey::format_significant(v, digits), printf_text("%.*g", digits, v)) << v;
}

TEST(Format, SignificantDefaultsToTheStreamsSixDigits) {
  for (double v : values()) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    EXPECT_EQ(osprey::format_significant(v), s.str()) << v;
  }
}

TEST(Format, FixedIsPrintfF) {
  for (int decimals : {0, 1, 3})
    for (double v : values()) EXPECT_EQ(osprey::format_fixed(v, decimals), printf_text("%.*f", decimals, v)) << v;
}

TEST(Format, ScientificIsPrintfE) {
  for (int decimals : {0, 2, 3, 9})
    for (double v : values()) EXPECT_EQ(osprey::format_scientific(v, decimals), printf_text("%.*e", decimals, v)) << v;
}

TEST(Format, ExactReadsBackToTheSameDouble) {
  for (double v : values()) {
    EXPECT_EQ(osprey::format_exact(v), printf_text("%.*g", 17, v));
    if (v == v) {  // not NaN
      EXPECT_EQ(std::strtod(osprey::format_exact(v).c_str(), nullptr), v) << osprey::format_exact(v);
    }
  }
}

TEST(Format, ExactListIsAFlowList) {
  const double v[] = {1.0, 0.1, -2.0};
  EXPECT_EQ(osprey::format_exact_list(std::vector<double>(v, v + 3)), "[1, 0.10000000000000001, -2]");
  EXPECT_EQ(osprey::format_exact_list(std::vector<double>{}), "[]");
}

}  // namespace
