// Records chosen outputs to one CSV file per topic in <out>/log/, flushed at least every 100 ms.
//
// Format (docs/recording.md): <node>.<port>.csv, first line "stamp,<field>,..." with the field
// names from the message's field list (vectors flattened as name.0, name.1, ...), then one line per
// message: the stamp in integer nanoseconds and the values in shortest round-trip decimal. CSV
// because every tool reads it (pandas, gnuplot, spreadsheets) and it is diffable; the shortest
// round-trip formatting keeps it exact and deterministic. topics.csv lists topic, type and file.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "osprey/port.hpp"

namespace osprey {

class Recorder : public OutputTap {
 public:
  explicit Recorder(std::filesystem::path log_dir);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Records `port` as topic `topic` (e.g. "plant.sensor"). Before the run starts.
  void add(OutputBase& port, const std::string& topic);
  void on_message(const OutputBase& port, const std::shared_ptr<const void>& message) override;
  void flush();
  const std::filesystem::path& directory() const { return dir_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path dir_;
};

/// A topic log read back: column names (first is "stamp") and rows of numbers (strings read as NaN).
struct TopicLog {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// Index of a column, or throws InputError naming the file.
  std::size_t column(const std::string& name) const;
  std::filesystem::path file;
};
TopicLog read_topic_log(const std::filesystem::path& file);

}  // namespace osprey
