// The MAVLink parser (osprey/mavlink/parser.hpp), sans I/O: its refusals are counted, never thrown.
// Input: one mode byte, then the byte stream. Mode bit 0: signing required (a fixed key); bits 1..7:
// the read size (1 + mode >> 1 bytes per next() call). Findings besides crashes: a delivered frame
// whose checksum is wrong, a decoded message that does not encode and parse back to the same
// payload, and valid frames after the input that the parser does not find (no resynchronisation).
// fuzz-options: -max_len=4096
#include <algorithm>
#include <string>

#include "fuzz_target.hpp"
#include "osprey/mavlink/crc.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"

namespace {

namespace mav = osprey::mavlink;
using osprey::fuzz::Finding;

void check(const mav::Frame& f) {
  const std::size_t header = f.version == 2 ? mav::kHeaderLengthV2 : mav::kHeaderLengthV1;
  const std::uint8_t* b = f.raw.data();
  const std::uint16_t crc =
      mav::crc_accumulate(f.info->crc_extra, mav::crc_accumulate(b + 1, header + f.payload_length - 1));
  if (b[header + f.payload_length] != (crc & 0xFF) || b[header + f.payload_length + 1] != (crc >> 8))
    throw Finding("a frame with a wrong checksum was delivered (id " + std::to_string(f.message_id) + ")");
  mav::for_each_message_type([&]<class M>() {
    if (f.message_id != M::kInfo.id) return;
    mav::Encoder encoder(f.system_id, f.component_id);
    std::array<std::uint8_t, mav::kMaxFrameLength> out{};
    std::span<const std::uint8_t> again(out.data(), encoder.encode(*mav::decode<M>(f), out));
    mav::Parser parser;
    const mav::Frame* back = parser.next(again);
    if (back == nullptr ||
        !std::equal(back->payload.begin(), back->payload.begin() + M::kInfo.max_length, f.payload.begin()))
      throw Finding(std::string(M::kInfo.name) + " does not encode and parse back to its payload");
  });
}

}  // namespace

OSPREY_FUZZ_TARGET(mavlink) {
  if (input.empty()) return;
  const auto mode = static_cast<unsigned char>(input[0]);
  mav::ParserConfig config;
  const mav::SigningKey key = mav::SigningKey::from_passphrase("osprey fuzz");
  if ((mode & 1) != 0) config.signing_key = key;
  mav::Parser parser(config);
  const std::size_t step = 1 + (mode >> 1);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(input.data()) + 1;
  const std::size_t size = input.size() - 1;
  for (std::size_t at = 0; at < size; at += step) {
    std::span<const std::uint8_t> chunk(bytes + at, std::min(step, size - at));
    while (const mav::Frame* f = parser.next(chunk)) check(*f);
  }
  // Then two valid frames, each followed by kMaxFrameLength zeros, so that no frame the input began
  // reaches the second. The second must be found; with signing required the first too. (Without a
  // key, a frame the input began whose checksum matches by chance (1 in 65536) is a valid frame
  // and may cover the first, and so may a signed frame cut short in its signature, whose trailer
  // the parser cannot check.)
  mav::Encoder first(250, 250), second(250, 251);
  if (config.signing_key) {
    first.enable_signing(key, 0xEE);
    second.enable_signing(key, 0xEE);
  }
  std::array<std::uint8_t, 4 * mav::kMaxFrameLength> tail{};
  const std::size_t n1 = first.encode_at(mav::Heartbeat{}, tail, 0xFFFFFFFFFFFEull);  // the newest timestamps
  const std::size_t at2 = n1 + mav::kMaxFrameLength;
  const std::size_t n2 = second.encode_at(mav::Heartbeat{}, std::span(tail).subspan(at2), 0xFFFFFFFFFFFFull);
  std::span<const std::uint8_t> rest(tail.data(), at2 + n2 + mav::kMaxFrameLength);
  bool found_first = false, found_second = false;
  while (const mav::Frame* f = parser.next(rest)) {
    check(*f);
    found_first = found_first || (f->system_id == 250 && f->component_id == 250 && f->raw_length == n1);
    found_second = found_second || (f->system_id == 250 && f->component_id == 251 && f->raw_length == n2);
  }
  while (const mav::Frame* f = parser.finish()) check(*f);
  if (!found_second || (config.signing_key && !found_first))
    throw Finding("the parser did not resynchronise on a valid frame after the input");
}
