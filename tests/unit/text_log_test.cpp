// The run's text log (framework/src/core/text_log.hpp): a log call never waits for its sinks (a
// sink that blocks costs dropped, counted lines, not a stalled caller), drain waits for what was
// queued, and osprey.log's sink writes whole lines and reports its first write error once.
#include <gtest/gtest.h>

#include <condition_variable>
#include <fstream>
#include <mutex>
#include <sstream>

#include "../../framework/src/core/text_log.hpp"
#include "../support/paths.hpp"

namespace osprey::run {
namespace {

/// A sink stuck in a write (a stderr pipe nobody reads, a disk that stalls) until released.
class StuckSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  void release() {
    {
      std::lock_guard lock(gate_);
      released_ = true;
    }
    cv_.notify_all();
  }
  std::size_t lines() const { return lines_.load(); }

 protected:
  void sink_it_(const spdlog::details::log_msg&) override {
    std::unique_lock lock(gate_);
    cv_.wait(lock, [&] { return released_; });
    ++lines_;
  }
  void flush_() override {}

 private:
  std::mutex gate_;
  std::condition_variable cv_;
  bool released_ = false;
  std::atomic<std::size_t> lines_{0};
};

TEST(TextLog, ALogCallNeverWaitsForAStuckSink) {
  TextLog log;
  auto sink = std::make_shared<StuckSink>();
  auto logger = log.make_logger("node", {sink});
  const std::size_t n = 3 * TextLog::kQueueLines;
  // With a blocking logger this loop would never end (the sink never returns before release).
  for (std::size_t i = 0; i < n; ++i) logger->info("line {}", i);
  EXPECT_GE(log.dropped(), n - TextLog::kQueueLines - 1);
  EXPECT_FALSE(log.drain(std::chrono::milliseconds(50)));  // still stuck: drain says so
  sink->release();
  EXPECT_TRUE(log.drain());
  EXPECT_EQ(sink->lines() + log.dropped(), n);
}

TEST(TextLog, DrainWaitsForEveryQueuedLine) {
  test::TempDir dir;
  std::vector<std::string> errors;
  {
    TextLog log;
    auto sink =
        std::make_shared<LineFileSink>(dir.path() / "osprey.log", [&](const std::string& e) { errors.push_back(e); });
    sink->set_pattern("%v");
    auto logger = log.make_logger("node", {sink});
    for (int i = 0; i < 1000; ++i) logger->info("line {}", i);
    ASSERT_TRUE(log.drain());
    std::ifstream in(dir.path() / "osprey.log");
    std::stringstream text;
    text << in.rdbuf();
    std::string expected;
    for (int i = 0; i < 1000; ++i) expected += "line " + std::to_string(i) + "\n";
    EXPECT_EQ(text.str(), expected);
    EXPECT_EQ(log.dropped(), 0u);
  }
  EXPECT_TRUE(errors.empty());
}

TEST(TextLog, AFullDiskIsReportedOnceAndTheCallerGoesOn) {
  std::vector<std::string> errors;
  {
    TextLog log;
    auto sink = std::make_shared<LineFileSink>("/dev/full", [&](const std::string& e) { errors.push_back(e); });
    auto logger = log.make_logger("node", {sink});
    for (int i = 0; i < 100; ++i) logger->warn("line {}", i);
    ASSERT_TRUE(log.drain());
  }
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("cannot write '/dev/full'"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("No space left on device"), std::string::npos) << errors[0];
}

TEST(TextLog, AnUncreatableFileIsAnError) {
  EXPECT_THROW(LineFileSink("/nonexistent-dir/osprey.log", nullptr), spdlog::spdlog_ex);
}

}  // namespace
}  // namespace osprey::run
