// The run's text log (osprey.log and stderr) off the control path. Every logger of a run is an
// spdlog async logger on one thread pool of the run: a node's log call formats the line and
// queues it (never waiting: when the queue is full the oldest line is dropped and counted), and
// the pool's one thread writes it to the sinks. osprey.log's sink writes each line whole with
// one write(2) through LogFile (so the file never ends in a torn line) and syncs it at most every
// 2 s; its first write error is reported once and the run goes on.
#pragma once

#include <spdlog/async_logger.h>
#include <spdlog/sinks/base_sink.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "osprey/core/log_file.hpp"

namespace osprey::run {

/// osprey.log: whole lines, written as they come (on the logging thread), synced every
/// `sync_period`, fsync'd and closed with the sink.
class LineFileSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  using ErrorHandler = std::function<void(const std::string&)>;
  /// Throws spdlog::spdlog_ex when the file cannot be created.
  LineFileSink(const std::filesystem::path& path, ErrorHandler on_error,
               std::chrono::milliseconds sync_period = std::chrono::seconds(2));
  ~LineFileSink() override;

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override;

 private:
  void report_failure();

  LogFile file_;
  ErrorHandler on_error_;
  std::chrono::milliseconds sync_period_;
  std::chrono::steady_clock::time_point last_sync_ = std::chrono::steady_clock::now();
  bool unsynced_ = false;
  bool reported_ = false;
};

/// The thread that writes a run's log lines, and the loggers that queue to it.
class TextLog {
 public:
  /// Lines the queue holds before the oldest are dropped.
  static constexpr std::size_t kQueueLines = 8192;

  TextLog();
  ~TextLog();
  TextLog(const TextLog&) = delete;
  TextLog& operator=(const TextLog&) = delete;

  /// A logger named `name` on `sinks`, queueing to this log's thread.
  std::shared_ptr<spdlog::logger> make_logger(std::string name, const std::vector<spdlog::sink_ptr>& sinks);
  /// Waits (at most `timeout`) until every line queued before the call reached its sinks (and
  /// every flush queued before it ran); false on timeout.
  bool drain(std::chrono::milliseconds timeout = std::chrono::seconds(5));
  /// Lines dropped because the queue was full.
  std::uint64_t dropped() const;

 private:
  class Barrier;
  std::shared_ptr<spdlog::details::thread_pool> pool_;
  std::shared_ptr<Barrier> barrier_sink_;
  std::shared_ptr<spdlog::async_logger> barrier_;
};

}  // namespace osprey::run
