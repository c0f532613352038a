// The host side of a run's Context: the state every context of one run shares (clock, seed, log
// sinks, stop request, reports), the spdlog-backed Logger and the nested-plugin factory. Private
// to the framework (runtime, executors, DDS deploy wiring).
#pragma once

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "osprey/context.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/descriptor.hpp"
#include "osprey/logger.hpp"
#include "osprey/value.hpp"
#include "text_log.hpp"

namespace osprey {

class PluginLoader;

namespace run {

using SteadyClock = std::chrono::steady_clock;

/// "trace" .. "off"; anything else is info (levels were validated before).
spdlog::level::level_enum to_spdlog(const std::string& level);

/// Everything the contexts of one run share.
struct Shared {
  bool real_time = false;
  std::atomic<Time> sim_now{0};
  SteadyClock::time_point start = SteadyClock::now();
  std::uint64_t seed = 0;
  std::string output_dir;
  std::vector<spdlog::sink_ptr> sinks;
  PluginLoader* loader = nullptr;

  std::mutex mutex;  // guards the fields below
  std::atomic<bool> stop{false};
  bool stop_success = true;
  std::string stop_reason;
  Value reports = Value::make_map();

  /// The output folder could not be written (reported): nothing is recorded.
  bool output_failed = false;
  /// Reports the run's log problems ("logs" logger, on the run's sinks).
  std::shared_ptr<spdlog::logger> log_logger;
  /// The thread that writes every logger's lines to `sinks` (declared after them: destroyed
  /// first, it writes what is still queued while the sinks are there).
  TextLog text_log;
  /// A logger of this run named `name`: on `sinks`, queueing to `text_log` (never waits).
  std::shared_ptr<spdlog::logger> make_logger(std::string name) { return text_log.make_logger(std::move(name), sinks); }

  /// A log that lost data (a file that cannot be written, rows not recorded): kept for run.json;
  /// the first one is logged when it happens. Repeats are dropped.
  void log_problem(const std::string& message);
  std::vector<std::string> log_problems() const;

  Time now() const {
    if (!real_time) return sim_now.load(std::memory_order_relaxed);
    return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now() - start).count();
  }
  void request_stop(bool success, std::string reason);

 private:
  mutable std::mutex problems_mutex_;
  std::vector<std::string> problems_;
};

/// The run's log sinks: stderr (options.log_to_stderr) and OUTPUT_DIR/osprey.log (which creates
/// the output directory), and `log_logger`. An output folder that cannot be created or written is
/// a log problem (`output_failed`), not an error: the run goes on without its files.
void open_log_sinks(Shared& shared, const RunOptions& options);

class SpdLogger final : public Logger {
 public:
  SpdLogger(std::shared_ptr<spdlog::logger> logger, const Shared& shared)
      : logger_(std::move(logger)), shared_(shared) {}
  void log(LogLevel level, std::string_view message) override;
  bool enabled(LogLevel level) const override;

 private:
  std::shared_ptr<spdlog::logger> logger_;
  const Shared& shared_;
};

class Factory final : public PluginFactory {
 public:
  explicit Factory(PluginLoader& loader) : loader_(loader) {}

 protected:
  RawPluginObject create_raw(const Value& spec, std::string_view interface_name,
                             std::uint32_t interface_version) override;

 private:
  PluginLoader& loader_;
  std::mutex mutex_;
  std::list<Value> validated_;  // params handed to plugins; stable addresses
};

class ContextImpl final : public Context {
 public:
  /// `reports`: the report keys the node's descriptor declares (nullptr: a nested plugin's
  /// context, whose reports are not checked).
  ContextImpl(std::string name, Shared& shared, spdlog::level::level_enum level, double rate_hz,
              const std::vector<ReportSpec>* reports = nullptr);
  const std::string& name() const override { return name_; }
  Logger& logger() override { return *logger_; }
  Time now() const override { return shared_.now(); }
  std::uint64_t seed() const override { return seed_; }
  bool real_time() const override { return shared_.real_time; }
  double rate_hz() const override { return rate_hz_; }
  const std::string& output_dir() const override { return shared_.output_dir; }
  PluginFactory& plugins() override { return factory_; }
  std::unique_ptr<Context> child(std::string_view child) override;
  void request_stop(bool success, std::string_view reason) override;
  /// An undeclared key is a broken invariant (the plugin's descriptor lists every key it reports).
  void report(std::string_view key, Value value) override;

 private:
  std::string name_;
  Shared& shared_;
  Factory factory_;
  spdlog::level::level_enum level_;
  double rate_hz_;
  const std::vector<ReportSpec>* reports_;
  std::unique_ptr<SpdLogger> logger_;
  std::uint64_t seed_ = 0;
};

}  // namespace run
}  // namespace osprey
