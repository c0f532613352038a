// Messages to MAVLink frames in a caller's buffer (framework/src/mavlink/README.md). Sans I/O: no
// sockets, no allocation. Written by hand: Debian packages no MAVLink library, and no code of
// another project is used.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "osprey/mavlink/frame.hpp"
#include "osprey/mavlink/signing.hpp"

namespace osprey::mavlink {

/// The header fields of a frame to send.
struct FrameHeader {
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
};

/// The signing fields of a frame to send.
struct SigningParams {
  const SigningKey* key = nullptr;
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  ///< [10 us since 2015-01-01], 48 bits
};

/// Writes one v2 frame of message `info` with the full `payload` (info.max_length bytes; trailing
/// zeros are truncated, the first byte always kept) to `out`, signed when `signing` is given.
/// Returns the frame's length. `out` must hold kMaxFrameLength bytes (an invariant, checked).
std::size_t encode_frame_v2(const MessageInfo& info, const FrameHeader& header, const std::uint8_t* payload,
                            std::span<std::uint8_t> out, const SigningParams* signing = nullptr);
/// The same as a v1 frame (ids below 256 only, no truncation, no signing): for peers that speak v1
/// and for tests of the parser's v1 path.
std::size_t encode_frame_v1(const MessageInfo& info, const FrameHeader& header, const std::uint8_t* payload,
                            std::span<std::uint8_t> out);

/// One sending component: its system and component ids, the sequence counter and, optionally,
/// signing with a key, a link id and a SigningClock.
class Encoder {
 public:
  Encoder(std::uint8_t system_id, std::uint8_t component_id) : system_id_(system_id), component_id_(component_id) {}

  /// Signs every frame from now on with `key` on link `link_id`.
  void enable_signing(const SigningKey& key, std::uint8_t link_id) {
    key_ = key;
    link_id_ = link_id;
  }
  void disable_signing() { key_.reset(); }
  bool signing() const { return key_.has_value(); }

  /// `message` as a v2 frame in `out` (kMaxFrameLength bytes); returns its length. Signed frames
  /// take their timestamp from the encoder's SigningClock.
  template <class M>
  std::size_t encode(const M& message, std::span<std::uint8_t> out) {
    return encode_at(message, out, key_ ? clock_.next() : 0);
  }

  /// The same with the signing timestamp given (deterministic frames for tests and replays); it is
  /// ignored when signing is off.
  template <class M>
  std::size_t encode_at(const M& message, std::span<std::uint8_t> out, std::uint64_t signing_timestamp) {
    std::array<std::uint8_t, kMaxPayloadLength> payload;
    wire::pack(message, payload.data());
    const FrameHeader header{sequence_++, system_id_, component_id_};
    if (!key_) return encode_frame_v2(M::kInfo, header, payload.data(), out);
    const SigningParams params{&*key_, link_id_, signing_timestamp};
    return encode_frame_v2(M::kInfo, header, payload.data(), out, &params);
  }

  /// The sequence number of the next frame.
  std::uint8_t next_sequence() const { return sequence_; }
  void set_next_sequence(std::uint8_t sequence) { sequence_ = sequence; }
  std::uint8_t system_id() const { return system_id_; }
  std::uint8_t component_id() const { return component_id_; }

 private:
  std::uint8_t system_id_;
  std::uint8_t component_id_;
  std::uint8_t sequence_ = 0;
  std::optional<SigningKey> key_;
  std::uint8_t link_id_ = 0;
  SigningClock clock_;
};

}  // namespace osprey::mavlink
