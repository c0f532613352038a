#include "recorded_topic.hpp"

#include <algorithm>

#include "osprey/format.hpp"

namespace osprey::recording {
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

}  // namespace

RecordedTopic::RecordedTopic(std::string name, const MessageTypeInfo& type, const RecorderOptions& options,
                             std::function<void()> wake, RowSink* sink)
    : name_(std::move(name)), type_(type), options_(options), wake_(std::move(wake)), sink_(sink) {}

void RecordedTopic::on_message(const OutputBase&, const std::shared_ptr<const void>& message) {
  std::unique_lock lock(mutex_);
  if (failed_) {
    if (!stopped_) ++rows_failed_;
    return;
  }
  const Time stamp = type_.stamp(message.get());
  row_.clear();
  append_number(row_, static_cast<std::int64_t>(stamp));
  type_.csv_row(message.get(), row_);
  const std::size_t cells = count_cells(row_);
  if (headers_.empty()) {
    headers_.emplace_back("stamp");
    type_.csv_header(message.get(), headers_[0]);
    columns_ = cells;
    provisional_ = cells == 1;
  } else if (cells != columns_) {
    place(message.get(), cells, stamp);
  }
  row_.append(columns_ - std::min(columns_, cells), ',');  // fewer values of the same fields
  row_ += '\n';
  if (sealed_bytes_ + buffer_.lines.size() + row_.size() > options_.max_buffer_bytes) {
    ++rows_buffer_full_;
    return;
  }
  buffer_.lines += row_;
  ++buffer_.rows;
  buffer_.last = stamp;
  const bool full = buffer_.lines.size() >= options_.flush_bytes;
  if (full) provisional_ = false;  // a count of bytes, not a moment: still deterministic
  lock.unlock();
  if (full) wake_();
}

void RecordedTopic::place(const void* message, std::size_t cells, Time stamp) {
  shape_ = "stamp";
  type_.csv_header(message, shape_);
  if (provisional_) {  // only stamps so far: this message's fields are the header
    headers_[0] = shape_;
    columns_ = cells;
    provisional_ = false;
    buffer_.lines = pad_lines(buffer_.lines, columns_);
    return;
  }
  auto it = std::find(headers_.begin(), headers_.end(), shape_);
  if (it == headers_.end() && cells < columns_ && headers_[current_].starts_with(shape_ + ',')) return;
  if (it == headers_.end()) {
    headers_.push_back(shape_);
    it = headers_.end() - 1;
    notice_ += "topic '" + name_ + "': a message at t = " + seconds_text(stamp) + " has " + std::to_string(cells) +
               " columns, not " + std::to_string(columns_) + ": rows of its shape go to " +
               file_name(headers_.size() - 1) + "\n";
  }
  // A shape change is rare (a new horizon): the allocations here are not on every step.
  if (!buffer_.lines.empty()) {
    sealed_bytes_ += buffer_.lines.size();
    sealed_.push_back(std::move(buffer_));
    buffer_ = Chunk{};
  }
  current_ = static_cast<std::size_t>(it - headers_.begin());
  buffer_.file = current_;
  columns_ = cells;
}

std::string RecordedTopic::file_name(std::size_t k) const {
  return k == 0 ? name_ + ".csv" : name_ + "." + std::to_string(k) + ".csv";
}

bool RecordedTopic::open(const std::filesystem::path& dir, std::string& error) {
  dir_ = dir;
  if (!options_.csv) return true;
  files_.emplace_back();
  header_written_.push_back(false);
  if (files_[0].open(dir / file_name(0))) return true;
  error = files_[0].error();
  std::lock_guard lock(mutex_);
  failed_ = true;
  return false;
}

void RecordedTopic::fail() {
  std::lock_guard lock(mutex_);
  failed_ = true;
}

std::string RecordedTopic::write(bool final, bool& opened) {
  std::vector<std::string> headers;
  {
    std::lock_guard lock(mutex_);
    if (failed_) return {};
    sealed_.swap(writing_);
    sealed_bytes_ = 0;
    if (!provisional_ || final) {
      std::swap(buffer_.lines, writing_buffer_.lines);  // `writing_buffer_` was empty: both keep their capacity
      writing_buffer_.file = buffer_.file;
      writing_buffer_.rows = std::exchange(buffer_.rows, 0);
      writing_buffer_.last = buffer_.last;
    }
    if (!writing_.empty() || !writing_buffer_.lines.empty()) headers = headers_;
  }
  bool ok = true;
  std::uint64_t unwritten = 0;  // rows of the chunk that failed and of those after it
  for (const Chunk& c : writing_) {
    ok = ok && write_chunk(c, headers, opened);
    if (!ok) unwritten += c.rows;
  }
  if (!writing_buffer_.lines.empty()) {
    ok = ok && write_chunk(writing_buffer_, headers, opened);
    if (!ok) unwritten += writing_buffer_.rows;
  }
  writing_.clear();
  writing_buffer_.lines.clear();
  if (ok) return {};
  std::string error;
  for (const LogFile& f : files_)
    if (f.failed()) error = f.error();
  if (error.empty() && sink_) error = sink_->error();
  std::lock_guard lock(mutex_);
  failed_ = true;
  rows_failed_ += unwritten + buffer_.rows;
  for (const Chunk& c : sealed_) rows_failed_ += c.rows;
  sealed_.clear();
  buffer_.lines.clear();
  buffer_.rows = 0;
  return error +
         (last_written_ < 0 ? std::string("; the topic keeps no rows")
                            : "; the topic keeps its rows up to t = " + seconds_text(last_written_)) +
         ", later ones are lost";
}

bool RecordedTopic::write_chunk(const Chunk& chunk, const std::vector<std::string>& headers, bool& opened) {
  if (!options_.csv) {
    if (!sink_->rows(*this, chunk.file, headers[chunk.file], chunk.lines)) return false;
    rows_written_ += chunk.rows;
    last_written_ = std::max(last_written_, chunk.last);
    return true;
  }
  while (files_.size() <= chunk.file) {
    files_.emplace_back();
    header_written_.push_back(false);
    opened = true;
    if (!files_.back().open(dir_ / file_name(files_.size() - 1))) return false;
  }
  LogFile& f = files_[chunk.file];
  if (!header_written_[chunk.file]) {
    if (!f.append(headers[chunk.file] + '\n')) return false;
    header_written_[chunk.file] = true;
  }
  if (!f.append(chunk.lines)) return false;
  if (sink_)
    sink_->rows(*this, chunk.file, headers[chunk.file], chunk.lines);  // its failure is the recorder's to report
  rows_written_ += chunk.rows;
  last_written_ = std::max(last_written_, chunk.last);
  return true;
}

std::string RecordedTopic::sync(bool close) {
  std::string error;
  for (LogFile& f : files_) {
    const bool had_failed = f.failed();
    const bool ok = close ? f.close() : had_failed || f.sync();
    if (!ok && !had_failed && error.empty()) error = f.error();
  }
  if (!error.empty()) fail();
  return error;
}

void RecordedTopic::stop() {
  std::lock_guard lock(mutex_);
  failed_ = stopped_ = true;
}

std::vector<std::string> RecordedTopic::files() const {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < std::max<std::size_t>(files_.size(), 1); ++k) names.push_back(file_name(k));
  return names;
}

void RecordedTopic::count(RecorderStatus& status) const {
  std::lock_guard lock(mutex_);
  status.rows_written += rows_written_;
  status.rows_write_failed += rows_failed_;
  status.rows_buffer_full += rows_buffer_full_;
}

std::string RecordedTopic::take_notice() {
  std::lock_guard lock(mutex_);
  return std::exchange(notice_, {});
}

}  // namespace osprey::recording
