#include "text_log.hpp"

#include <spdlog/details/thread_pool.h>

namespace osprey::run {

LineFileSink::LineFileSink(const std::filesystem::path& path, ErrorHandler on_error,
                           std::chrono::milliseconds sync_period)
    : on_error_(std::move(on_error)), sync_period_(sync_period) {
  if (!file_.open(path)) throw spdlog::spdlog_ex(file_.error());
}

LineFileSink::~LineFileSink() {
  std::lock_guard lock(mutex_);
  if (!file_.close()) report_failure();
}

void LineFileSink::report_failure() {
  if (reported_ || !on_error_) return;
  reported_ = true;
  on_error_(file_.error() + "; osprey.log keeps the lines before it");
}

void LineFileSink::sink_it_(const spdlog::details::log_msg& msg) {
  if (file_.failed()) return;
  spdlog::memory_buf_t line;
  formatter_->format(msg, line);
  if (!file_.append(std::string_view(line.data(), line.size()))) {
    report_failure();
    return;
  }
  unsynced_ = true;
  if (std::chrono::steady_clock::now() - last_sync_ >= sync_period_) flush_();
}

void LineFileSink::flush_() {
  if (!unsynced_ || file_.failed()) return;
  if (!file_.sync()) report_failure();
  unsynced_ = false;
  last_sync_ = std::chrono::steady_clock::now();
}

/// Counts the flushes that reached it: a flush queued behind every earlier line.
class TextLog::Barrier final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::uint64_t requested() {
    std::lock_guard lock(state_);
    return ++requested_;
  }
  bool wait(std::uint64_t ticket, std::chrono::milliseconds timeout) {
    std::unique_lock lock(state_);
    return done_cv_.wait_for(lock, timeout, [&] { return done_ >= ticket; });
  }

 protected:
  void sink_it_(const spdlog::details::log_msg&) override {}
  void flush_() override {
    {
      std::lock_guard lock(state_);
      ++done_;
    }
    done_cv_.notify_all();
  }

 private:
  std::mutex state_;
  std::condition_variable done_cv_;
  std::uint64_t requested_ = 0, done_ = 0;
};

TextLog::TextLog()
    : pool_(std::make_shared<spdlog::details::thread_pool>(kQueueLines, 1)),
      barrier_sink_(std::make_shared<Barrier>()),
      // overrun_oldest: drain must not wait for room in a full queue (a stuck sink), only for
      // as long as it was told.
      barrier_(std::make_shared<spdlog::async_logger>("drain", barrier_sink_, pool_,
                                                      spdlog::async_overflow_policy::overrun_oldest)) {}

// The pool's destructor writes what is still queued, then joins its thread.
TextLog::~TextLog() = default;

std::shared_ptr<spdlog::logger> TextLog::make_logger(std::string name, const std::vector<spdlog::sink_ptr>& sinks) {
  // overrun_oldest: a full queue never makes the caller (a node's step) wait.
  return std::make_shared<spdlog::async_logger>(std::move(name), sinks.begin(), sinks.end(), pool_,
                                                spdlog::async_overflow_policy::overrun_oldest);
}

bool TextLog::drain(std::chrono::milliseconds timeout) {
  const std::uint64_t ticket = barrier_sink_->requested();
  // Every sink flushes after the lines queued before this (one thread, first in first out); the
  // barrier's flush comes last.
  barrier_->flush();
  return barrier_sink_->wait(ticket, timeout);
}

std::uint64_t TextLog::dropped() const { return pool_->overrun_counter(); }

}  // namespace osprey::run
