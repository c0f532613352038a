// Records chosen outputs to one CSV file per topic in <out>/log/ (docs/recording.md; the flush
// policy and what a crash, a kill or a full disk can lose: docs/reliability.md).
//
// MCAP (RecorderOptions::mcap_file): the same rows as JSON messages in one MCAP file, one channel
// per topic, zstd- or lz4-compressed chunks (osprey/mcap/mcap.hpp, osprey/mcap/json_rows.hpp).
// The tap formats the same CSV row either way; the writer thread turns rows into JSON, fills and
// compresses the chunks, so a node's cost per message does not depend on the format.
//
// Format: <node>.<port>.csv, first line "stamp,<field>,..." with the field names from the
// message's field list (vectors flattened as name.0, name.1, ...), then one line per message: the
// stamp in integer nanoseconds and the values in shortest round-trip decimal. CSV because every
// tool reads it (pandas, gnuplot, spreadsheets) and it is diffable; the shortest round-trip
// formatting keeps it exact and deterministic. topics.csv lists topic, type and file.
//
// A topic whose messages change shape (a plan of another horizon) gets a file per shape:
// <topic>.csv for the first, <topic>.1.csv, <topic>.2.csv, ... for the next, each with its own
// header and listed in topics.csv; fewer values of the same fields get empty cells (read back as
// NaN), and a topic's header waits for its first message with values (src/core/recorded_topic.hpp).
//
// Threads: a publishing node formats its row into the topic's buffer in memory and returns; it
// never waits for the disk. A writer thread of the recorder appends whole lines to the files
// every flush period (or sooner when a topic's buffer fills), so a killed process leaves every
// file readable up to its last flush. Writes are checked: a file that cannot be written is
// reported once and dropped, the run goes on.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "osprey/mcap/mcap.hpp"
#include "osprey/port.hpp"

namespace osprey {

struct RecorderOptions {
  /// Wall time between two writes of the buffered rows to the files: a SIGKILL loses at most this
  /// much (plus the time a write takes).
  std::chrono::milliseconds flush_period{100};
  /// A topic whose buffer holds this many bytes wakes the writer before its period.
  std::size_t flush_bytes = std::size_t{1} << 20;
  /// A topic's buffer never grows past this: rows that do not fit are dropped and counted.
  std::size_t max_buffer_bytes = std::size_t{16} << 20;
  /// Wall time between two fdatasync of every file (survives a power loss); 0: only at close.
  std::chrono::milliseconds sync_period{2000};
  /// Write the CSV files (and topics.csv) in the log folder; false: MCAP only (the folder is not made).
  bool csv = true;
  /// Also (or, without csv, only) write this MCAP file; empty: none.
  std::filesystem::path mcap_file;
  mcap::Compression mcap_compression = mcap::Compression::zstd;
  /// An MCAP chunk is written when its records reach this many bytes (uncompressed) ...
  std::size_t mcap_chunk_bytes = std::size_t{1} << 20;
  /// ... or when its first message has waited this long (wall time): what a SIGKILL can lose.
  std::chrono::milliseconds mcap_chunk_period{1000};
  /// Called once per file that cannot be created, written, synced or closed ("cannot write
  /// 'PATH': No space left on device; ..."), from the writer thread or the caller of add/close.
  std::function<void(const std::string&)> on_write_error;
  /// Called once per new file of another shape ("topic 'a.b': ... rows of its shape go to a.b.1.csv").
  std::function<void(const std::string&)> on_notice;
};

/// What the files hold after close(), and what they lost.
struct RecorderStatus {
  std::uint64_t rows_written = 0;       ///< rows on disk
  std::uint64_t rows_write_failed = 0;  ///< rows lost to a file that could not be written
  std::uint64_t rows_buffer_full = 0;   ///< rows dropped because the writer fell behind
  std::vector<std::string> errors;      ///< one per failed file, in order
  std::uint64_t rows_lost() const { return rows_write_failed + rows_buffer_full; }
  bool complete() const { return rows_lost() == 0 && errors.empty(); }
};

class Recorder {
 public:
  /// Creates `log_dir`; when it cannot, reports it (on_write_error) and records nothing.
  explicit Recorder(std::filesystem::path log_dir, RecorderOptions options = {});
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Records `port` as topic `topic` (e.g. "plant.sensor"). Before the run starts.
  void add(OutputBase& port, const std::string& topic);
  /// Writes every row recorded so far, now, on the calling thread.
  void flush();
  /// Flushes, syncs and closes every file; no row is recorded after it. Idempotent (the
  /// destructor calls it).
  RecorderStatus close();
  /// The counts so far (final after close()).
  RecorderStatus status() const;
  const std::filesystem::path& directory() const { return dir_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path dir_;
};

/// A topic log read back: column names (first is "stamp") and rows of numbers (strings and empty
/// cells read as NaN).
struct TopicLog {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// Index of a column, or throws InputError naming the file.
  std::size_t column(const std::string& name) const;
  std::filesystem::path file;
};
/// Reads a topic's CSV; throws InputError naming the file and line when a row's cell count is not
/// the header's. A last line without its newline (a write the kernel cut when the process was
/// killed in it) is not a row: the log ends at its last complete line.
TopicLog read_topic_log(const std::filesystem::path& file);

}  // namespace osprey
