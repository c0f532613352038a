#include "osprey/core/recorder.hpp"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "mcap_recording.hpp"
#include "osprey/core/log_file.hpp"
#include "recorded_topic.hpp"

namespace osprey {
namespace fs = std::filesystem;
using recording::RecordedTopic;
using recording::RowSink;

struct Recorder::Impl {
  RecorderOptions options;
  fs::path dir;
  mutable std::mutex writer_mutex;  // the files, the topic list, the fields below
  std::vector<std::unique_ptr<RecordedTopic>> topics;
  std::unique_ptr<recording::McapRecording> mcap;  // with options.mcap_file
  bool mcap_failed = false;
  std::vector<std::string> errors;
  bool dir_failed = false;
  bool index_failed = false;
  bool closed = false;

  std::mutex wake_mutex;
  std::condition_variable wake_cv;
  bool stopping = false;  // guarded by wake_mutex
  std::atomic<bool> wake_requested{false};
  std::thread writer;

  void error(std::string message) {
    if (options.on_write_error) options.on_write_error(message);
    errors.push_back(std::move(message));
  }
  void writer_loop();
  /// Under writer_mutex: every topic's rows to its files (`final`: all of them), then fdatasync.
  void write_all(bool final, bool sync);
  void write_index();
  void check_mcap();
};

void Recorder::Impl::writer_loop() {
  auto last_sync = std::chrono::steady_clock::now();
  std::unique_lock lock(wake_mutex);
  while (!stopping) {
    // A wake request that comes between the check and the wait is seen at the period's end.
    wake_cv.wait_for(lock, options.flush_period, [&] { return stopping || wake_requested.load(); });
    if (stopping) break;
    wake_requested = false;
    lock.unlock();
    const auto now = std::chrono::steady_clock::now();
    const bool sync = options.sync_period.count() > 0 && now - last_sync >= options.sync_period;
    if (sync) last_sync = now;
    {
      std::lock_guard files(writer_mutex);
      write_all(false, sync);
    }
    lock.lock();
  }
}

void Recorder::Impl::write_all(bool final, bool sync) {
  if (closed) return;
  bool opened = false;
  for (auto& t : topics) {
    if (std::string e = t->write(final, opened); !e.empty()) error(std::move(e));
    if (std::string notice = t->take_notice(); !notice.empty() && options.on_notice) {
      notice.pop_back();  // the newline
      options.on_notice(notice);
    }
    if (sync)
      if (std::string e = t->sync(false); !e.empty()) error(std::move(e));
  }
  if (opened) write_index();
  if (mcap && !mcap_failed) {
    mcap->tick(std::chrono::steady_clock::now());
    if (sync) mcap->sync();
    check_mcap();
  }
}

void Recorder::Impl::check_mcap() {
  if (mcap && mcap->failed() && !mcap_failed) {
    mcap_failed = true;
    error(mcap->error() + "; the MCAP file ends at its last complete chunk");
  }
}

void Recorder::Impl::write_index() {
  if (dir_failed || index_failed || !options.csv) return;
  std::string text = "topic,type,file\n";
  for (const auto& t : topics)
    for (const std::string& file : t->files())
      text += t->name() + ',' + std::string(t->type().name) + ',' + file + '\n';
  if (std::string e = write_whole_file(dir / "topics.csv", text); !e.empty()) {
    index_failed = true;
    error(std::move(e));
  }
}

Recorder::Recorder(fs::path log_dir, RecorderOptions options)
    : impl_(std::make_unique<Impl>()), dir_(std::move(log_dir)) {
  Impl& m = *impl_;
  m.options = std::move(options);
  m.dir = dir_;
  if (!m.options.mcap_file.empty()) {
    m.mcap = std::make_unique<recording::McapRecording>(m.options.mcap_file, m.options);
    if (m.mcap->failed()) {
      m.mcap_failed = true;
      m.error(m.mcap->error() + "; no topic is recorded to MCAP");
      if (!m.options.csv) m.dir_failed = true;
    }
  }
  std::error_code ec;
  if (m.options.csv) fs::create_directories(dir_, ec);
  if (ec) {
    m.dir_failed = true;
    m.error("cannot create the log folder '" + dir_.string() + "': " + ec.message() + "; no topic is recorded");
  }
  m.writer = std::thread([&m] { m.writer_loop(); });
}

Recorder::~Recorder() { close(); }

void Recorder::add(OutputBase& port, const std::string& topic) {
  Impl& m = *impl_;
  auto wake = [&m] {
    if (!m.wake_requested.exchange(true)) m.wake_cv.notify_one();
  };
  std::lock_guard lock(m.writer_mutex);
  if (m.closed) return;
  RowSink* sink = m.mcap && !m.mcap_failed ? m.mcap.get() : nullptr;
  m.topics.push_back(std::make_unique<RecordedTopic>(topic, port.type(), m.options, wake, sink));
  RecordedTopic& t = *m.topics.back();
  if (m.dir_failed) {
    t.fail();
  } else if (std::string e; !t.open(dir_, e)) {
    m.error(std::move(e));
  }
  m.write_index();  // on every add, so the index is complete however the run ends
  port.add_tap(t);
}

void Recorder::flush() {
  std::lock_guard lock(impl_->writer_mutex);
  impl_->write_all(false, false);
}

RecorderStatus Recorder::close() {
  Impl& m = *impl_;
  if (m.writer.joinable()) {
    {
      std::lock_guard lock(m.wake_mutex);
      m.stopping = true;
    }
    m.wake_cv.notify_all();
    m.writer.join();
  }
  {
    std::lock_guard lock(m.writer_mutex);
    if (!m.closed) {
      m.write_all(true, false);
      m.closed = true;
      for (auto& t : m.topics) {
        t->stop();
        if (std::string e = t->sync(true); !e.empty()) m.error(std::move(e));
      }
      if (m.mcap && !m.mcap_failed) {
        m.mcap->close();
        m.check_mcap();
      }
    }
  }
  return status();
}

RecorderStatus Recorder::status() const {
  const Impl& m = *impl_;
  std::lock_guard lock(m.writer_mutex);
  RecorderStatus s;
  for (const auto& t : m.topics) t->count(s);
  s.errors = m.errors;
  return s;
}

}  // namespace osprey
