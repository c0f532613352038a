// MAVLink frames from payloads (osprey/mavlink/encoder.hpp). Written by hand from the MAVLink
// specification: Debian packages no MAVLink library, and no code of another project is used.
#include "osprey/mavlink/encoder.hpp"

#include <algorithm>
#include <cstring>

#include "osprey/check.hpp"
#include "osprey/mavlink/crc.hpp"

namespace osprey::mavlink {

namespace {

void put_checksum(const MessageInfo& info, std::uint8_t* frame, std::size_t checksummed_end) {
  std::uint16_t crc = crc_accumulate(frame + 1, checksummed_end - 1);
  crc = crc_accumulate(info.crc_extra, crc);
  frame[checksummed_end] = static_cast<std::uint8_t>(crc & 0xFF);
  frame[checksummed_end + 1] = static_cast<std::uint8_t>(crc >> 8);
}

}  // namespace

std::size_t encode_frame_v2(const MessageInfo& info, const FrameHeader& header, const std::uint8_t* payload,
                            std::span<std::uint8_t> out, const SigningParams* signing) {
  OSPREY_DEMAND(out.size() >= kMaxFrameLength, "MAVLink encode buffer smaller than kMaxFrameLength");
  // Trailing zeros are truncated; the first payload byte is always sent (MAVLink 2 specification).
  std::size_t length = info.max_length;
  while (length > 1 && payload[length - 1] == 0) --length;
  std::uint8_t* f = out.data();
  f[0] = kStxV2;
  f[1] = static_cast<std::uint8_t>(length);
  f[2] = signing != nullptr ? kIncompatSigned : 0;
  f[3] = 0;
  f[4] = header.sequence;
  f[5] = header.system_id;
  f[6] = header.component_id;
  f[7] = static_cast<std::uint8_t>(info.id & 0xFF);
  f[8] = static_cast<std::uint8_t>((info.id >> 8) & 0xFF);
  f[9] = static_cast<std::uint8_t>((info.id >> 16) & 0xFF);
  std::memcpy(f + kHeaderLengthV2, payload, length);
  const std::size_t crc_at = kHeaderLengthV2 + length;
  put_checksum(info, f, crc_at);
  std::size_t total = crc_at + kChecksumLength;
  if (signing == nullptr) return total;
  OSPREY_DEMAND(signing->key != nullptr, "MAVLink signing without a key");
  f[total] = signing->link_id;
  for (std::size_t i = 0; i < 6; ++i) f[total + 1 + i] = static_cast<std::uint8_t>(signing->timestamp >> (8 * i));
  const auto signature = compute_signature(*signing->key, std::span<const std::uint8_t>(f, total + 7));
  std::copy(signature.begin(), signature.end(), f + total + 7);
  return total + kSignatureLength;
}

std::size_t encode_frame_v1(const MessageInfo& info, const FrameHeader& header, const std::uint8_t* payload,
                            std::span<std::uint8_t> out) {
  OSPREY_DEMAND(out.size() >= kMaxFrameLength, "MAVLink encode buffer smaller than kMaxFrameLength");
  OSPREY_DEMAND(info.id < 256, "a MAVLink 1 frame carries message ids below 256 only");
  // v1 has no extension fields: the base fields only.
  const std::size_t length = info.base_length;
  std::uint8_t* f = out.data();
  f[0] = kStxV1;
  f[1] = static_cast<std::uint8_t>(length);
  f[2] = header.sequence;
  f[3] = header.system_id;
  f[4] = header.component_id;
  f[5] = static_cast<std::uint8_t>(info.id);
  std::memcpy(f + kHeaderLengthV1, payload, length);
  put_checksum(info, f, kHeaderLengthV1 + length);
  return kHeaderLengthV1 + length + kChecksumLength;
}

}  // namespace osprey::mavlink
