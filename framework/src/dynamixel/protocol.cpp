// Dynamixel Protocol 2.0 packets (osprey/dynamixel/protocol.hpp). Written by hand from the protocol's
// published description: Debian packages no Dynamixel library (nor does npm), and no code of another
// project is used.
//
// The parser's buffer holds two maximal packets. A candidate starts at a header (FF FF FD 00) at the
// buffer's front; when it fails a check it becomes the "failure" whose claimed bytes are "covered":
// the scan goes on from its second byte, covered bytes are not garbage, and nested candidates that
// fail are not counted again. Because the sender stuffs FF FF FD inside a packet, a header can never
// appear inside a valid packet's INST..PARAMS: one there means the candidate was cut short and the
// next packet began (truncated), and the parser need not wait for a claimed length that never comes.
#include "osprey/dynamixel/protocol.hpp"

#include <algorithm>
#include <cstring>

namespace osprey::dynamixel {

namespace {

constexpr auto kCrcTable = [] {
  std::array<std::uint16_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    std::uint16_t c = static_cast<std::uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit) c = static_cast<std::uint16_t>((c & 0x8000) ? (c << 1) ^ 0x8005 : c << 1);
    table[i] = c;
  }
  return table;
}();

constexpr std::uint8_t kHeader[4] = {0xFF, 0xFF, 0xFD, 0x00};

/// Writes `region` stuffed at `out[at]`; the new end, or 0 when it does not fit before `limit`.
std::size_t stuff(std::span<const std::uint8_t> region, std::span<std::uint8_t> out, std::size_t at,
                  std::size_t limit) {
  int matched = 0;  // bytes of FF FF FD matched so far
  for (const std::uint8_t b : region) {
    if (at >= limit) return 0;
    out[at++] = b;
    if (matched == 2 && b == 0xFD) {
      if (at >= limit) return 0;
      out[at++] = 0xFD;
      matched = 0;
    } else if (b == 0xFF) {
      matched = std::min(matched + 1, 2);
    } else {
      matched = 0;
    }
  }
  return at;
}

/// The packet: header, id, LEN, then `head` (INST, or INST ERR) and `params`, stuffed, and the CRC.
std::size_t encode_packet(std::span<std::uint8_t> out, std::uint8_t id, std::span<const std::uint8_t> head,
                          std::span<const std::uint8_t> params) {
  const std::size_t limit = std::min(out.size(), kMaxPacketSize) >= 2 ? std::min(out.size(), kMaxPacketSize) - 2 : 0;
  if (limit < kHeaderSize + head.size()) return 0;
  std::memcpy(out.data(), kHeader, 4);
  out[4] = id;
  // Stuffing runs over INST..PARAMS as one sequence: the head and the params are contiguous on the wire.
  std::array<std::uint8_t, kMaxParams + 2> region{};
  if (head.size() + params.size() > region.size()) return 0;
  std::memcpy(region.data(), head.data(), head.size());
  if (!params.empty()) std::memcpy(region.data() + head.size(), params.data(), params.size());
  const std::size_t end =
      stuff(std::span<const std::uint8_t>(region.data(), head.size() + params.size()), out, kHeaderSize, limit);
  if (end == 0) return 0;
  put_u16(out.data() + 5, static_cast<std::uint16_t>(end - kHeaderSize + 2));
  put_u16(out.data() + end, crc16(std::span<const std::uint8_t>(out.data(), end)));
  return end + 2;
}

}  // namespace

std::uint16_t crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (const std::uint8_t b : bytes) crc = static_cast<std::uint16_t>((crc << 8) ^ kCrcTable[((crc >> 8) ^ b) & 0xFF]);
  return crc;
}

std::string error_name(std::uint8_t error) {
  switch (error & kErrorMask) {
    case 0: return "none";
    case kErrorResultFail: return "result fail";
    case kErrorInstruction: return "instruction";
    case kErrorCrc: return "CRC";
    case kErrorDataRange: return "data range";
    case kErrorDataLength: return "data length";
    case kErrorDataLimit: return "data limit";
    case kErrorAccess: return "access";
    default: return "error " + std::to_string(error & kErrorMask);
  }
}

std::string describe_error(std::uint8_t error) {
  std::string out;
  if (error & kErrorAlert) out = "hardware alert";
  if (error & kErrorMask) out += (out.empty() ? "" : ", ") + error_name(error) + " error";
  return out.empty() ? "no error" : out;
}

std::size_t encode_instruction(std::span<std::uint8_t> out, std::uint8_t id, std::uint8_t instruction,
                               std::span<const std::uint8_t> params) {
  const std::uint8_t head[1] = {instruction};
  return encode_packet(out, id, head, params);
}

std::size_t encode_status(std::span<std::uint8_t> out, std::uint8_t id, std::uint8_t error,
                          std::span<const std::uint8_t> params) {
  const std::uint8_t head[2] = {kStatus, error};
  return encode_packet(out, id, head, params);
}

std::size_t encode_ping(std::span<std::uint8_t> out, std::uint8_t id) { return encode_instruction(out, id, kPing, {}); }

std::size_t encode_read(std::span<std::uint8_t> out, std::uint8_t id, std::uint16_t address, std::uint16_t length) {
  std::uint8_t p[4];
  put_u16(p, address);
  put_u16(p + 2, length);
  return encode_instruction(out, id, kRead, p);
}

std::size_t encode_write(std::span<std::uint8_t> out, std::uint8_t id, std::uint16_t address,
                         std::span<const std::uint8_t> data) {
  std::array<std::uint8_t, kMaxParams> p{};
  if (data.size() + 2 > p.size()) return 0;
  put_u16(p.data(), address);
  if (!data.empty()) std::memcpy(p.data() + 2, data.data(), data.size());
  return encode_instruction(out, id, kWrite, std::span<const std::uint8_t>(p.data(), data.size() + 2));
}

std::size_t encode_reboot(std::span<std::uint8_t> out, std::uint8_t id) {
  return encode_instruction(out, id, kReboot, {});
}

std::size_t encode_sync_read(std::span<std::uint8_t> out, std::uint16_t address, std::uint16_t length,
                             std::span<const std::uint8_t> ids) {
  std::array<std::uint8_t, kMaxParams> p{};
  if (ids.size() + 4 > p.size()) return 0;
  put_u16(p.data(), address);
  put_u16(p.data() + 2, length);
  if (!ids.empty()) std::memcpy(p.data() + 4, ids.data(), ids.size());
  return encode_instruction(out, kBroadcastId, kSyncRead, std::span<const std::uint8_t>(p.data(), ids.size() + 4));
}

std::size_t encode_sync_write(std::span<std::uint8_t> out, std::uint16_t address, std::uint16_t length,
                              std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data) {
  if (data.size() != ids.size() * length) return 0;
  std::array<std::uint8_t, kMaxParams> p{};
  const std::size_t n = 4 + ids.size() * (1 + std::size_t{length});
  if (n > p.size()) return 0;
  put_u16(p.data(), address);
  put_u16(p.data() + 2, length);
  std::size_t at = 4;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    p[at++] = ids[i];
    if (length > 0) std::memcpy(p.data() + at, data.data() + i * length, length);
    at += length;
  }
  return encode_instruction(out, kBroadcastId, kSyncWrite, std::span<const std::uint8_t>(p.data(), n));
}

// ---- Parser

void Parser::reset() {
  size_ = 0;
  failure_ = Failure::None;
  cover_ = 0;
}

void Parser::resolve(bool packet_inside) {
  switch (failure_) {
    case Failure::None: break;
    case Failure::BadCrc: ++(packet_inside ? stats_.truncated : stats_.bad_crc); break;
    case Failure::Truncated: ++stats_.truncated; break;
    case Failure::Oversized: ++stats_.oversized; break;
    case Failure::BadHeader: ++stats_.bad_header; break;
    case Failure::BadStuffing: ++stats_.bad_stuffing; break;
  }
  failure_ = Failure::None;
  cover_ = 0;
}

void Parser::drop(std::size_t n, bool garbage) {
  std::size_t covered = 0;
  if (failure_ != Failure::None) {
    covered = std::min(n, cover_);
    cover_ -= covered;
    if (cover_ == 0) resolve(false);
  }
  if (garbage) stats_.garbage_bytes += n - covered;
  std::memmove(buffer_.data(), buffer_.data() + n, size_ - n);
  size_ -= n;
}

void Parser::fail(Failure kind, std::size_t claimed) {
  if (failure_ == Failure::None) {
    failure_ = kind;
    cover_ = std::max<std::size_t>(claimed, 1);
  }
  drop(1, false);
}

bool Parser::header_inside(std::size_t from, std::size_t to) const {
  for (std::size_t i = from; i + 4 <= to; ++i)
    if (std::memcmp(buffer_.data() + i, kHeader, 4) == 0) return true;
  return false;
}

const Packet* Parser::scan(bool at_end) {
  while (size_ > 0) {
    // The header, byte by byte: a byte that cannot start one is garbage.
    const std::size_t have = std::min<std::size_t>(size_, 4);
    if (std::memcmp(buffer_.data(), kHeader, have) != 0) {
      drop(1, true);
      continue;
    }
    if (size_ < kHeaderSize) {
      if (!at_end) return nullptr;
      if (size_ < 4) {
        drop(size_, true);  // a lone FF or FF FF at the end: not a packet
        continue;
      }
      fail(Failure::Truncated, size_);
      continue;
    }
    const std::size_t length = get_u16(buffer_, 5);
    if (length < 3 || length > kMaxLength) {
      fail(Failure::Oversized, kHeaderSize);
      continue;
    }
    const std::size_t total = kHeaderSize + length;
    const std::size_t region_end = total - 2;  // INST..PARAMS end here; the CRC follows
    if (size_ < total) {
      // A header inside the stuffed region: this one was cut short and the next packet began.
      if (header_inside(kHeaderSize, std::min(size_, region_end))) {
        fail(Failure::Truncated, size_);
        continue;
      }
      if (!at_end) return nullptr;
      fail(Failure::Truncated, size_);
      continue;
    }
    const std::uint16_t crc = get_u16(buffer_, region_end);
    if (crc16(std::span<const std::uint8_t>(buffer_.data(), region_end)) != crc) {
      fail(header_inside(kHeaderSize, region_end) ? Failure::Truncated : Failure::BadCrc, total);
      continue;
    }
    // A valid CRC: a packet as its sender made it. Unstuff INST..PARAMS.
    std::size_t n = 0;
    int matched = 0;
    bool stuffing_ok = true;
    for (std::size_t i = kHeaderSize; i < region_end; ++i) {
      const std::uint8_t b = buffer_[i];
      unstuffed_[n++] = b;
      if (matched == 2 && b == 0xFD) {
        if (i + 1 < region_end && buffer_[i + 1] == 0xFD)
          ++i;
        else
          stuffing_ok = false;
        matched = 0;
      } else if (b == 0xFF) {
        matched = std::min(matched + 1, 2);
      } else {
        matched = 0;
      }
    }
    const std::uint8_t id = buffer_[4];
    const std::uint8_t instruction = unstuffed_[0];
    const bool status = instruction == kStatus;
    resolve(true);  // a failure whose cover holds this packet was a packet cut short
    if (!stuffing_ok) {
      ++stats_.bad_stuffing;
      drop(total, false);
      continue;
    }
    if ((status && accept_ == Accept::Instructions) || (!status && accept_ == Accept::Status)) {
      ++stats_.wrong_kind;
      drop(total, false);
      continue;
    }
    if ((status && (id > kMaxServoId || n < 2)) || (!status && id > kMaxServoId && id != kBroadcastId)) {
      ++stats_.bad_header;
      drop(total, false);
      continue;
    }
    packet_.id = id;
    packet_.instruction = instruction;
    packet_.error = status ? unstuffed_[1] : 0;
    const std::size_t skip = status ? 2 : 1;
    packet_.params = std::span<const std::uint8_t>(unstuffed_.data() + skip, n - skip);
    ++stats_.packets;
    drop(total, false);
    return &packet_;
  }
  return nullptr;
}

const Packet* Parser::next(std::span<const std::uint8_t>& input) {
  while (true) {
    if (const Packet* p = scan(false)) return p;
    if (input.empty()) return nullptr;
    const std::size_t k = std::min(buffer_.size() - size_, input.size());
    std::memcpy(buffer_.data() + size_, input.data(), k);
    size_ += k;
    input = input.subspan(k);
  }
}

const Packet* Parser::finish() {
  if (const Packet* p = scan(true)) return p;
  resolve(false);
  return nullptr;
}

}  // namespace osprey::dynamixel
