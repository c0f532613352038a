// The streaming MAVLink parser (osprey/mavlink/parser.hpp). Written by hand from the MAVLink
// specification: Debian packages no MAVLink library, and no code of another project is used.
//
// The buffer holds at most two maximal frames. A candidate frame starts at a start byte (0xFD or
// 0xFE) at the buffer's front; when it fails a check (unknown flags, unknown id, wrong checksum)
// it becomes the "failure" whose claimed bytes are "covered": the scan goes on from its second byte,
// bytes inside the cover are not garbage and nested candidates that fail are not counted again.
// The failure is counted when the scan leaves the cover, or, for a checksum failure, as truncated
// when a valid frame starts inside it (the sender's frame was cut short and the next one began).
#include "osprey/mavlink/parser.hpp"

#include <algorithm>
#include <cstring>

#include "osprey/mavlink/crc.hpp"

namespace osprey::mavlink {

Parser::Parser(ParserConfig config) : config_(std::move(config)) {}

void Parser::reset() {
  size_ = 0;
  failure_ = Failure::None;
  failure_cover_ = 0;
}

void Parser::resolve_failure(bool valid_frame_inside) {
  switch (failure_) {
    case Failure::None: break;
    case Failure::BadCrc: ++(valid_frame_inside ? stats_.truncated : stats_.bad_crc); break;
    case Failure::Truncated: ++stats_.truncated; break;
    case Failure::BadSignature: ++(valid_frame_inside ? stats_.truncated : stats_.bad_signature); break;
    case Failure::Unsigned: ++stats_.unsigned_refused; break;
    case Failure::UnknownMessage: ++stats_.unknown_message; break;
    case Failure::UnknownIncompatFlags: ++stats_.unknown_incompat_flags; break;
  }
  failure_ = Failure::None;
  failure_cover_ = 0;
}

void Parser::drop(std::size_t n, bool garbage) {
  std::size_t covered = 0;
  if (failure_ != Failure::None) {
    covered = std::min(n, failure_cover_);
    failure_cover_ -= covered;
    if (failure_cover_ == 0) resolve_failure(false);
  }
  if (garbage) stats_.garbage_bytes += n - covered;
  std::memmove(buffer_.data(), buffer_.data() + n, size_ - n);
  size_ -= n;
}

void Parser::fail(Failure kind, std::size_t claimed_length) {
  if (failure_ == Failure::None) {
    failure_ = kind;
    failure_cover_ = claimed_length;
  }
  drop(1, false);
}

const Frame* Parser::next(std::span<const std::uint8_t>& input) {
  while (true) {
    if (const Frame* frame = scan(false)) return frame;
    if (input.empty()) return nullptr;
    const std::size_t n = std::min(input.size(), buffer_.size() - size_);
    std::memcpy(buffer_.data() + size_, input.data(), n);
    size_ += n;
    input = input.subspan(n);
  }
}

const Frame* Parser::finish() {
  if (const Frame* frame = scan(true)) return frame;
  // The buffer is empty: a failure whose claimed bytes never all came ends here.
  resolve_failure(false);
  return nullptr;
}

const Frame* Parser::scan(bool at_end) {
  while (size_ > 0) {
    const std::uint8_t* b = buffer_.data();
    if (b[0] != kStxV2 && b[0] != kStxV1) {
      const std::uint8_t* stx =
          std::find_if(b + 1, b + size_, [](std::uint8_t c) { return c == kStxV2 || c == kStxV1; });
      drop(static_cast<std::size_t>(stx - b), true);
      continue;
    }
    const bool v2 = b[0] == kStxV2;
    const std::size_t header_length = v2 ? kHeaderLengthV2 : kHeaderLengthV1;
    if (size_ < header_length) {
      if (!at_end) return nullptr;
      fail(Failure::Truncated, size_);
      continue;
    }
    const std::size_t payload_length = b[1];
    const std::uint8_t incompat = v2 ? b[2] : 0;
    const bool is_signed = (incompat & kIncompatSigned) != 0;
    const std::size_t length = header_length + payload_length + kChecksumLength + (is_signed ? kSignatureLength : 0);
    if ((incompat & ~kKnownIncompatFlags) != 0) {
      fail(Failure::UnknownIncompatFlags, length);
      continue;
    }
    const std::uint32_t id = v2 ? static_cast<std::uint32_t>(b[7]) | (static_cast<std::uint32_t>(b[8]) << 8) |
                                      (static_cast<std::uint32_t>(b[9]) << 16)
                                : b[5];
    const MessageInfo* info = find_message(config_.messages.data(), config_.messages.size(), id);
    if (info == nullptr) {
      fail(Failure::UnknownMessage, length);
      continue;
    }
    if (size_ < length) {
      if (!at_end) return nullptr;
      fail(Failure::Truncated, length);
      continue;
    }
    const std::size_t crc_at = header_length + payload_length;
    std::uint16_t crc = crc_accumulate(b + 1, crc_at - 1);
    crc = crc_accumulate(info->crc_extra, crc);
    if ((crc & 0xFF) != b[crc_at] || (crc >> 8) != b[crc_at + 1]) {
      fail(Failure::BadCrc, length);
      continue;
    }
    const Verdict verdict = check_signature(length, is_signed);
    if (verdict == Verdict::RescanBadSignature || verdict == Verdict::RescanUnsigned) {
      fail(verdict == Verdict::RescanUnsigned ? Failure::Unsigned : Failure::BadSignature, length);
      continue;
    }
    // A frame with a valid checksum (and signature): a failed candidate that covers it was cut
    // short by it.
    if (failure_ != Failure::None) resolve_failure(true);
    if (verdict == Verdict::RefuseFrame) {
      drop(length, false);
      continue;
    }
    Frame& f = frame_;
    f.version = v2 ? 2 : 1;
    f.incompat_flags = incompat;
    f.compat_flags = v2 ? b[3] : 0;
    f.sequence = v2 ? b[4] : b[2];
    f.system_id = v2 ? b[5] : b[3];
    f.component_id = v2 ? b[6] : b[4];
    f.message_id = id;
    f.info = info;
    f.payload_length = static_cast<std::uint8_t>(payload_length);
    // Zero-padded to the message's full length (truncated extensions and, for v1, every extension).
    std::memcpy(f.payload.data(), b + header_length, payload_length);
    if (payload_length < info->max_length)
      std::memset(f.payload.data() + payload_length, 0, info->max_length - payload_length);
    f.is_signed = is_signed;
    f.link_id = 0;
    f.timestamp = 0;
    if (is_signed) {
      const std::uint8_t* s = b + crc_at + kChecksumLength;
      f.link_id = s[0];
      for (std::size_t i = 0; i < 6; ++i) f.timestamp |= static_cast<std::uint64_t>(s[1 + i]) << (8 * i);
    }
    std::memcpy(f.raw.data(), b, length);
    f.raw_length = length;
    ++stats_.frames;
    if (!v2) ++stats_.v1_frames;
    drop(length, false);
    return &f;
  }
  return nullptr;
}

Parser::Verdict Parser::check_signature(std::size_t length, bool is_signed) {
  if (!config_.signing_key) return Verdict::Accept;
  if (!is_signed) return Verdict::RescanUnsigned;
  const std::uint8_t* b = buffer_.data();
  const std::size_t signed_length = length - 6;
  const auto expected = compute_signature(*config_.signing_key, {b, signed_length});
  if (!std::equal(expected.begin(), expected.end(), b + signed_length)) return Verdict::RescanBadSignature;
  const std::uint8_t* s = b + length - kSignatureLength;
  std::uint64_t timestamp = 0;
  for (std::size_t i = 0; i < 6; ++i) timestamp |= static_cast<std::uint64_t>(s[1 + i]) << (8 * i);
  const std::uint8_t link_id = s[0], system_id = b[5], component_id = b[6];
  for (std::size_t i = 0; i < stream_count_; ++i) {
    Stream& stream = streams_[i];
    if (stream.link_id != link_id || stream.system_id != system_id || stream.component_id != component_id) continue;
    if (timestamp <= stream.timestamp) {
      ++stats_.replayed;
      return Verdict::RefuseFrame;
    }
    stream.timestamp = timestamp;
    return Verdict::Accept;
  }
  if (stream_count_ == streams_.size()) {
    ++stats_.streams_full;
    return Verdict::RefuseFrame;
  }
  streams_[stream_count_++] = Stream{link_id, system_id, component_id, timestamp};
  return Verdict::Accept;
}

}  // namespace osprey::mavlink
