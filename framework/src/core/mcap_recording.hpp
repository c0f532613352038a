// The recorder's MCAP output (RecorderOptions::mcap_file): one file, one channel per topic (JSON
// messages, message encoding "json"), one schema per message type (JSON schema from the field
// list's CSV header, osprey/mcap/json_rows.hpp). Called by the recorder's writer thread only, under
// its lock: the publishing nodes never see it. Private to the framework.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "osprey/mcap/json_rows.hpp"
#include "osprey/mcap/mcap.hpp"
#include "recorded_topic.hpp"

namespace osprey::recording {

class McapRecording final : public RowSink {
 public:
  /// Opens the file; failed() (with error()) when it cannot.
  McapRecording(const std::filesystem::path& file, const RecorderOptions& options);

  bool rows(const RecordedTopic& topic, std::size_t file, const std::string& header, std::string_view lines) override;
  const std::string& error() const override { return writer_.error(); }
  bool failed() const { return writer_.failed(); }
  /// Writes the open chunk when its first message has waited the chunk period.
  void tick(std::chrono::steady_clock::time_point now);
  /// fdatasync of the chunks written so far.
  void sync() { writer_.sync(); }
  /// Writes the last chunk and the summary; false (with error()) on failure.
  bool close();

 private:
  struct Topic {
    std::uint16_t channel = 0;
    std::vector<std::unique_ptr<mcap::RowLayout>> layouts;  // per file of the topic
  };
  mcap::Writer writer_;
  const RecorderOptions& options_;
  std::map<std::string, std::uint16_t, std::less<>> schemas_;  // per message type
  std::map<const RecordedTopic*, Topic> topics_;
  std::string json_;
  bool chunk_open_ = false;
  std::uint64_t chunks_ = 0;
  std::chrono::steady_clock::time_point chunk_since_;
};

}  // namespace osprey::recording
