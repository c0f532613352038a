// MCAP reader (osprey/mcap/mcap.hpp): the summary for `osprey log info`, a linear scan for
// everything else and for files whose summary is missing (a killed writer). Hand-written: no MCAP
// C++ library is packaged in Debian.
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

#include "osprey/mcap/mcap.hpp"
#include "osprey/value.hpp"
#include "records.hpp"

namespace osprey::mcap {
using namespace detail;
namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;  // an uncompressed chunk we accept

std::uint32_t crc_of(std::string_view data) {
  std::uint32_t crc = 0;
  while (!data.empty()) {
    const std::size_t n = std::min<std::size_t>(data.size(), std::numeric_limits<uInt>::max());
    crc = static_cast<std::uint32_t>(::crc32(crc, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(n)));
    data.remove_prefix(n);
  }
  return crc;
}

struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

std::string kind_of(fs::file_type t) {
  switch (t) {
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::socket: return "a socket";
    case fs::file_type::block: return "a block device";
    case fs::file_type::character: return "a character device";
    default: return "not a regular file";
  }
}

SchemaRecord parse_schema(Cursor c) {
  SchemaRecord s;
  s.id = c.get<std::uint16_t>();
  s.name = c.string();
  s.encoding = c.string();
  s.data = c.string();
  if (c.bad) throw InputError("a Schema record is cut short");
  return s;
}

ChannelRecord parse_channel(Cursor c) {
  ChannelRecord ch;
  ch.id = c.get<std::uint16_t>();
  ch.schema_id = c.get<std::uint16_t>();
  ch.topic = c.string();
  ch.message_encoding = c.string();
  Cursor map{c.bytes(c.get<std::uint32_t>())};
  while (!c.bad && !map.bad && map.at < map.data.size()) {
    std::string k(map.string());
    ch.metadata[k] = std::string(map.string());
  }
  if (c.bad || map.bad) throw InputError("a Channel record is cut short");
  return ch;
}

std::string decompress(std::string_view compression, std::string_view body, std::uint64_t size) {
  if (size > kMaxChunkBytes)
    throw InputError("a chunk claims " + std::to_string(size) + " uncompressed bytes (at most 1 GiB is read)");
  if (compression.empty()) {
    if (body.size() != size) throw InputError("an uncompressed chunk's size is not its records' size");
    return std::string(body);
  }
  if (compression == "zstd") {
    // The frame says its size (osprey's writer and most others write it): checked before allocating.
    const unsigned long long framed = ZSTD_getFrameContentSize(body.data(), body.size());
    if (framed == ZSTD_CONTENTSIZE_ERROR) throw InputError("a zstd chunk is not a zstd frame");
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != size)
      throw InputError("a zstd chunk's frame holds " + std::to_string(framed) + " bytes, its record says " +
                       std::to_string(size));
  }
  std::string out(static_cast<std::size_t>(size), '\0');
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), body.data(), body.size());
    if (ZSTD_isError(n) || n != size)
      throw InputError(std::string("a zstd chunk does not decompress: ") +
                       (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "wrong size"));
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      throw InputError("cannot create an lz4 decompression context");
    std::size_t written = 0, read = 0;
    std::size_t status = 1;
    while (status != 0 && read < body.size()) {
      std::size_t dst = out.size() - written, src = body.size() - read;
      status = LZ4F_decompress(ctx, out.data() + written, &dst, body.data() + read, &src, nullptr);
      if (LZ4F_isError(status)) break;
      written += dst;
      read += src;
      if (dst == 0 && src == 0) break;
    }
    const bool bad = LZ4F_isError(status) || written != size;
    const std::string why = LZ4F_isError(status) ? LZ4F_getErrorName(status) : "wrong size";
    LZ4F_freeDecompressionContext(ctx);
    if (bad) throw InputError("an lz4 chunk does not decompress: " + why);
    return out;
  }
  throw InputError("a chunk has compression '" + std::string(compression) + "' (zstd, lz4 or none are read)");
}

void add_compression(FileInfo& info, std::string_view c) {
  if (std::find(info.compressions.begin(), info.compressions.end(), c) == info.compressions.end())
    info.compressions.emplace_back(c);
}

}  // namespace

Reader::Reader(const fs::path& path) : path_(path) {
  const std::string named = "'" + path.string() + "'";
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError("MCAP file " + named + " does not exist");
  if (fs::is_directory(status)) throw InputError(named + " is a directory, not an MCAP file");
  if (!fs::is_regular_file(status))
    throw InputError(named + " is " + kind_of(status.type()) + ", not an MCAP file (only regular files are read)");
  const FileDescriptor fd{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (fd.fd < 0) throw InputError("cannot read " + named + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd.fd, &st) != 0 || !S_ISREG(st.st_mode))
    throw InputError(named + " is not a regular file, not an MCAP file");
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxFileBytes)
    throw InputError(named + " is larger than 4 GiB, the most an MCAP file is read");
  data_.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < data_.size()) {
    const ssize_t n = ::read(fd.fd, data_.data() + got, data_.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError("cannot read " + named + ": " + std::strerror(errno));
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  data_.resize(got);
  if (data_.size() < sizeof kMagic || std::memcmp(data_.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(named + " is not an MCAP file (it does not begin with the MCAP magic 89 4D 43 41 50 30 0D 0A)");
  Cursor c{data_, sizeof kMagic};
  if (c.get<std::uint8_t>() != kHeader || c.bad)
    throw InputError(named + " is not an MCAP file (no Header record after the magic)");
  Cursor header{c.bytes(static_cast<std::size_t>(std::min<std::uint64_t>(c.get<std::uint64_t>(), data_.size())))};
  header.string();
  header.string();
  if (c.bad || header.bad) throw InputError(named + " is not an MCAP file (it is cut short in its Header record)");
}

FileInfo Reader::info() const {
  FileInfo info;
  const std::string_view all(data_);
  const std::size_t footer_size = 1 + 8 + 20;
  const auto scan_because = [&](std::string reason) {
    FileInfo scanned = scan(nullptr);
    scanned.scan_reason = std::move(reason);
    return scanned;
  };
  if (all.size() < 2 * sizeof kMagic + footer_size ||
      std::memcmp(all.data() + all.size() - sizeof kMagic, kMagic, sizeof kMagic) != 0)
    return scan_because("the file does not end with the MCAP magic (its writer did not finish)");
  const std::size_t footer_at = all.size() - sizeof kMagic - footer_size;
  Cursor f{all.substr(footer_at, footer_size)};
  if (f.get<std::uint8_t>() != kFooter || f.get<std::uint64_t>() != 20)
    return scan_because("no Footer record at the end");
  const std::uint64_t summary_start = f.get<std::uint64_t>();
  f.get<std::uint64_t>();  // summary offsets: the summary is read whole
  const std::uint32_t summary_crc = f.get<std::uint32_t>();
  if (summary_start == 0) return scan_because("the file has no summary");
  if (summary_start >= footer_at) return scan_because("the footer's summary offset is outside the file");
  if (summary_crc != 0 && crc_of(all.substr(summary_start, footer_at + 1 + 8 + 16 - summary_start)) != summary_crc)
    return scan_because("the summary's CRC does not match");
  Cursor s{all.substr(0, footer_at), static_cast<std::size_t>(summary_start)};
  bool statistics = false;
  try {
    while (s.at < s.data.size()) {
      const auto op = s.get<std::uint8_t>();
      const auto len = s.get<std::uint64_t>();
      Cursor r{s.bytes(static_cast<std::size_t>(std::min<std::uint64_t>(len, s.data.size())))};
      if (s.bad) return scan_because("a summary record is cut short");
      if (op == kSchema) {
        SchemaRecord sc = parse_schema(r);
        info.schemas[sc.id] = std::move(sc);
      } else if (op == kChannel) {
        ChannelRecord ch = parse_channel(r);
        info.channels[ch.id] = std::move(ch);
      } else if (op == kStatistics) {
        statistics = true;
        info.message_count = r.get<std::uint64_t>();
        r.get<std::uint16_t>();
        r.get<std::uint32_t>();
        r.get<std::uint32_t>();
        r.get<std::uint32_t>();
        info.chunk_count = r.get<std::uint32_t>();
        info.start = r.get<std::uint64_t>();
        info.end = r.get<std::uint64_t>();
        Cursor m{r.bytes(r.get<std::uint32_t>())};
        while (!m.bad && m.at < m.data.size()) {
          const auto channel = m.get<std::uint16_t>();
          info.message_counts[channel] = m.get<std::uint64_t>();
        }
        if (r.bad || m.bad) return scan_because("the Statistics record is cut short");
      } else if (op == kChunkIndex) {
        r.get<std::uint64_t>();
        r.get<std::uint64_t>();
        r.get<std::uint64_t>();
        r.get<std::uint64_t>();
        r.bytes(r.get<std::uint32_t>());
        r.get<std::uint64_t>();
        add_compression(info, r.string());
        if (r.bad) return scan_because("a ChunkIndex record is cut short");
      }
    }
  } catch (const InputError& e) {
    return scan_because(std::string("the summary is damaged: ") + e.what());
  }
  if (!statistics) return scan_because("the summary has no Statistics record");
  Cursor h{all, sizeof kMagic + 9};
  info.profile = h.string();
  info.library = h.string();
  info.from_summary = true;
  return info;
}

FileInfo Reader::scan(const std::function<void(const ChannelRecord&, const MessageRecord&)>& on_message) const {
  FileInfo info;
  const std::string_view all(data_);
  const std::string named = "'" + path_.string() + "'";
  const auto message = [&](Cursor r) {
    MessageRecord m;
    m.channel = r.get<std::uint16_t>();
    m.sequence = r.get<std::uint32_t>();
    m.log_time = r.get<std::uint64_t>();
    m.publish_time = r.get<std::uint64_t>();
    m.data = r.rest();
    if (r.bad) throw InputError(named + ": a Message record is cut short");
    const auto ch = info.channels.find(m.channel);
    if (ch == info.channels.end())
      throw InputError(named + ": a message on channel " + std::to_string(m.channel) +
                       " comes before its Channel record");
    if (info.message_count == 0) info.start = info.end = m.log_time;
    info.start = std::min(info.start, m.log_time);
    info.end = std::max(info.end, m.log_time);
    ++info.message_count;
    ++info.message_counts[m.channel];
    if (on_message) on_message(ch->second, m);
  };
  const auto definition = [&](std::uint8_t op, Cursor r) {
    if (op == kSchema) {
      SchemaRecord s = parse_schema(r);
      info.schemas[s.id] = std::move(s);
    } else if (op == kChannel) {
      ChannelRecord ch = parse_channel(r);
      info.channels[ch.id] = std::move(ch);
    }
  };
  Cursor c{all, sizeof kMagic};
  bool ended = false;
  while (c.at < all.size()) {
    const std::size_t at = c.at;
    if (all.size() - at < 9) {
      info.truncated = true;
      break;
    }
    const auto op = c.get<std::uint8_t>();
    const auto len = c.get<std::uint64_t>();
    if (len > all.size() - c.at) {
      info.truncated = true;
      break;
    }
    Cursor r{c.bytes(static_cast<std::size_t>(len))};
    try {
      if (op == kHeader) {
        info.profile = r.string();
        info.library = r.string();
      } else if (op == kSchema || op == kChannel) {
        definition(op, r);
      } else if (op == kMessage) {
        message(r);
      } else if (op == kChunk) {
        r.get<std::uint64_t>();
        r.get<std::uint64_t>();
        const auto size = r.get<std::uint64_t>();
        const auto crc = r.get<std::uint32_t>();
        const std::string_view compression = r.string();
        const std::string_view body = r.bytes(static_cast<std::size_t>(r.get<std::uint64_t>()));
        if (r.bad) throw InputError("a Chunk record is cut short");
        const std::string records = decompress(compression, body, size);
        if (crc != 0 && crc_of(records) != crc) throw InputError("a chunk's CRC does not match its records");
        ++info.chunk_count;
        add_compression(info, compression);
        Cursor in{records};
        while (in.at < records.size()) {
          const auto iop = in.get<std::uint8_t>();
          const auto ilen = in.get<std::uint64_t>();
          Cursor ir{in.bytes(static_cast<std::size_t>(std::min<std::uint64_t>(ilen, records.size())))};
          if (in.bad) throw InputError("a record inside a chunk is cut short");
          if (iop == kMessage)
            message(ir);
          else
            definition(iop, ir);
        }
      } else if (op == kDataEnd) {
        ended = true;
        break;  // the summary repeats what the data section said
      }
    } catch (const InputError& e) {
      const std::string what = e.what();
      throw InputError(what.starts_with(named) ? what : named + ": at byte " + std::to_string(at) + ": " + what);
    }
  }
  if (!ended) info.truncated = true;
  return info;
}

}  // namespace osprey::mcap
