// The split pick-and-place (configs/graphs/sim_pick_and_place_split.yaml) as child processes for
// the multi-process mission tests: one `osprey run --process P` each, its stderr in a file, its
// --out directory (summary.json, log/*.csv) in a temp dir, optionally inside a network namespace.
#pragma once

#include <chrono>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../integration/test_support.hpp"
#include "child_process.hpp"

namespace osprey::test {

/// The split mission runs in real time: under ASan and UBSan (OSPREY_SANITIZE) the NMPC and the
/// 500 Hz plant miss their deadlines (measured: all 5 mission tests failed, 3 on a tilt abort and
/// 2 off the drop-off), so the mission tests skip there. They ran under the sanitizers once (session 4, no
/// sanitizer report); the DDS layer itself is covered there by the unit and DdsDeploy tests.
#ifdef OSPREY_SANITIZE_BUILD
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif
inline constexpr const char* kRealTimeUnderSanitizers =
    "a real-time mission needs the optimized build's speed; under the sanitizers the NMPC misses its deadlines";

inline const std::string kSplitGraph = std::string(OSPREY_SOURCE_DIR) + "/configs/graphs/sim_pick_and_place_split.yaml";

/// Environment that selects the deployment's domain and vehicle id (the split graph reads them).
inline std::vector<std::string> deploy_env(std::uint32_t domain, const std::string& vehicle) {
  return {"OSPREY_DEPLOY_DOMAIN=" + std::to_string(domain), "OSPREY_VEHICLE_ID=" + vehicle};
}

/// `prefix` (e.g. {"/usr/sbin/ip", "netns", "exec", NS}) runs the CLI inside a namespace.
struct DeployedProcess {
  TempDir dir;
  std::unique_ptr<ChildProcess> child;
  /// `graph`: the split graph, or a variant of it (tests/dds/graphs/secure_split.yaml).
  DeployedProcess(const std::string& process, const std::vector<std::string>& env,
                  const std::vector<std::string>& extra = {}, const std::vector<std::string>& prefix = {},
                  const std::string& graph = kSplitGraph) {
    std::vector<std::string> argv = prefix;
    for (const std::string& a : {std::string(OSPREY_CLI), std::string("run"), graph, std::string("--process"), process,
                                 std::string("--out"), (dir.path() / "out").string()})
      argv.push_back(a);
    argv.insert(argv.end(), extra.begin(), extra.end());
    child = std::make_unique<ChildProcess>(argv, env, (dir.path() / "stderr.txt").string());
  }
  int wait(std::chrono::seconds timeout) { return child->wait(timeout).value_or(-100); }
  std::string log() const { return read_file(dir.path() / "stderr.txt"); }
  /// Polls the log until it contains `text` at or after character `from`.
  bool wait_for_log(const std::string& text, std::chrono::seconds timeout, std::size_t from = 0) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (log().find(text, from) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  nlohmann::json summary() const {
    const std::string text = read_file(dir.path() / "out" / "summary.json");
    return text.empty() ? nlohmann::json() : nlohmann::json::parse(text);
  }
  /// Rows of a recorded topic (headers skipped), each as numbers, from every file topics.csv lists
  /// for it (a topic whose messages change shape has a file per shape), file by file.
  std::vector<std::vector<double>> csv(const std::string& topic) const {
    const std::filesystem::path log = dir.path() / "out" / "log";
    std::vector<std::vector<double>> rows;
    std::ifstream index(log / "topics.csv");
    std::string entry;
    while (std::getline(index, entry)) {
      if (entry.rfind(topic + ",", 0) != 0) continue;
      std::ifstream in(log / entry.substr(entry.rfind(',') + 1));
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        std::vector<double> row;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) row.push_back(cell.empty() ? 0.0 : std::stod(cell));
        rows.push_back(std::move(row));
      }
    }
    return rows;
  }
};

}  // namespace osprey::test
