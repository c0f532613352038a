#include "run_context.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>

#include "osprey/check.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/text.hpp"

namespace osprey::run {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

spdlog::level::level_enum spdlog_level(LogLevel level) {
  return static_cast<spdlog::level::level_enum>(static_cast<int>(level));
}

}  // namespace

spdlog::level::level_enum to_spdlog(const std::string& level) {
  if (level == "trace") return spdlog::level::trace;
  if (level == "debug") return spdlog::level::debug;
  if (level == "warn") return spdlog::level::warn;
  if (level == "error") return spdlog::level::err;
  if (level == "off") return spdlog::level::off;
  return spdlog::level::info;
}

void open_log_sinks(Shared& shared, const RunOptions& options) {
  if (options.log_to_stderr) {
    auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    sink->set_pattern("[%^%l%$] [%n] %v");
    shared.sinks.push_back(sink);
  }
  std::string failure;
  if (!options.output_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.output_dir, ec);
    if (ec) {
      failure = "cannot create it: " + ec.message();
    } else {
      try {
        // A write error is a log problem (reported once); the error handler runs on the logging
        // thread and only queues the line.
        auto file_sink = std::make_shared<LineFileSink>(options.output_dir / "osprey.log",
                                                        [&shared](const std::string& m) { shared.log_problem(m); });
        file_sink->set_pattern("[%l] [%n] %v");
        shared.sinks.push_back(file_sink);
      } catch (const spdlog::spdlog_ex& e) {
        failure = e.what();
      }
    }
  }
  shared.log_logger = shared.make_logger("logs");
  // A sink that fails while a problem is reported: recorded (log_problem logs only the first).
  shared.log_logger->set_error_handler([&shared](const std::string& m) { shared.log_problem(m); });
  if (!failure.empty()) {
    shared.output_failed = true;
    shared.log_problem("the output folder '" + options.output_dir.string() + "' cannot be written (" + failure +
                       "); the run goes on without osprey.log, the recorded log, run.json and summary.json");
  }
}

void Shared::log_problem(const std::string& message) {
  bool print = false;
  {
    std::lock_guard lock(problems_mutex_);
    // Bounded: a disk that stays full fails every write of the text log.
    if (problems_.size() >= 100 || std::find(problems_.begin(), problems_.end(), message) != problems_.end()) return;
    print = problems_.empty();
    problems_.push_back(message);
  }
  if (print && log_logger) log_logger->error("{}", message);
}

std::vector<std::string> Shared::log_problems() const {
  std::lock_guard lock(problems_mutex_);
  return problems_;
}

void Shared::request_stop(bool success, std::string reason) {
  std::lock_guard lock(mutex);
  if (stop.load()) return;  // the first reason wins
  stop_success = success;
  stop_reason = std::move(reason);
  stop.store(true);
}

void SpdLogger::log(LogLevel level, std::string_view message) {
  const auto l = spdlog_level(level);
  if (!logger_->should_log(l)) return;
  // Every line carries the executor's clock, never only the wall clock.
  logger_->log(l, "t={:.3f} {}", to_seconds(shared_.now()), message);
}

bool SpdLogger::enabled(LogLevel level) const { return logger_->should_log(spdlog_level(level)); }

// Specs from the graph were validated at load; specs a plugin builds itself (a problem file's
// model) are validated here. Validation is idempotent.
RawPluginObject Factory::create_raw(const Value& spec, std::string_view interface_name,
                                    std::uint32_t interface_version) {
  std::lock_guard lock(mutex_);
  return create_validated_plugin(loader_, spec, interface_name, interface_version, validated_);
}

ContextImpl::ContextImpl(std::string name, Shared& shared, spdlog::level::level_enum level, double rate_hz,
                         const std::vector<ReportSpec>* reports)
    : name_(std::move(name)),
      shared_(shared),
      factory_(*shared.loader),
      level_(level),
      rate_hz_(rate_hz),
      reports_(reports) {
  auto logger = shared.make_logger(name_);
  logger->set_level(level);
  // osprey.log on a full disk: reported once, and the node goes on (spdlog calls this instead of
  // throwing).
  logger->set_error_handler([&shared](const std::string& m) { shared.log_problem(m); });
  logger_ = std::make_unique<SpdLogger>(std::move(logger), shared);
  seed_ = splitmix64(shared.seed ^ fnv1a(name_));
}

std::unique_ptr<Context> ContextImpl::child(std::string_view child) {
  return std::make_unique<ContextImpl>(name_ + "." + std::string(child), shared_, level_, rate_hz_);
}

void ContextImpl::request_stop(bool success, std::string_view reason) {
  shared_.request_stop(success, name_ + ": " + std::string(reason));
}

void ContextImpl::report(std::string_view key, Value value) {
  const auto declared = [&] {
    std::vector<std::string> names;
    for (const ReportSpec& r : *reports_) names.push_back(r.name);
    return names;
  };
  OSPREY_DEMAND(
      !reports_ || std::any_of(reports_->begin(), reports_->end(), [&](const ReportSpec& r) { return r.name == key; }),
      "node '" + name_ + "' reports '" + std::string(key) +
          "', which its plugin's descriptor does not declare; it declares " + text::quoted_list(declared()));
  std::lock_guard lock(shared_.mutex);
  Value* mine = shared_.reports.find(name_);
  if (!mine) mine = &shared_.reports.set(name_, Value::make_map());
  mine->set(key, std::move(value));
}

}  // namespace osprey::run
