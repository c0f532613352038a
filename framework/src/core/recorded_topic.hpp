// One topic of the recorder (osprey/core/recorder.hpp): the tap on its port, which formats rows
// into a buffer on the publishing node's thread, and its files, which the recorder's writer
// thread appends to. Private to the framework.
//
// Shapes: a topic's rows go to the file whose header they match. The first shape's file is
// <topic>.csv; a message of another shape (a plan of another horizon) opens <topic>.<k>.csv,
// k = 1, 2, ... in the order the shapes first appear, so every file has one header and no row is
// lost (a shape seen before goes back to its file). Two exceptions keep one file where the fields
// are the same: a message of a new shape with fewer values of the current shape's fields (its
// header a prefix of the file's) gets empty cells, and while a
// topic has published only stamps (an empty vector before a node's inputs arrived) its header
// waits for the first message with values, and those rows get empty cells. All of it depends only
// on the messages, never on when the writer ran, so sim-time logs stay byte-identical.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "osprey/core/log_file.hpp"
#include "osprey/core/recorder.hpp"
#include "osprey/port.hpp"

namespace osprey::recording {

class RecordedTopic;

/// Where the writer also sends a topic's rows (the MCAP recording, mcap_recording.hpp).
class RowSink {
 public:
  virtual ~RowSink() = default;
  /// Whole lines of file `file` (header `header`, no newline) of `topic`; false (with error())
  /// when the rows could not be kept.
  virtual bool rows(const RecordedTopic& topic, std::size_t file, const std::string& header,
                    std::string_view lines) = 0;
  virtual const std::string& error() const = 0;
};

/// Rows for one of a topic's files.
struct Chunk {
  std::size_t file = 0;
  std::string lines;  // whole lines
  std::uint64_t rows = 0;
  Time last = 0;
};

class RecordedTopic final : public OutputTap {
 public:
  /// `wake` asks the writer to run before its period.
  /// `sink` (may be null) gets every row the writer writes; without options.csv it is the only output.
  RecordedTopic(std::string name, const MessageTypeInfo& type, const RecorderOptions& options,
                std::function<void()> wake, RowSink* sink = nullptr);

  /// The publishing node's thread: formats the row and buffers it; never touches a file.
  void on_message(const OutputBase& port, const std::shared_ptr<const void>& message) override;

  /// The writer (one thread at a time): opens <dir>/<name>.csv; false (with the error) when it cannot.
  bool open(const std::filesystem::path& dir, std::string& error);
  /// The writer: appends the buffered rows (with `final`, also rows whose header may still widen).
  /// A file that fails makes the topic fail; the error is returned once. `opened` is set when a
  /// new file of another shape was opened (topics.csv lists it).
  std::string write(bool final, bool& opened);
  /// The writer: fdatasync (`close`: fsync and close) every file; the first error, once.
  std::string sync(bool close);
  /// Rows are no longer recorded, nor counted.
  void stop();
  /// Marks the topic failed before it has a file (its folder could not be created).
  void fail();

  const std::string& name() const { return name_; }
  const MessageTypeInfo& type() const { return type_; }
  /// The file names, in order (the writer's side: what exists on disk).
  std::vector<std::string> files() const;
  /// Adds this topic's counts to `status`.
  void count(RecorderStatus& status) const;
  /// The writer's notices since the last call ("topic 'a.b': ... goes to a.b.1.csv").
  std::string take_notice();

 private:
  /// Decides the file of a row of `cells` cells that does not fit the current one.
  void place(const void* message, std::size_t cells, Time stamp);
  std::string file_name(std::size_t k) const;
  bool write_chunk(const Chunk& chunk, const std::vector<std::string>& headers, bool& opened);

  const std::string name_;
  const MessageTypeInfo& type_;
  const RecorderOptions& options_;
  const std::function<void()> wake_;
  RowSink* const sink_;

  mutable std::mutex mutex_;          // the fields below, between the tap and the writer
  std::vector<std::string> headers_;  // one per file, "stamp,..." without the newline
  std::size_t current_ = 0;           // the file the buffer is for
  std::size_t columns_ = 0;           // cells of headers_[current_]
  bool provisional_ = false;          // headers_[0] is "stamp" alone and may still widen
  std::vector<Chunk> sealed_;         // rows for other files, before the buffer's, in order
  std::size_t sealed_bytes_ = 0;
  Chunk buffer_;
  bool failed_ = false;  // rows are counted, not formatted
  bool stopped_ = false;
  std::uint64_t rows_failed_ = 0, rows_buffer_full_ = 0;
  std::string notice_;
  std::string row_, shape_;  // scratch

  // The writer's side.
  std::vector<LogFile> files_;
  std::vector<bool> header_written_;
  std::vector<Chunk> writing_;
  Chunk writing_buffer_;
  std::uint64_t rows_written_ = 0;
  Time last_written_ = -1;
  std::filesystem::path dir_;
};

}  // namespace osprey::recording
