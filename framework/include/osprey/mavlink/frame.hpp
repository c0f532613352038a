// MAVLink frames (framework/src/mavlink/README.md): the framing constants and a received frame, as
// the parser yields it. Written by hand from the MAVLink specification: Debian packages no MAVLink
// library, and no code of another project is used.
//
//   v2: 0xFD LEN INCOMPAT COMPAT SEQ SYSID COMPID MSGID(u24 LE) PAYLOAD[LEN] CRC(u16 LE) [SIGNATURE 13]
//   v1: 0xFE LEN SEQ SYSID COMPID MSGID(u8) PAYLOAD[LEN] CRC(u16 LE)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "osprey/mavlink/messages.hpp"
#include "osprey/mavlink/wire.hpp"

namespace osprey::mavlink {

inline constexpr std::uint8_t kStxV2 = 0xFD;
inline constexpr std::uint8_t kStxV1 = 0xFE;
inline constexpr std::size_t kHeaderLengthV2 = 10;
inline constexpr std::size_t kHeaderLengthV1 = 6;
inline constexpr std::size_t kChecksumLength = 2;
inline constexpr std::size_t kSignatureLength = 13;  ///< link id (1), timestamp (6), signature (6)
inline constexpr std::size_t kMaxPayloadLength = 255;
/// The longest frame: a signed v2 frame with a 255-byte payload. Encode buffers have this size.
inline constexpr std::size_t kMaxFrameLength = kHeaderLengthV2 + kMaxPayloadLength + kChecksumLength + kSignatureLength;
/// INCOMPAT_FLAGS bit 0: the frame carries a signature. Every other bit is unknown to this codec,
/// and a frame with one set is refused (the specification requires it).
inline constexpr std::uint8_t kIncompatSigned = 0x01;
inline constexpr std::uint8_t kKnownIncompatFlags = kIncompatSigned;

/// A frame that passed the parser's checks (CRC with the message's CRC_EXTRA, known id and flags,
/// and the signature when signing is required). Owned by the parser, valid until its next call.
struct Frame {
  std::uint8_t version = 2;  ///< 1 (0xFE frame) or 2 (0xFD frame)
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
  std::uint32_t message_id = 0;
  const MessageInfo* info = nullptr;  ///< the message's entry in the parser's table (never null)
  std::uint8_t payload_length = 0;    ///< as on the wire (v2: trailing zeros truncated)
  /// The payload, zero-padded to 255 bytes: a truncated payload reads as its full length.
  std::array<std::uint8_t, kMaxPayloadLength> payload{};
  bool is_signed = false;                           ///< carries a signature (checked only when the parser has a key)
  std::uint8_t link_id = 0;                         ///< signature's link id (signed frames)
  std::uint64_t timestamp = 0;                      ///< signature's timestamp [10 us since 2015-01-01] (signed frames)
  std::array<std::uint8_t, kMaxFrameLength> raw{};  ///< the frame's bytes as received
  std::size_t raw_length = 0;

  /// The bytes of the frame as received (for forwarding).
  std::span<const std::uint8_t> bytes() const { return {raw.data(), raw_length}; }
};

/// The message of `frame` as M, or nothing when the frame holds another message. Extension
/// fields the sender truncated or did not know read as zero; bytes past M's length (a newer
/// dialect's extensions) are ignored.
template <class M>
std::optional<M> decode(const Frame& frame) {
  static_assert(M::kInfo.max_length <= kMaxPayloadLength);
  if (frame.message_id != M::kInfo.id) return std::nullopt;
  M message{};
  wire::unpack(frame.payload.data(), message);
  return message;
}

/// Decodes `frame` as whichever message of messages.hpp it holds and calls `f(message)` (a generic
/// lambda, or an overload set with one call operator per message handled); false when the frame
/// holds none of them (a message of a larger table given to the parser).
template <class F>
bool visit(const Frame& frame, F&& f) {
  bool found = false;
  for_each_message_type([&]<class M>() {
    if (!found && frame.message_id == M::kInfo.id) {
      found = true;
      f(*decode<M>(frame));
    }
  });
  return found;
}

}  // namespace osprey::mavlink
