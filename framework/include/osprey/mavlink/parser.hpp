// The streaming MAVLink parser (framework/src/mavlink/README.md): bytes in, checked frames out,
// every refused byte and frame counted. Sans I/O; a fixed buffer, no allocation. Written by hand:
// Debian packages no MAVLink library, and no code of another project is used.
//
//   osprey::mavlink::Parser parser;
//   std::span<const std::uint8_t> rest(bytes, n);
//   while (const osprey::mavlink::Frame* frame = parser.next(rest))
//     if (auto hb = osprey::mavlink::decode<osprey::mavlink::Heartbeat>(*frame)) ...
//   while (const osprey::mavlink::Frame* frame = parser.finish()) ...  // after each UDP datagram
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "osprey/mavlink/frame.hpp"
#include "osprey/mavlink/messages.hpp"
#include "osprey/mavlink/signing.hpp"

namespace osprey::mavlink {

/// What the parser refused, by kind. A frame is counted once, under the first check it fails.
struct ParserStats {
  std::uint64_t frames = 0;                  ///< frames delivered
  std::uint64_t v1_frames = 0;               ///< of which MAVLink 1 frames
  std::uint64_t garbage_bytes = 0;           ///< bytes outside any frame (no start byte, or between frames)
  std::uint64_t bad_crc = 0;                 ///< complete frames whose checksum (with CRC_EXTRA) is wrong
  std::uint64_t truncated = 0;               ///< frames cut short: a valid frame starts inside, or the input ends
  std::uint64_t unknown_message = 0;         ///< ids not in the parser's table (no CRC_EXTRA to check)
  std::uint64_t unknown_incompat_flags = 0;  ///< v2 frames with INCOMPAT_FLAGS bits other than signed
  std::uint64_t unsigned_refused = 0;        ///< signing required: frames without a signature (v1 included)
  std::uint64_t bad_signature = 0;           ///< signing required: signature does not match the key (a
                                             ///< valid frame inside it makes it a truncated one instead)
  std::uint64_t replayed = 0;                ///< signing required: timestamp not newer than the stream's last
  std::uint64_t streams_full = 0;            ///< signing required: a new stream while kMaxSigningStreams are tracked

  /// Every refused frame (not the garbage bytes).
  std::uint64_t refused_frames() const {
    return bad_crc + truncated + unknown_message + unknown_incompat_flags + unsigned_refused + bad_signature +
           replayed + streams_full;
  }
};

/// The signing streams (link id, system id, component id) whose last timestamp the parser keeps.
inline constexpr std::size_t kMaxSigningStreams = 32;

struct ParserConfig {
  /// The messages known, sorted by id (default: the 16 of common_messages()). Must outlive the parser.
  std::span<const MessageInfo> messages = common_messages();
  /// With a key, signing is required: unsigned frames, bad signatures and replays are refused.
  std::optional<SigningKey> signing_key;
};

class Parser {
 public:
  explicit Parser(ParserConfig config = {});

  /// Consumes bytes from the front of `input` until a frame is complete and returns it (valid until
  /// the next call), or returns nullptr once `input` is empty (a partial frame is kept for the next
  /// call). Resynchronises after any refused byte: a failed candidate frame is rescanned from its
  /// second byte, so a valid frame inside garbage or after a truncated frame is still found.
  const Frame* next(std::span<const std::uint8_t>& input);

  /// Ends the input (a UDP datagram, a closed stream): returns the frames still complete in the
  /// buffer, one per call, then nullptr. A partial frame is counted truncated and rescanned from its
  /// second byte, so the frames after a truncated one in the same datagram are still delivered.
  /// (In a stream, without finish(), a truncated frame holds the frames behind it back until its
  /// claimed length has arrived: at most kMaxFrameLength bytes.)
  const Frame* finish();

  const ParserStats& stats() const { return stats_; }
  /// Forgets the buffered bytes (not the stats, nor the signing streams).
  void reset();

 private:
  enum class Failure { None, BadCrc, Truncated, BadSignature, Unsigned, UnknownMessage, UnknownIncompatFlags };
  enum class Verdict { Accept, RefuseFrame, RescanUnsigned, RescanBadSignature };
  /// A frame from the buffer's front, or nullptr when more bytes are needed. `at_end`: no more
  /// bytes come (finish()), so a partial frame is a truncated one.
  const Frame* scan(bool at_end);
  /// Drops `n` bytes from the buffer's front; `garbage`: count those not inside a failed frame.
  void drop(std::size_t n, bool garbage);
  /// A candidate frame at the front failed: its bytes are covered (not garbage) and rescanned.
  void fail(Failure kind, std::size_t claimed_length);
  void resolve_failure(bool valid_frame_inside);
  /// Signing checks of a frame with a valid CRC at the buffer's front. RefuseFrame (counted): a
  /// valid signature (replayed, streams full), so a real frame: skip it whole. The others are
  /// failures rescanned from their second byte: a signature that does not match is also what a
  /// frame cut short in its signature looks like (the checksum does not cover the signature), and
  /// an unsigned frame refused costs nothing to rescan, which keeps a valid frame after a garbage
  /// one whose checksum matched by chance.
  Verdict check_signature(std::size_t length, bool is_signed);

  struct Stream {
    std::uint8_t link_id = 0, system_id = 0, component_id = 0;
    std::uint64_t timestamp = 0;
  };

  ParserConfig config_;
  ParserStats stats_;
  std::array<std::uint8_t, 2 * kMaxFrameLength> buffer_{};
  std::size_t size_ = 0;
  Failure failure_ = Failure::None;  ///< the outermost failed candidate still being rescanned
  std::size_t failure_cover_ = 0;    ///< its bytes left in the buffer
  Frame frame_;
  std::array<Stream, kMaxSigningStreams> streams_{};
  std::size_t stream_count_ = 0;
};

}  // namespace osprey::mavlink
