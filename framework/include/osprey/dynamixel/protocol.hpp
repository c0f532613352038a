// Dynamixel Protocol 2.0 (framework/src/dynamixel/README.md): packets to bytes and bytes to checked
// packets, sans I/O. Written by hand from the protocol's published description (ROBOTIS e-Manual,
// "Protocol 2.0"): Debian packages no Dynamixel library and npm has none either, and no code of
// another project is used.
//
//   Instruction: FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAMS... | CRC_L CRC_H
//   Status:      FF FF FD 00 | ID | LEN_L LEN_H | 0x55 | ERR | PARAMS... | CRC_L CRC_H
//
// LEN counts the bytes after itself (INST, ERR, the stuffed params, the CRC). The CRC-16 (poly
// 0x8005, init 0, not reflected) covers every byte from the first FF to the last stuffed param.
// Byte stuffing: FF FF FD inside INST..PARAMS is sent as FF FF FD FD, so that the header's pattern
// never appears inside a packet; the receiver removes the extra FD after checking the CRC.
//
//   std::array<std::uint8_t, kMaxPacketSize> out;
//   const std::size_t n = encode_read(out, 1, xm430::kPresentPosition, 4);  // 0: does not fit
//
//   Parser parser;
//   std::span<const std::uint8_t> rest(bytes, n);
//   while (const Packet* p = parser.next(rest)) ...   // p->params are unstuffed
//
// Nothing here allocates; a Parser has fixed buffers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace osprey::dynamixel {

// Instructions (Protocol 2.0).
inline constexpr std::uint8_t kPing = 0x01;
inline constexpr std::uint8_t kRead = 0x02;
inline constexpr std::uint8_t kWrite = 0x03;
inline constexpr std::uint8_t kRegWrite = 0x04;
inline constexpr std::uint8_t kAction = 0x05;
inline constexpr std::uint8_t kFactoryReset = 0x06;
inline constexpr std::uint8_t kReboot = 0x08;
inline constexpr std::uint8_t kClear = 0x10;
inline constexpr std::uint8_t kStatus = 0x55;
inline constexpr std::uint8_t kSyncRead = 0x82;
inline constexpr std::uint8_t kSyncWrite = 0x83;
inline constexpr std::uint8_t kBulkRead = 0x92;
inline constexpr std::uint8_t kBulkWrite = 0x93;

/// Broadcast id: no status reply, except for PING, SYNC_READ and BULK_READ (one per servo).
inline constexpr std::uint8_t kBroadcastId = 0xFE;
/// The highest id a servo may have.
inline constexpr std::uint8_t kMaxServoId = 0xFC;

// The status packet's ERR byte.
inline constexpr std::uint8_t kErrorAlert = 0x80;  ///< a hardware error: read Hardware Error Status (70)
inline constexpr std::uint8_t kErrorMask = 0x7F;
inline constexpr std::uint8_t kErrorResultFail = 1;
inline constexpr std::uint8_t kErrorInstruction = 2;
inline constexpr std::uint8_t kErrorCrc = 3;
inline constexpr std::uint8_t kErrorDataRange = 4;
inline constexpr std::uint8_t kErrorDataLength = 5;
inline constexpr std::uint8_t kErrorDataLimit = 6;
inline constexpr std::uint8_t kErrorAccess = 7;

inline constexpr std::size_t kHeaderSize = 7;  ///< FF FF FD 00 ID LEN_L LEN_H
/// The longest LEN this codec sends or accepts (stuffed INST..PARAMS plus the CRC). A longer one
/// is a corrupt length (counted oversized), not a packet.
inline constexpr std::size_t kMaxLength = 512;
inline constexpr std::size_t kMaxPacketSize = kHeaderSize + kMaxLength;
/// Unstuffed parameters of one packet, at most.
inline constexpr std::size_t kMaxParams = kMaxLength - 4;

/// CRC-16 (poly 0x8005, init `crc`, not reflected, no final XOR), table driven.
std::uint16_t crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0);

/// "data range", "CRC", ... for the low 7 bits of an ERR byte; "none" for 0.
std::string error_name(std::uint8_t error);
/// The ERR byte in words: "data range error", "hardware alert", "hardware alert, data limit error".
std::string describe_error(std::uint8_t error);

/// An instruction packet with `params` (unstuffed) into `out`: the byte count, or 0 when it does not
/// fit (in `out`, or in kMaxLength).
std::size_t encode_instruction(std::span<std::uint8_t> out, std::uint8_t id, std::uint8_t instruction,
                               std::span<const std::uint8_t> params);
/// A status packet (instruction 0x55) with error byte `error` and `params`.
std::size_t encode_status(std::span<std::uint8_t> out, std::uint8_t id, std::uint8_t error,
                          std::span<const std::uint8_t> params);

std::size_t encode_ping(std::span<std::uint8_t> out, std::uint8_t id);
std::size_t encode_read(std::span<std::uint8_t> out, std::uint8_t id, std::uint16_t address, std::uint16_t length);
std::size_t encode_write(std::span<std::uint8_t> out, std::uint8_t id, std::uint16_t address,
                         std::span<const std::uint8_t> data);
std::size_t encode_reboot(std::span<std::uint8_t> out, std::uint8_t id);
/// SYNC_READ of `length` bytes at `address` from every id of `ids` (broadcast; each answers in order).
std::size_t encode_sync_read(std::span<std::uint8_t> out, std::uint16_t address, std::uint16_t length,
                             std::span<const std::uint8_t> ids);
/// SYNC_WRITE of `length` bytes at `address`: `data` holds ids.size() blocks of `length` bytes, one
/// per id, in order. 0 when data.size() != ids.size() * length.
std::size_t encode_sync_write(std::span<std::uint8_t> out, std::uint16_t address, std::uint16_t length,
                              std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data);

/// Little-endian fields of params.
inline std::uint16_t get_u16(std::span<const std::uint8_t> p, std::size_t at) {
  return static_cast<std::uint16_t>(p[at] | (p[at + 1] << 8));
}
inline std::uint32_t get_u32(std::span<const std::uint8_t> p, std::size_t at) {
  return static_cast<std::uint32_t>(p[at]) | (static_cast<std::uint32_t>(p[at + 1]) << 8) |
         (static_cast<std::uint32_t>(p[at + 2]) << 16) | (static_cast<std::uint32_t>(p[at + 3]) << 24);
}
inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

/// A checked packet. `params` (unstuffed; for a status packet, after the ERR byte) point into the
/// parser and stay valid until its next call.
struct Packet {
  std::uint8_t id = 0;
  std::uint8_t instruction = 0;  ///< kStatus for a status packet
  std::uint8_t error = 0;        ///< status packets: the ERR byte; 0 otherwise
  std::span<const std::uint8_t> params;

  bool is_status() const { return instruction == kStatus; }
};

/// What the parser refused, by kind. A refused candidate is counted once, under its first failure.
struct ParserStats {
  std::uint64_t packets = 0;        ///< packets delivered
  std::uint64_t garbage_bytes = 0;  ///< bytes outside any packet or candidate
  std::uint64_t bad_crc = 0;        ///< complete packets whose CRC is wrong
  std::uint64_t truncated = 0;      ///< packets cut short: a header starts inside, or the input ended
  std::uint64_t oversized = 0;      ///< LEN beyond kMaxLength, or too short for its instruction
  std::uint64_t bad_header = 0;     ///< a status from id > 0xFC, a status without its ERR byte
  std::uint64_t wrong_kind = 0;     ///< a status packet where instructions are expected, or the reverse
  std::uint64_t bad_stuffing = 0;   ///< FF FF FD inside a packet without its stuffed FD

  std::uint64_t refused() const { return bad_crc + truncated + oversized + bad_header + wrong_kind + bad_stuffing; }
};

/// Which packets a parser delivers: a driver wants status packets, a servo (or an emulator) wants
/// instructions. The other kind is counted (wrong_kind) and skipped whole: on a half-duplex bus a
/// USB adapter may echo what it sent.
enum class Accept { Status, Instructions, Any };

class Parser {
 public:
  explicit Parser(Accept accept = Accept::Status) : accept_(accept) {}

  /// Consumes bytes from the front of `input` until a packet is complete and returns it, or returns
  /// nullptr once `input` is empty (a partial packet is kept for the next call). A refused
  /// candidate is rescanned from its second byte, so a packet inside garbage or after a truncated
  /// one is still found.
  const Packet* next(std::span<const std::uint8_t>& input);
  /// No more bytes come (a reply's timeout): complete packets still buffered, one a call, then
  /// nullptr; a partial one is counted truncated and rescanned.
  const Packet* finish();
  /// Forgets the buffered bytes (not the stats).
  void reset();
  const ParserStats& stats() const { return stats_; }
  /// Bytes buffered (a partial packet).
  std::size_t buffered() const { return size_; }

 private:
  enum class Failure { None, BadCrc, Truncated, Oversized, BadHeader, BadStuffing };
  const Packet* scan(bool at_end);
  void drop(std::size_t n, bool garbage);
  void fail(Failure kind, std::size_t claimed);
  void resolve(bool packet_inside);
  /// Whether a header (FF FF FD 00) starts in buffer_[from, to).
  bool header_inside(std::size_t from, std::size_t to) const;

  Accept accept_;
  ParserStats stats_;
  std::array<std::uint8_t, 2 * kMaxPacketSize> buffer_{};
  std::size_t size_ = 0;
  Failure failure_ = Failure::None;
  std::size_t cover_ = 0;
  std::array<std::uint8_t, kMaxLength> unstuffed_{};
  Packet packet_;
};

}  // namespace osprey::dynamixel
