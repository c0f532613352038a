// MCAP files (https://mcap.dev, format 0): the recorder's `format: mcap` log and `osprey log`.
//
// Written by hand: Debian 12 packages no MCAP C++ library (no libmcap-dev; upstream's header-only
// library may not be vendored). The layout follows the MCAP specification: magic, Header, a data
// section of Schema and Channel records and Chunks (each followed by its MessageIndex records),
// DataEnd with the data section's CRC-32, a summary (Schema, Channel, Statistics, ChunkIndex
// records), SummaryOffset records, the Footer and the magic again. CRC-32 is zlib's; chunks are
// compressed with Debian's libzstd or liblz4 (frame format) or stored.
//
// Crash safety: every chunk is written whole (one checked append, LogFile), and the schemas and
// channels a chunk uses are written before it, so a file whose writer was killed ends after its
// last complete chunk and readers that scan it (Reader below, @mcap/core's stream reader) read
// every message up to there. Only the summary and footer are missing then.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/core/log_file.hpp"

namespace osprey::mcap {

enum class Compression { none, zstd, lz4 };
/// "", "zstd" or "lz4": the chunk record's compression string.
std::string_view compression_name(Compression c);
/// "none", "zstd" or "lz4" (as the graph's `record.compression` spells them); throws InputError
/// naming `field` otherwise.
Compression parse_compression(std::string_view text, const std::string& field);

struct WriterOptions {
  Compression compression = Compression::zstd;
  /// A chunk is compressed and written once its records reach this many bytes (uncompressed).
  std::size_t chunk_bytes = std::size_t{1} << 20;
  int zstd_level = 1;
  std::string profile;  ///< Header.profile ("" : no ROS profile)
  std::string library = "osprey";
};

/// Writes one MCAP file. Not thread-safe: one thread (the recorder's writer) calls it.
class Writer {
 public:
  Writer();
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Creates or truncates `path` and writes the magic and Header; false (with error()) when it cannot.
  bool open(const std::filesystem::path& path, WriterOptions options = {});
  /// A schema (id from 1); written before the next chunk, and in the summary.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A channel (id from 0) of `schema_id`; written before the next chunk, and in the summary.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Adds a Message record to the open chunk (sequence: the channel's count); writes the chunk
  /// when it is full. False once the file has failed.
  bool write_message(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time, std::string_view data);
  /// Compresses and writes the open chunk (with its message indexes) now, if it has messages.
  bool flush_chunk();
  /// fdatasync of what was written (survives a power loss); false (with error()) on failure.
  bool sync();
  /// Writes the last chunk, DataEnd, the summary, the summary offsets and the footer; closes the
  /// file. Idempotent.
  bool close();

  bool failed() const;
  const std::string& error() const;
  std::uint64_t messages() const;
  std::uint64_t chunks() const;
  /// Bytes on disk so far.
  std::uint64_t bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SchemaRecord {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};
struct ChannelRecord {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};
struct MessageRecord {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::string_view data;  ///< valid during the callback only
};

/// What `osprey log info` shows of a file.
struct FileInfo {
  std::string profile, library;
  std::map<std::uint16_t, SchemaRecord> schemas;
  std::map<std::uint16_t, ChannelRecord> channels;
  std::map<std::uint16_t, std::uint64_t> message_counts;  ///< per channel
  std::uint64_t message_count = 0;
  std::uint64_t start = 0, end = 0;  ///< log times of the first and last message [ns]
  std::uint64_t chunk_count = 0;
  std::vector<std::string> compressions;  ///< the chunks' (distinct, in order); "" is "none"
  bool from_summary = false;              ///< false: the summary was missing or damaged, the file was scanned
  bool truncated = false;                 ///< the scan ended at an incomplete record (a killed writer)
  std::string scan_reason;                ///< why the file was scanned
};

/// Reads an MCAP file. The whole file is read into memory (at most kMaxFileBytes).
class Reader {
 public:
  static constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{4} << 30;

  /// Reads `path`. Throws InputError naming it when it is missing, a directory, a FIFO or another
  /// special file, too large, or not an MCAP file (no magic or no Header).
  explicit Reader(const std::filesystem::path& path);

  /// Topics, counts and times from the summary; scans the file when the summary is missing or
  /// damaged (FileInfo::from_summary, scan_reason). Throws InputError on a damaged data section.
  FileInfo info() const;
  /// Every message in file order, with its channel (a linear scan that decompresses chunks). A file
  /// cut short is read up to its last complete record. Returns what the scan saw.
  FileInfo scan(const std::function<void(const ChannelRecord&, const MessageRecord&)>& on_message) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::string data_;
};

}  // namespace osprey::mcap
