// Durable flight logs (issue 13, docs/reliability.md): `osprey run` stopped by SIGINT or SIGTERM
// at seeded moments writes run.json and summary.json with the stop reason and exits 128 + N;
// SIGKILL at 20 seeded moments leaves every CSV readable up to its last flush; a full disk and a
// read-only output folder are reported once while the control loop runs to its end.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "../dds/child_process.hpp"
#include "osprey/core/recorder.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr double kFlushPeriodS = 0.1;  // RecorderOptions::flush_period, the default
constexpr auto kPoll = milliseconds(5);

/// `osprey run demo_mock.yaml --out OUT --duration 600 [--real-time]`, output into OUT.txt.
std::unique_ptr<ChildProcess> start_demo(const fs::path& out, bool real_time) {
  std::vector<std::string> args = {OSPREY_CLI, "run",        source_path("configs/graphs/demo_mock.yaml").string(),
                                   "--out",    out.string(), "--duration",
                                   "600"};
  if (real_time) args.push_back("--real-time");
  return std::make_unique<ChildProcess>(args, std::vector<std::string>{}, out.string() + ".txt");
}

/// When `file` appeared with at least `bytes` bytes, polled.
Clock::time_point wait_for_file(const fs::path& file, std::uintmax_t bytes = 0) {
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  std::error_code ec;
  while (!(fs::exists(file) && fs::file_size(file, ec) >= bytes) && Clock::now() < deadline)
    std::this_thread::sleep_for(kPoll);
  return Clock::now();
}

/// The files topics.csv lists (a topic whose messages change shape has more than one).
std::vector<fs::path> topic_files(const fs::path& log_dir) {
  std::vector<fs::path> files;
  std::ifstream in(log_dir / "topics.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) files.push_back(log_dir / line.substr(line.rfind(',') + 1));
  return files;
}

int count(const std::string& text, const std::string& fragment) {
  int n = 0;
  for (auto at = text.find(fragment); at != std::string::npos; at = text.find(fragment, at + 1)) ++n;
  return n;
}

nlohmann::json read_json(const fs::path& file) {
  const std::string text = read_file(file);
  EXPECT_FALSE(text.empty()) << file;
  return text.empty() ? nlohmann::json() : nlohmann::json::parse(text);
}

TEST(LogFaults, SigintAndSigtermStopTheRunCleanly) {
  std::mt19937 rng(13);
  for (const int sig : {SIGINT, SIGTERM}) {
    for (const bool real_time : {true, false}) {
      SCOPED_TRACE(std::string(sig == SIGINT ? "SIGINT" : "SIGTERM") + (real_time ? ", real time" : ", sim time"));
      TempDir dir;
      const fs::path out = dir.path() / "out";
      auto child = start_demo(out, real_time);
      wait_for_file(out / "log" / "plant.sensor.csv", 1);  // the run is running: its first rows are written
      // Sim time records about 50 MB a second: a shorter wait.
      const int most_ms = real_time ? 400 : 150;
      std::this_thread::sleep_for(milliseconds(std::uniform_int_distribution<int>(50, most_ms)(rng)));
      child->signal(sig);
      const std::optional<int> exit_code = child->wait(milliseconds(20000));
      const std::string output = read_file(out.string() + ".txt");
      ASSERT_TRUE(exit_code.has_value()) << "no exit within 20 s of the signal\n" << output;
      EXPECT_EQ(*exit_code, 128 + sig) << output;
      const std::string reason = std::string("stopped by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") + " at t = ";
      const nlohmann::json run = read_json(out / "run.json");
      const nlohmann::json summary = read_json(out / "summary.json");
      ASSERT_TRUE(run.is_object() && summary.is_object()) << output;
      EXPECT_EQ(run["stop_reason"].get<std::string>().rfind(reason, 0), 0u) << run["stop_reason"];
      EXPECT_EQ(summary["stop_reason"], run["stop_reason"]);
      EXPECT_EQ(run["success"], false);
      EXPECT_EQ(run["logs_incomplete"], false) << run["logs"].dump();
      EXPECT_GT(run["sim_time_s"].get<double>(), 0.0);
      // The nodes deactivated (mock_controller reports its calls there) and every log is whole.
      EXPECT_GT(run["reports"]["controller"]["calls"].get<int>(), 0) << run["reports"].dump();
      const std::vector<fs::path> files = topic_files(out / "log");
      EXPECT_GE(files.size(), 5u);
      for (const fs::path& file : files) {
        const std::string text = read_file(file);
        ASSERT_FALSE(text.empty()) << file;
        EXPECT_EQ(text.back(), '\n') << file;
        EXPECT_FALSE(read_topic_log(file).rows.empty()) << file;  // throws on a torn or misshaped row
      }
    }
  }
}

TEST(LogFaults, SigkillAtTwentySeededMomentsLeavesEveryLogReadableToItsLastFlush) {
  std::mt19937 rng(1313);
  double worst_gap_s = 0;  // run time at the kill (an upper bound) minus a topic's last row, worst
  for (int k = 0; k < 20; ++k) {
    SCOPED_TRACE("kill " + std::to_string(k));
    TempDir dir;
    const fs::path out = dir.path() / "out";
    auto child = start_demo(out, true);
    // The recorder is open when topics.csv is there; the run starts right after.
    const Clock::time_point opened = wait_for_file(out / "log" / "topics.csv");
    std::this_thread::sleep_for(milliseconds(std::uniform_int_distribution<int>(50, 600)(rng)));
    child->signal(SIGKILL);
    // The run started after topics.csv was written, so its clock read at most this at the kill.
    const double run_time_s = std::chrono::duration<double>(Clock::now() - opened + kPoll).count();
    ASSERT_TRUE(child->wait(milliseconds(5000)).has_value());
    // Rows up to the last flush, which came at most a flush period (and some scheduling) ago.
    const double covered_s = run_time_s - kFlushPeriodS - 0.3;
    for (const fs::path& file : topic_files(out / "log")) {
      const TopicLog log = read_topic_log(file);  // throws on a torn or misshaped row
      const double last_s = log.rows.empty() ? 0.0 : log.rows.back()[0] * 1e-9;
      EXPECT_GE(last_s, covered_s) << file << " after " << run_time_s << " s";
      EXPECT_LE(last_s, run_time_s) << file;
      if (!log.rows.empty()) worst_gap_s = std::max(worst_gap_s, run_time_s - last_s);
    }
    // osprey.log: whole lines only (its sink writes each line with one write(2)).
    const std::string text = read_file(out / "osprey.log");
    if (!text.empty()) {
      EXPECT_EQ(text.back(), '\n');
    }
  }
  RecordProperty("worst_gap_before_kill_s", std::to_string(worst_gap_s));
  std::cout << "rows end at most " << worst_gap_s << " s before the kill\n";
}

// `osprey scenario` stopped by a signal: no further run starts, the running ones get the signal
// once (each writes its summary.json), the tables cover the runs that started, exit 128 + N.
TEST(LogFaults, ASignalStopsAScenarioAndItsRunsCleanly) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    TempDir dir;
    // The mock demo without recording, long enough (about 10 s of wall time each) to be stopped.
    std::string graph = read_file(source_path("configs/graphs/demo_mock.yaml"));
    graph.replace(graph.find("record: all"), 11, "record: []");
    dir.write("demo.yaml", graph);
    dir.write("stop.yaml",
              "osprey_scenario: 1\nname: stop\nruns: 6\nseed: 1\nparallel: 2\n"
              "duration: 15000\nvariants:\n  - {name: demo, graph: demo.yaml}\n");
    const fs::path out = dir.path() / "out";
    ChildProcess parent({OSPREY_CLI, "scenario", (dir.path() / "stop.yaml").string(), "--out", out.string()}, {},
                        (dir.path() / "scenario.txt").string());
    // Both first runs handle signals: `osprey run` installs its handlers before it opens
    // osprey.log (and none has finished: about 10 s each).
    wait_for_file(out / "runs" / "demo" / "0" / "osprey.log");
    wait_for_file(out / "runs" / "demo" / "1" / "osprey.log");
    std::this_thread::sleep_for(milliseconds(100));
    parent.signal(sig);
    const std::optional<int> exit_code = parent.wait(milliseconds(30000));
    const std::string output = read_file(dir.path() / "scenario.txt");
    ASSERT_TRUE(exit_code.has_value()) << output;
    EXPECT_EQ(*exit_code, 128 + sig) << output;
    EXPECT_NE(output.find("the tables cover the 2 run(s) that started"), std::string::npos) << output;
    for (int i = 0; i < 6; ++i) EXPECT_EQ(fs::exists(out / "runs" / "demo" / std::to_string(i)), i < 2) << i;
    for (int i = 0; i < 2; ++i) {
      const nlohmann::json summary = read_json(out / "runs" / "demo" / std::to_string(i) / "summary.json");
      ASSERT_TRUE(summary.is_object()) << i;
      const std::string reason = std::string("stopped by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM");
      EXPECT_EQ(summary["stop_reason"].get<std::string>().rfind(reason, 0), 0u) << summary["stop_reason"];
    }
    const std::string table = read_file(out / "results.csv");
    EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3) << table;  // the header and two runs
  }
}

/// `sh -c SCRIPT` in a user and mount namespace of its own (root there, able to mount a tmpfs);
/// nullopt when this machine does not allow it.
std::optional<CommandResult> in_private_mount_namespace(const std::string& script) {
  const auto shell = [](const std::string& cmd) {
    CommandResult r;
    FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
    if (!pipe) return r;
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
  };
  const std::string unshare = "unshare --user --map-root-user --mount sh -c ";
  TempDir probe;
  if (shell(unshare + "'mount -t tmpfs -o size=64k osprey_probe " + probe.path().string() + "'").exit_code != 0)
    return std::nullopt;
  return shell(unshare + "'" + script + "'");
}

TEST(LogFaults, AFullDiskIsReportedOnceAndTheControlLoopRunsToItsEnd) {
  TempDir dir;
  const fs::path disk = dir.path() / "disk", copy = dir.path() / "copy";
  fs::create_directories(disk);
  // 5 s of demo_mock record about 300 KiB: a 64 KiB disk fills during the run.
  const std::optional<CommandResult> r = in_private_mount_namespace(
      "mount -t tmpfs -o size=64k osprey_full " + disk.string() + " && " + OSPREY_CLI + " run " +
      source_path("configs/graphs/demo_mock.yaml").string() + " --out " + (disk / "out").string() +
      " --duration 5; rc=$?; cp -r " + (disk / "out").string() + " " + copy.string() + "; exit $rc");
  if (!r) GTEST_SKIP() << "cannot mount a tmpfs here (unshare --user --map-root-user --mount refused)";
  EXPECT_EQ(r->exit_code, 3) << r->output;
  EXPECT_EQ(count(r->output, "No space left on device"), 1) << r->output;
  EXPECT_NE(r->output.find("run finished: duration reached (sim 5 s"), std::string::npos) << r->output;
  EXPECT_NE(r->output.find("logs INCOMPLETE"), std::string::npos) << r->output;
  // Whatever reached the disk is whole, and run.json, when it fit, says what was lost.
  for (const fs::path& file : topic_files(copy / "log")) {
    EXPECT_NO_THROW(read_topic_log(file)) << file;
  }
  if (fs::exists(copy / "run.json") && !read_file(copy / "run.json").empty()) {
    const nlohmann::json run = read_json(copy / "run.json");
    EXPECT_EQ(run["logs_incomplete"], true);
    EXPECT_GT(run["logs"]["rows_write_failed"].get<int>(), 0) << run["logs"].dump();
    for (const auto& n : run["nodes"]) {
      if (n["name"] == "controller") {
        EXPECT_EQ(n["steps"], 1250);  // 250 Hz for 5 s: every step
      }
    }
  }
}

TEST(LogFaults, AReadOnlyOutputFolderIsReportedOnceAndTheRunGoesOn) {
  TempDir dir;
  const fs::path folder = dir.path() / "ro";
  fs::create_directories(folder);
  const std::string run = std::string(OSPREY_CLI) + " run " + source_path("configs/graphs/demo_mock.yaml").string() +
                          " --out " + folder.string() + " --duration 1";
  std::optional<CommandResult> r;
  if (::geteuid() != 0) {
    fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
    r = run_cli(run.substr(std::string(OSPREY_CLI).size() + 1));
    fs::permissions(folder, fs::perms::owner_all);
  } else {
    // Root ignores permissions: a tmpfs mounted read-only instead.
    r = in_private_mount_namespace("mount -t tmpfs -o ro,size=64k osprey_ro " + folder.string() + " && " + run);
    if (!r) GTEST_SKIP() << "running as root, and cannot mount a read-only tmpfs here (unshare refused)";
  }
  const std::string error = ::geteuid() != 0 ? "Permission denied" : "Read-only file system";
  EXPECT_EQ(r->exit_code, 3) << r->output;
  EXPECT_EQ(count(r->output, error), 1) << r->output;
  EXPECT_NE(r->output.find("the output folder '" + folder.string() + "' cannot be written"), std::string::npos)
      << r->output;
  EXPECT_NE(r->output.find("run finished: duration reached (sim 1 s"), std::string::npos) << r->output;
}

}  // namespace
}  // namespace osprey::test
