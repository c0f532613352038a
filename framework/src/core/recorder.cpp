#include "osprey/core/recorder.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "osprey/core/log_file.hpp"
#include "osprey/format.hpp"

namespace osprey {
namespace fs = std::filesystem;

namespace {

/// Cells of one CSV line; a quoted cell may hold commas ("" inside quotes toggles twice).
std::size_t count_cells(std::string_view line) {
  std::size_t cells = 1;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      ++cells;
  }
  return cells;
}

/// `lines` (whole lines) with every line padded by empty cells to `columns`.
std::string pad_lines(const std::string& lines, std::size_t columns) {
  std::string out;
  out.reserve(lines.size() + lines.size() / 4);
  std::size_t begin = 0;
  while (begin < lines.size()) {
    const std::size_t end = lines.find('\n', begin);
    const std::string_view line(lines.data() + begin, end - begin);
    out.append(line);
    out.append(columns - std::min(columns, count_cells(line)), ',');
    out += '\n';
    begin = end + 1;
  }
  return out;
}

std::string seconds_text(Time t) { return format_significant(to_seconds(t), 6) + " s"; }

/// One recorded topic: the tap on its port (the publishing node's thread) and its file (the
/// writer). The mutex guards the fields between the two; the writer holds it only to swap buffers.
struct Topic final : OutputTap {
  std::string name;
  const MessageTypeInfo* type = nullptr;
  const RecorderOptions* options = nullptr;
  std::function<void()> wake;

  std::mutex mutex;
  std::string header;  // "stamp,..." without its newline; empty until the first message
  std::size_t columns = 0;
  bool header_written = false;  // handed to the writer: the header is final
  bool failed = false;          // the file cannot be written: rows are counted, not formatted
  bool closed = false;          // the recorder closed: rows are neither recorded nor counted
  std::string buffer;           // whole lines the writer has not taken yet
  std::uint64_t buffer_rows = 0;
  Time buffer_last = 0;
  std::uint64_t rows_failed = 0, rows_buffer_full = 0, rows_shape_changed = 0;
  std::string shape_problem;  // the first shape change, reported by the writer
  std::string row, shape;     // scratch

  // The writer's side (Recorder::Impl::writer_mutex).
  LogFile file;
  std::string writing;
  std::uint64_t rows_written = 0;
  Time last_written = -1;

  void on_message(const OutputBase&, const std::shared_ptr<const void>& message) override {
    std::unique_lock lock(mutex);
    if (failed) {
      if (!closed) ++rows_failed;
      return;
    }
    const Time stamp = type->stamp(message.get());
    row.clear();
    append_number(row, static_cast<std::int64_t>(stamp));
    type->csv_row(message.get(), row);
    const std::size_t cells = count_cells(row);
    if (header.empty()) {
      header = "stamp";
      type->csv_header(message.get(), header);
      columns = count_cells(header);
    }
    if (cells != columns && !fits(message.get(), cells, stamp)) {
      ++rows_shape_changed;
      return;
    }
    row.append(columns - cells, ',');  // a narrower row of the same fields: empty cells (NaN)
    row += '\n';
    if (buffer.size() + row.size() > options->max_buffer_bytes) {
      ++rows_buffer_full;
      return;
    }
    buffer += row;
    ++buffer_rows;
    buffer_last = stamp;
    const bool full = buffer.size() >= options->flush_bytes;
    lock.unlock();
    if (full) wake();
  }

  /// Whether a row of `cells` cells fits the header, widening it while it is not final: rows of
  /// a message whose header is a prefix of the other's are the same fields, some of them absent
  /// (a vector still empty before its first input, say).
  bool fits(const void* message, std::size_t cells, Time stamp) {
    shape = "stamp";
    type->csv_header(message, shape);
    if (cells > columns && !header_written && shape.starts_with(header + ',')) {
      header = shape;
      columns = cells;
      buffer = pad_lines(buffer, columns);
      return true;
    }
    if (cells < columns && header.starts_with(shape + ',')) return true;
    if (shape_problem.empty())
      shape_problem = "topic '" + name + "': a message at t = " + seconds_text(stamp) + " has " +
                      std::to_string(cells) + " columns, the log's header " + std::to_string(columns) +
                      "; such messages are not recorded (counted in run.json)";
    return false;
  }
};

}  // namespace

struct Recorder::Impl {
  RecorderOptions options;
  mutable std::mutex writer_mutex;  // the files; the topic list
  std::vector<std::unique_ptr<Topic>> topics;
  std::vector<std::string> errors;
  bool dir_failed = false;
  bool index_failed = false;
  bool closed = false;

  std::mutex wake_mutex;
  std::condition_variable wake_cv;
  bool stopping = false;
  std::atomic<bool> wake_requested{false};
  std::thread writer;

  void error(std::string message) {
    if (options.on_write_error) options.on_write_error(message);
    errors.push_back(std::move(message));
  }
  void writer_loop();
  void write_all(bool sync);
  void write_topic(Topic& t);
  void write_index(const fs::path& dir);
};

void Recorder::Impl::writer_loop() {
  auto last_sync = std::chrono::steady_clock::now();
  std::unique_lock lock(wake_mutex);
  while (!stopping) {
    wake_cv.wait_for(lock, options.flush_period, [&] { return stopping || wake_requested.load(); });
    if (stopping) break;
    wake_requested = false;
    lock.unlock();
    const auto now = std::chrono::steady_clock::now();
    const bool sync = options.sync_period.count() > 0 && now - last_sync >= options.sync_period;
    if (sync) last_sync = now;
    write_all(sync);
    lock.lock();
  }
}

void Recorder::Impl::write_all(bool sync) {
  std::lock_guard lock(writer_mutex);
  if (closed) return;
  for (auto& t : topics) {
    write_topic(*t);
    if (sync && !t->file.failed() && !t->file.sync()) error(t->file.error());
  }
}

void Recorder::Impl::write_topic(Topic& t) {
  std::string header, shape_problem;
  std::uint64_t rows = 0;
  Time last = 0;
  {
    std::lock_guard lock(t.mutex);
    if (t.failed) return;
    t.buffer.swap(t.writing);  // `writing` was empty: the topic keeps the capacity of both
    rows = std::exchange(t.buffer_rows, 0);
    last = t.buffer_last;
    if (!t.writing.empty() && !t.header_written) {
      header = t.header + '\n';
      t.header_written = true;
    }
    shape_problem.swap(t.shape_problem);
  }
  if (!shape_problem.empty() && options.on_dropped_rows) options.on_dropped_rows(shape_problem);
  if (t.writing.empty()) return;
  const bool ok = (header.empty() || t.file.append(header)) && t.file.append(t.writing);
  t.writing.clear();
  if (ok) {
    t.rows_written += rows;
    t.last_written = last;
    return;
  }
  {
    std::lock_guard lock(t.mutex);
    t.failed = true;
    t.rows_failed += rows + std::exchange(t.buffer_rows, 0);
    t.buffer.clear();
  }
  error(t.file.error() +
        (t.last_written < 0 ? std::string("; the file keeps no rows")
                            : "; the file keeps its rows up to t = " + seconds_text(t.last_written)) +
        ", later ones are lost");
}

void Recorder::Impl::write_index(const fs::path& dir) {
  if (dir_failed || index_failed) return;
  std::string text = "topic,type,file\n";
  for (const auto& t : topics) text += t->name + ',' + std::string(t->type->name) + ',' + t->name + ".csv\n";
  if (std::string e = write_whole_file(dir / "topics.csv", text); !e.empty()) {
    index_failed = true;
    error(std::move(e));
  }
}

Recorder::Recorder(fs::path log_dir, RecorderOptions options)
    : impl_(std::make_unique<Impl>()), dir_(std::move(log_dir)) {
  Impl& m = *impl_;
  m.options = std::move(options);
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) {
    m.dir_failed = true;
    m.error("cannot create the log folder '" + dir_.string() + "': " + ec.message() + "; no topic is recorded");
  }
  m.writer = std::thread([&m] { m.writer_loop(); });
}

Recorder::~Recorder() { close(); }

void Recorder::add(OutputBase& port, const std::string& topic) {
  Impl& m = *impl_;
  auto t = std::make_unique<Topic>();
  t->name = topic;
  t->type = &port.type();
  t->options = &m.options;
  t->wake = [&m] {
    if (!m.wake_requested.exchange(true)) m.wake_cv.notify_one();
  };
  {
    std::lock_guard lock(m.writer_mutex);
    if (m.closed) return;
    if (m.dir_failed) {
      t->failed = true;
    } else if (!t->file.open(dir_ / (topic + ".csv"))) {
      t->failed = true;
      m.error(t->file.error());
    }
    m.topics.push_back(std::move(t));
    // Rewritten on every add so the index is complete however the run ends.
    m.write_index(dir_);
  }
  port.add_tap(*m.topics.back());
}

void Recorder::flush() { impl_->write_all(false); }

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
  m.write_all(false);
  {
    std::lock_guard lock(m.writer_mutex);
    if (!m.closed) {
      m.closed = true;
      for (auto& t : m.topics) {
        std::lock_guard topic_lock(t->mutex);
        t->failed = t->closed = true;
        const bool had_failed = t->file.failed();
        if (!t->file.close() && !had_failed) m.error(t->file.error());
      }
    }
  }
  return status();
}

RecorderStatus Recorder::status() const {
  const Impl& m = *impl_;
  std::lock_guard lock(m.writer_mutex);
  RecorderStatus s;
  for (const auto& t : m.topics) {
    std::lock_guard topic_lock(t->mutex);
    s.rows_written += t->rows_written;
    s.rows_write_failed += t->rows_failed;
    s.rows_buffer_full += t->rows_buffer_full;
    s.rows_shape_changed += t->rows_shape_changed;
  }
  s.errors = m.errors;
  return s;
}

}  // namespace osprey
