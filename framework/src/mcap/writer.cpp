// MCAP writer (osprey/mcap/mcap.hpp). Hand-written: no MCAP C++ library is packaged in Debian.
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <limits>

#include "osprey/mcap/mcap.hpp"
#include "osprey/value.hpp"
#include "records.hpp"

namespace osprey::mcap {
using namespace detail;

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::zstd: return "zstd";
    case Compression::lz4: return "lz4";
    case Compression::none: break;
  }
  return "";
}

Compression parse_compression(std::string_view text, const std::string& field) {
  if (text == "zstd") return Compression::zstd;
  if (text == "lz4") return Compression::lz4;
  if (text == "none") return Compression::none;
  throw InputError(field + " must be zstd, lz4 or none, not '" + std::string(text) + "'");
}

namespace {

std::uint32_t crc_update(std::uint32_t crc, std::string_view data) {
  while (!data.empty()) {  // zlib's length is a uInt
    const std::size_t n = std::min<std::size_t>(data.size(), std::numeric_limits<uInt>::max());
    crc = static_cast<std::uint32_t>(::crc32(crc, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(n)));
    data.remove_prefix(n);
  }
  return crc;
}

struct ChunkIndexEntry {
  std::uint64_t start = 0, end = 0, offset = 0, length = 0;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
  std::uint64_t message_index_length = 0, compressed_size = 0, uncompressed_size = 0;
};

}  // namespace

struct Writer::Impl {
  WriterOptions options;
  LogFile file;
  std::string error;
  bool opened = false, closed = false;
  std::uint64_t offset = 0;    // bytes appended
  std::uint32_t data_crc = 0;  // of every byte before DataEnd
  std::vector<SchemaRecord> schemas;
  std::vector<ChannelRecord> channels;
  std::size_t schemas_written = 0, channels_written = 0;
  std::vector<std::uint32_t> sequence;  // per channel
  std::vector<std::uint64_t> counts;    // per channel
  std::uint64_t message_count = 0, start = 0, end = 0;

  // The open chunk.
  std::string records;
  std::uint64_t chunk_start = 0, chunk_end = 0, chunk_messages = 0;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;  // per channel: (log time, offset)
  std::vector<ChunkIndexEntry> chunk_indexes;

  std::string out;  // scratch, kept
  ZSTD_CCtx* zstd = nullptr;

  ~Impl() {
    if (zstd) ZSTD_freeCCtx(zstd);
  }

  bool append(const std::string& bytes, bool data_section) {
    if (!file.append(bytes)) {
      if (error.empty()) error = file.error();
      return false;
    }
    if (data_section) data_crc = crc_update(data_crc, bytes);
    offset += bytes.size();
    return true;
  }

  /// Schema and channel records not yet in the file.
  void pending_definitions(std::string& to) {
    for (; schemas_written < schemas.size(); ++schemas_written) schema_record(to, schemas[schemas_written]);
    for (; channels_written < channels.size(); ++channels_written) channel_record(to, channels[channels_written]);
  }
  static void schema_record(std::string& to, const SchemaRecord& s) {
    const std::size_t r = begin_record(to, kSchema);
    put<std::uint16_t>(to, s.id);
    put_string(to, s.name);
    put_string(to, s.encoding);
    put_string(to, s.data);
    finish_record(to, r);
  }
  static void channel_record(std::string& to, const ChannelRecord& c) {
    const std::size_t r = begin_record(to, kChannel);
    put<std::uint16_t>(to, c.id);
    put<std::uint16_t>(to, c.schema_id);
    put_string(to, c.topic);
    put_string(to, c.message_encoding);
    const std::size_t m = begin_prefix(to);
    for (const auto& [k, v] : c.metadata) {
      put_string(to, k);
      put_string(to, v);
    }
    finish_prefix(to, m);
    finish_record(to, r);
  }

  /// Appends `source` compressed to `to` (stored as is without compression); false on failure.
  bool compress(std::string_view source, std::string& to) {
    const std::size_t at = to.size();
    switch (options.compression) {
      case Compression::none: to.append(source); return true;
      case Compression::zstd: {
        if (!zstd) zstd = ZSTD_createCCtx();
        to.resize(at + ZSTD_compressBound(source.size()));
        const std::size_t n =
            ZSTD_compressCCtx(zstd, to.data() + at, to.size() - at, source.data(), source.size(), options.zstd_level);
        if (ZSTD_isError(n)) {
          error = "cannot compress a chunk with zstd: " + std::string(ZSTD_getErrorName(n));
          return false;
        }
        to.resize(at + n);
        return true;
      }
      case Compression::lz4: {
        LZ4F_preferences_t prefs{};
        prefs.frameInfo.contentSize = source.size();
        to.resize(at + LZ4F_compressFrameBound(source.size(), &prefs));
        const std::size_t n = LZ4F_compressFrame(to.data() + at, to.size() - at, source.data(), source.size(), &prefs);
        if (LZ4F_isError(n)) {
          error = "cannot compress a chunk with lz4: " + std::string(LZ4F_getErrorName(n));
          return false;
        }
        to.resize(at + n);
        return true;
      }
    }
    return false;
  }

  bool flush_chunk() {
    if (!opened || closed || !error.empty()) return false;
    if (chunk_messages == 0) return true;
    out.clear();
    pending_definitions(out);
    ChunkIndexEntry entry;
    entry.start = chunk_start;
    entry.end = chunk_end;
    entry.offset = offset + out.size();
    entry.uncompressed_size = records.size();
    const std::size_t r = begin_record(out, kChunk);
    put<std::uint64_t>(out, chunk_start);
    put<std::uint64_t>(out, chunk_end);
    put<std::uint64_t>(out, records.size());
    put<std::uint32_t>(out, crc_update(0, records));
    put_string(out, compression_name(options.compression));
    const std::size_t body_length = out.size();
    put<std::uint64_t>(out, 0);
    if (!compress(records, out)) return false;  // straight into the record: no copy
    entry.compressed_size = out.size() - body_length - 8;
    for (std::size_t i = 0; i < 8; ++i)
      out[body_length + i] = static_cast<char>((entry.compressed_size >> (8 * i)) & 0xff);
    finish_record(out, r);
    entry.length = offset + out.size() - entry.offset;
    const std::uint64_t indexes_at = offset + out.size();
    for (std::size_t c = 0; c < index.size(); ++c) {
      if (index[c].empty()) continue;
      entry.message_index_offsets.emplace_back(static_cast<std::uint16_t>(c), offset + out.size());
      const std::size_t m = begin_record(out, kMessageIndex);
      put<std::uint16_t>(out, static_cast<std::uint16_t>(c));
      const std::size_t a = begin_prefix(out);
      for (const auto& [time, at] : index[c]) {
        put<std::uint64_t>(out, time);
        put<std::uint64_t>(out, at);
      }
      finish_prefix(out, a);
      finish_record(out, m);
      index[c].clear();
    }
    entry.message_index_length = offset + out.size() - indexes_at;
    if (!append(out, true)) return false;
    chunk_indexes.push_back(std::move(entry));
    records.clear();
    chunk_messages = 0;
    return true;
  }

  bool finish() {
    if (!flush_chunk() && !error.empty()) return false;
    out.clear();
    pending_definitions(out);
    if (!out.empty() && !append(out, true)) return false;
    out.clear();
    {
      const std::size_t r = begin_record(out, kDataEnd);
      put<std::uint32_t>(out, data_crc);
      finish_record(out, r);
    }
    const std::uint64_t summary_start = offset + out.size();
    struct Group {
      std::uint8_t opcode;
      std::uint64_t start, length;
    };
    std::vector<Group> groups;
    const auto group = [&](std::uint8_t opcode, std::size_t from) {
      if (out.size() > from) groups.push_back({opcode, offset + from, out.size() - from});
    };
    std::size_t from = out.size();
    for (const SchemaRecord& s : schemas) schema_record(out, s);
    group(kSchema, from);
    from = out.size();
    for (const ChannelRecord& c : channels) channel_record(out, c);
    group(kChannel, from);
    from = out.size();
    {
      const std::size_t r = begin_record(out, kStatistics);
      put<std::uint64_t>(out, message_count);
      put<std::uint16_t>(out, static_cast<std::uint16_t>(schemas.size()));
      put<std::uint32_t>(out, static_cast<std::uint32_t>(channels.size()));
      put<std::uint32_t>(out, 0);  // attachments
      put<std::uint32_t>(out, 0);  // metadata
      put<std::uint32_t>(out, static_cast<std::uint32_t>(chunk_indexes.size()));
      put<std::uint64_t>(out, start);
      put<std::uint64_t>(out, end);
      const std::size_t m = begin_prefix(out);
      for (std::size_t c = 0; c < counts.size(); ++c) {
        put<std::uint16_t>(out, static_cast<std::uint16_t>(c));
        put<std::uint64_t>(out, counts[c]);
      }
      finish_prefix(out, m);
      finish_record(out, r);
    }
    group(kStatistics, from);
    from = out.size();
    for (const ChunkIndexEntry& e : chunk_indexes) {
      const std::size_t r = begin_record(out, kChunkIndex);
      put<std::uint64_t>(out, e.start);
      put<std::uint64_t>(out, e.end);
      put<std::uint64_t>(out, e.offset);
      put<std::uint64_t>(out, e.length);
      const std::size_t m = begin_prefix(out);
      for (const auto& [channel, at] : e.message_index_offsets) {
        put<std::uint16_t>(out, channel);
        put<std::uint64_t>(out, at);
      }
      finish_prefix(out, m);
      put<std::uint64_t>(out, e.message_index_length);
      put_string(out, compression_name(options.compression));
      put<std::uint64_t>(out, e.compressed_size);
      put<std::uint64_t>(out, e.uncompressed_size);
      finish_record(out, r);
    }
    group(kChunkIndex, from);
    const std::uint64_t summary_offset_start = offset + out.size();
    for (const Group& g : groups) {
      const std::size_t r = begin_record(out, kSummaryOffset);
      put<std::uint8_t>(out, g.opcode);
      put<std::uint64_t>(out, g.start);
      put<std::uint64_t>(out, g.length);
      finish_record(out, r);
    }
    out += static_cast<char>(kFooter);
    put<std::uint64_t>(out, 8 + 8 + 4);  // the length is part of what the summary CRC covers
    put<std::uint64_t>(out, summary_start);
    put<std::uint64_t>(out, summary_offset_start);
    const std::size_t summary_from = static_cast<std::size_t>(summary_start - offset);
    put<std::uint32_t>(out, crc_update(0, std::string_view(out).substr(summary_from)));
    out.append(kMagic, sizeof kMagic);
    return append(out, false);
  }
};

Writer::Writer() : impl_(std::make_unique<Impl>()) {}
Writer::~Writer() { close(); }

bool Writer::open(const std::filesystem::path& path, WriterOptions options) {
  Impl& m = *impl_;
  m.options = std::move(options);
  if (!m.file.open(path)) {
    m.error = m.file.error();
    return false;
  }
  m.opened = true;
  std::string head(kMagic, sizeof kMagic);
  const std::size_t r = begin_record(head, kHeader);
  put_string(head, m.options.profile);
  put_string(head, m.options.library);
  finish_record(head, r);
  return m.append(head, true);
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  Impl& m = *impl_;
  const auto id = static_cast<std::uint16_t>(m.schemas.size() + 1);
  m.schemas.push_back({id, name, encoding, data});
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  Impl& m = *impl_;
  const auto id = static_cast<std::uint16_t>(m.channels.size());
  m.channels.push_back({id, schema_id, topic, message_encoding, metadata});
  m.sequence.push_back(0);
  m.counts.push_back(0);
  m.index.emplace_back();
  return id;
}

bool Writer::write_message(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time,
                           std::string_view data) {
  Impl& m = *impl_;
  if (!m.opened || m.closed || !m.error.empty() || channel >= m.channels.size()) return false;
  if (m.chunk_messages == 0) {
    m.chunk_start = m.chunk_end = log_time;
  } else {
    m.chunk_start = std::min(m.chunk_start, log_time);
    m.chunk_end = std::max(m.chunk_end, log_time);
  }
  m.index[channel].emplace_back(log_time, m.records.size());
  const std::size_t r = begin_record(m.records, kMessage);
  put<std::uint16_t>(m.records, channel);
  put<std::uint32_t>(m.records, m.sequence[channel]++);
  put<std::uint64_t>(m.records, log_time);
  put<std::uint64_t>(m.records, publish_time);
  m.records.append(data);
  finish_record(m.records, r);
  ++m.chunk_messages;
  ++m.counts[channel];
  if (m.message_count == 0) {
    m.start = m.end = log_time;
  } else {
    m.start = std::min(m.start, log_time);
    m.end = std::max(m.end, log_time);
  }
  ++m.message_count;
  if (m.records.size() >= m.options.chunk_bytes) return m.flush_chunk();
  return true;
}

bool Writer::flush_chunk() { return impl_->flush_chunk(); }

bool Writer::sync() {
  Impl& m = *impl_;
  if (!m.opened || m.closed || !m.error.empty()) return m.error.empty();
  if (!m.file.sync()) m.error = m.file.error();
  return m.error.empty();
}

bool Writer::close() {
  Impl& m = *impl_;
  if (!m.opened || m.closed) return m.error.empty();
  const bool ok = m.error.empty() && m.finish();
  m.closed = true;
  if (!m.file.close() && m.error.empty()) m.error = m.file.error();
  return ok && m.error.empty();
}

bool Writer::failed() const { return !impl_->error.empty(); }
const std::string& Writer::error() const { return impl_->error; }
std::uint64_t Writer::messages() const { return impl_->message_count; }
std::uint64_t Writer::chunks() const { return impl_->chunk_indexes.size(); }
std::uint64_t Writer::bytes() const { return impl_->offset; }

}  // namespace osprey::mcap
