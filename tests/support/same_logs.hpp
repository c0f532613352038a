// The determinism check of the sim-time tests: every log file of run `a` is equal, byte for byte,
// to the same file of run `b` (same graph, same seed). Returns how many non-empty files it compared
// (a topic that never published has an empty file), so a caller can demand that enough of them hold data.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <string>

#include "paths.hpp"

namespace osprey::test {

inline std::size_t expect_same_logs(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::size_t compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(a / "log")) {
    const auto name = entry.path().filename();
    const std::string first = read_file(entry.path());
    EXPECT_EQ(first, read_file(b / "log" / name)) << name << " differs between two runs with the same seed";
    if (!first.empty()) ++compared;
  }
  return compared;
}

}  // namespace osprey::test
