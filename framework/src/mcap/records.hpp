// MCAP record encoding: little-endian integers, u32-prefixed strings, the record frame (opcode u8,
// content length u64). Private to src/mcap/ (osprey/mcap/mcap.hpp says why it is hand-written).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace osprey::mcap::detail {

inline constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i)
    bytes[i] = static_cast<char>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xff);
  out.append(bytes, sizeof(T));
}
inline void put_string(std::string& out, std::string_view s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out.append(s);
}
/// Starts a record; finish_record fills in its length.
inline std::size_t begin_record(std::string& out, std::uint8_t opcode) {
  out += static_cast<char>(opcode);
  const std::size_t at = out.size();
  put<std::uint64_t>(out, 0);
  return at;
}
inline void finish_record(std::string& out, std::size_t at) {
  const std::uint64_t length = out.size() - at - 8;
  for (std::size_t i = 0; i < 8; ++i) out[at + i] = static_cast<char>((length >> (8 * i)) & 0xff);
}
/// Starts a u32 byte-length prefix (maps and arrays); finish_prefix fills it in.
inline std::size_t begin_prefix(std::string& out) {
  const std::size_t at = out.size();
  put<std::uint32_t>(out, 0);
  return at;
}
inline void finish_prefix(std::string& out, std::size_t at) {
  const std::uint64_t length = out.size() - at - 4;
  for (std::size_t i = 0; i < 4; ++i) out[at + i] = static_cast<char>((length >> (8 * i)) & 0xff);
}

/// Reads the fields of a record's content; any read past the end sets `bad` and returns zeros.
struct Cursor {
  std::string_view data;
  std::size_t at = 0;
  bool bad = false;

  bool has(std::size_t n) {
    if (bad || data.size() - at < n) {
      bad = true;
      return false;
    }
    return true;
  }
  template <class T>
  T get() {
    if (!has(sizeof(T))) return T{};
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(data[at + i])) << (8 * i);
    at += sizeof(T);
    return static_cast<T>(v);
  }
  std::string_view bytes(std::size_t n) {
    if (!has(n)) return {};
    const std::string_view s = data.substr(at, n);
    at += n;
    return s;
  }
  std::string_view string() { return bytes(get<std::uint32_t>()); }
  std::string_view rest() { return bytes(data.size() - at); }
};

}  // namespace osprey::mcap::detail
