// Files of the source tree and of a test: where the sources are, reading a file whole, and a
// temporary directory that cleans up after itself. Header-only, the standard library alone (the
// unit tests, the integration tests and bench/ include it).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#ifndef OSPREY_SOURCE_DIR
#error "OSPREY_SOURCE_DIR must be defined (the source tree holding configs/ and tests/data/)"
#endif

namespace osprey::test {

/// The source tree: $OSPREY_SOURCE_DIR when set (a test run against another checkout), else the
/// tree this executable was built from (the OSPREY_SOURCE_DIR compile definition).
inline std::filesystem::path source_dir() {
  if (const char* env = std::getenv("OSPREY_SOURCE_DIR")) return env;
  return OSPREY_SOURCE_DIR;
}

#ifdef OSPREY_BINARY_DIR
/// The folder of the plugins built with the tests (OSPREY_BINARY_DIR, a compile definition of the
/// test executables that load plugins, is the build tree).
inline std::filesystem::path built_plugins() { return std::filesystem::path(OSPREY_BINARY_DIR) / "plugins"; }
#endif

/// `relative` in the source tree, e.g. source_path("configs/graphs/sim_plant_hover.yaml").
inline std::filesystem::path source_path(const std::string& relative) { return source_dir() / relative; }

/// The whole file, byte for byte; empty if it cannot be read.
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A fresh directory under the system temp dir, removed when the object goes away.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("osprey_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  /// Writes `text` to `name` in the directory; returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace osprey::test
