#include "mcap_recording.hpp"

#include <algorithm>

namespace osprey::recording {

McapRecording::McapRecording(const std::filesystem::path& file, const RecorderOptions& options) : options_(options) {
  mcap::WriterOptions wo;
  wo.compression = options.mcap_compression;
  wo.chunk_bytes = options.mcap_chunk_bytes;
  writer_.open(file, wo);
}

bool McapRecording::rows(const RecordedTopic& topic, std::size_t file, const std::string& header,
                         std::string_view lines) {
  if (writer_.failed()) return false;
  if (lines.empty()) return true;
  auto it = topics_.find(&topic);
  if (it == topics_.end()) {
    const std::string_view type = topic.type().name;
    auto schema = schemas_.find(type);
    if (schema == schemas_.end()) {
      const mcap::RowLayout sample(header, lines.substr(0, lines.find('\n')), mcap::field_kinds(type));
      schema =
          schemas_.emplace(std::string(type), writer_.add_schema(std::string(type), "jsonschema", sample.schema(type)))
              .first;
    }
    Topic t;
    t.channel = writer_.add_channel(schema->second, topic.name(), "json");
    it = topics_.emplace(&topic, std::move(t)).first;
  }
  Topic& t = it->second;
  if (t.layouts.size() <= file) t.layouts.resize(file + 1);
  if (!t.layouts[file])
    t.layouts[file] = std::make_unique<mcap::RowLayout>(header, lines.substr(0, lines.find('\n')),
                                                        mcap::field_kinds(topic.type().name));
  const mcap::RowLayout& layout = *t.layouts[file];
  std::size_t begin = 0;
  while (begin < lines.size()) {
    std::size_t end = lines.find('\n', begin);
    if (end == std::string_view::npos) end = lines.size();
    json_.clear();
    std::int64_t stamp = 0;
    if (layout.append_json(lines.substr(begin, end - begin), json_, stamp)) {
      const auto time = static_cast<std::uint64_t>(std::max<std::int64_t>(stamp, 0));
      if (!chunk_open_) {
        chunk_open_ = true;
        chunk_since_ = std::chrono::steady_clock::now();
      }
      if (!writer_.write_message(t.channel, time, time, json_)) return false;
      if (writer_.chunks() != chunks_) {  // the message filled the chunk and it was written
        chunks_ = writer_.chunks();
        chunk_open_ = false;
      }
    }
    begin = end + 1;
  }
  return true;
}

void McapRecording::tick(std::chrono::steady_clock::time_point now) {
  if (chunk_open_ && now - chunk_since_ >= options_.mcap_chunk_period) {
    writer_.flush_chunk();
    chunks_ = writer_.chunks();
    chunk_open_ = false;
  }
}

bool McapRecording::close() { return writer_.close(); }

}  // namespace osprey::recording
