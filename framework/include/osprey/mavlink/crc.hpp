// CRC-16/MCRF4XX, the MAVLink frame checksum (X.25 accumulate, initial value 0xFFFF, no final
// XOR; check value 0x6F91 for "123456789"). Written by hand from the MAVLink specification: Debian
// packages no MAVLink library, and this codec takes no code from other projects.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace osprey::mavlink {

inline constexpr std::uint16_t kCrcInit = 0xFFFF;

/// `crc` with one more byte accumulated.
constexpr std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                    (static_cast<std::uint16_t>(tmp) << 3) ^ (tmp >> 4));
}

namespace detail {
/// crc_accumulate(b, crc) == (crc >> 8) ^ kCrcTable[(b ^ crc) & 0xFF]: the byte step above with
/// crc = 0, tabulated: one table lookup per byte instead of the shifts.
inline constexpr auto kCrcTable = [] {
  std::array<std::uint16_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) table[i] = crc_accumulate(static_cast<std::uint8_t>(i), 0);
  return table;
}();
}  // namespace detail

/// `crc` with `size` bytes accumulated.
constexpr std::uint16_t crc_accumulate(const std::uint8_t* bytes, std::size_t size, std::uint16_t crc = kCrcInit) {
  for (std::size_t i = 0; i < size; ++i)
    crc = static_cast<std::uint16_t>((crc >> 8) ^ detail::kCrcTable[(bytes[i] ^ crc) & 0xFF]);
  return crc;
}

}  // namespace osprey::mavlink
