// The streaming MAVLink parser: resynchronisation after each kind of bad input, each counted; split
// reads; signing (unsigned, bad signature, replay); and seeded random bytes, mutations and splits
// that must never yield a frame with a wrong checksum and always resynchronise.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "../support/mavlink_samples.hpp"
#include "osprey/mavlink/crc.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"

namespace mav = osprey::mavlink;
using Bytes = std::vector<std::uint8_t>;
using osprey::test::mavlink_payload;
using osprey::test::mavlink_sample;

namespace {

template <class M>
Bytes frame_of(const M& m, mav::Encoder& encoder) {
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  const std::size_t n = encoder.encode_at(m, out, 1000 + encoder.next_sequence());
  return Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
}

/// One frame of every message, in the README's order.
std::vector<Bytes> every_message(mav::Encoder& encoder, int seed = 1) {
  std::vector<Bytes> frames;
  mav::for_each_message_type([&]<class M>() { frames.push_back(frame_of(mavlink_sample<M>(seed), encoder)); });
  return frames;
}

Bytes concat(const std::vector<Bytes>& parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct Parsed {
  std::vector<std::uint32_t> ids;
  std::vector<Bytes> raw;
};

/// Feeds `bytes` in chunks of the given sizes (cycled; empty: all at once).
Parsed feed(mav::Parser& parser, const Bytes& bytes, const std::vector<std::size_t>& chunks = {}) {
  Parsed out;
  std::size_t at = 0, c = 0;
  while (at < bytes.size()) {
    const std::size_t n = chunks.empty() ? bytes.size() : std::min(chunks[c++ % chunks.size()], bytes.size() - at);
    std::span<const std::uint8_t> in(bytes.data() + at, n);
    while (const mav::Frame* f = parser.next(in)) {
      out.ids.push_back(f->message_id);
      out.raw.emplace_back(f->bytes().begin(), f->bytes().end());
    }
    at += n;
  }
  return out;
}

std::vector<std::uint32_t> ids_of_every_message() {
  std::vector<std::uint32_t> ids;
  mav::for_each_message_type([&]<class M>() { ids.push_back(M::kInfo.id); });
  return ids;
}

/// The checksum of a delivered frame, recomputed from its bytes.
bool checksum_valid(const Bytes& f) {
  const bool v2 = f[0] == mav::kStxV2;
  const std::size_t header = v2 ? mav::kHeaderLengthV2 : mav::kHeaderLengthV1;
  const std::size_t crc_at = header + f[1];
  const std::uint32_t id = v2 ? (f[7] | (f[8] << 8) | (f[9] << 16)) : f[5];
  const auto& table = mav::common_messages();
  const mav::MessageInfo* info = mav::find_message(table.data(), table.size(), id);
  if (info == nullptr || f.size() < crc_at + 2) return false;
  std::uint16_t crc = mav::crc_accumulate(f.data() + 1, crc_at - 1);
  crc = mav::crc_accumulate(info->crc_extra, crc);
  return f[crc_at] == (crc & 0xFF) && f[crc_at + 1] == (crc >> 8);
}

/// Recomputes a v2 frame's checksum after its header was edited.
void fix_checksum(Bytes& f, std::uint8_t crc_extra) {
  const std::size_t crc_at = mav::kHeaderLengthV2 + f[1];
  std::uint16_t crc = mav::crc_accumulate(f.data() + 1, crc_at - 1);
  crc = mav::crc_accumulate(crc_extra, crc);
  f[crc_at] = static_cast<std::uint8_t>(crc & 0xFF);
  f[crc_at + 1] = static_cast<std::uint8_t>(crc >> 8);
}

}  // namespace

TEST(MavlinkParser, EveryMessageWholeByteByByteAndInRandomSplits) {
  mav::Encoder encoder(1, 1);
  const Bytes stream = concat(every_message(encoder));
  const auto expected = ids_of_every_message();
  std::mt19937 rng(14);
  std::vector<std::size_t> random_chunks;
  for (int i = 0; i < 64; ++i) random_chunks.push_back(1 + rng() % 97);
  for (const auto& chunks : {std::vector<std::size_t>{}, std::vector<std::size_t>{1}, random_chunks}) {
    mav::Parser parser;
    EXPECT_EQ(feed(parser, stream, chunks).ids, expected);
    EXPECT_EQ(parser.stats().frames, expected.size());
    EXPECT_EQ(parser.stats().refused_frames(), 0u);
    EXPECT_EQ(parser.stats().garbage_bytes, 0u);
  }
}

TEST(MavlinkParser, GarbageBetweenFramesIsCountedAndSkipped) {
  mav::Encoder encoder(1, 1);
  const auto frames = every_message(encoder);
  const Bytes garbage = {0x00, 0x11, 0x22, 0x33, 0x44};
  const Bytes stream = concat({garbage, frames[0], garbage, frames[1]});
  mav::Parser parser;
  EXPECT_EQ(feed(parser, stream).ids, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(parser.stats().garbage_bytes, 10u);
  EXPECT_EQ(parser.stats().refused_frames(), 0u);
}

TEST(MavlinkParser, BadChecksumIsCountedAndTheNextFrameFound) {
  mav::Encoder encoder(1, 1);
  auto frames = every_message(encoder);
  frames[0].back() ^= 0x01;
  mav::Parser parser;
  EXPECT_EQ(feed(parser, concat({frames[0], frames[1]})).ids, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(parser.stats().bad_crc, 1u);
  EXPECT_EQ(parser.stats().truncated, 0u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);  // the bad frame's bytes are its own, not garbage
  EXPECT_EQ(parser.stats().refused_frames(), 1u);
}

TEST(MavlinkParser, TruncatedFrameIsCountedAndTheFramesInsideItFound) {
  mav::Encoder encoder(1, 1);
  auto frames = every_message(encoder);
  Bytes cut(frames[10].begin(), frames[10].begin() + 40);  // ODOMETRY (245 bytes) cut after 40
  // A stream: the frames inside the cut frame's claimed length come once that length has arrived.
  mav::Parser parser;
  std::vector<std::uint32_t> expected = {0, 1};
  const auto all = ids_of_every_message();
  expected.insert(expected.end(), all.begin(), all.end());
  EXPECT_EQ(feed(parser, concat({cut, frames[0], frames[1], concat(frames)}), {7}).ids, expected);
  EXPECT_EQ(parser.stats().truncated, 1u);
  EXPECT_EQ(parser.stats().bad_crc, 0u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);
  EXPECT_EQ(parser.stats().refused_frames(), 1u);
  // A datagram: finish() at its end delivers the frames behind the cut one at once.
  mav::Parser datagram;
  EXPECT_TRUE(feed(datagram, concat({cut, frames[0], frames[1]})).ids.empty());
  std::vector<std::uint32_t> finished;
  while (const mav::Frame* f = datagram.finish()) finished.push_back(f->message_id);
  EXPECT_EQ(finished, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(datagram.stats().truncated, 1u);
  EXPECT_EQ(datagram.stats().refused_frames(), 1u);
  // A partial frame alone at the end, and a partial header.
  feed(datagram, cut);
  EXPECT_EQ(datagram.finish(), nullptr);
  feed(datagram, Bytes(cut.begin(), cut.begin() + 4));
  EXPECT_EQ(datagram.finish(), nullptr);
  EXPECT_EQ(datagram.stats().truncated, 3u);
  EXPECT_EQ(datagram.stats().garbage_bytes, 0u);
}

TEST(MavlinkParser, UnknownMessageIdIsCountedAndSkipped) {
  mav::Encoder encoder(1, 1);
  auto frames = every_message(encoder);
  Bytes unknown = frames[0];
  unknown[7] = 0x02;  // SYSTEM_TIME (2), not in the table
  mav::Parser parser;
  EXPECT_EQ(feed(parser, concat({unknown, frames[1]})).ids, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(parser.stats().unknown_message, 1u);
  EXPECT_EQ(parser.stats().refused_frames(), 1u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);
}

TEST(MavlinkParser, UnknownIncompatFlagIsRefusedEvenWithAValidChecksum) {
  mav::Encoder encoder(1, 1);
  auto frames = every_message(encoder);
  Bytes flagged = frames[0];
  flagged[2] = 0x02;
  fix_checksum(flagged, mav::Heartbeat::kInfo.crc_extra);
  mav::Parser parser;
  EXPECT_EQ(feed(parser, concat({flagged, frames[1]})).ids, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(parser.stats().unknown_incompat_flags, 1u);
  EXPECT_EQ(parser.stats().refused_frames(), 1u);
}

TEST(MavlinkParser, LongerPayloadOfANewerDialectIsAccepted) {
  // A sender with two more extension bytes than this table: the checksum covers them, decode
  // ignores them.
  Bytes f = {mav::kStxV2, 4, 0, 0, 5, 1, 1, 245, 0, 0, 3, 4, 0xAA, 0xBB, 0, 0};
  fix_checksum(f, mav::ExtendedSysState::kInfo.crc_extra);
  mav::Parser parser;
  std::span<const std::uint8_t> in(f);
  const mav::Frame* frame = parser.next(in);
  ASSERT_NE(frame, nullptr);
  const auto state = mav::decode<mav::ExtendedSysState>(*frame);
  EXPECT_EQ(state->vtol_state, 3);
  EXPECT_EQ(state->landed_state, 4);
}

TEST(MavlinkParser, SigningRefusesUnsignedBadlySignedAndReplayedFrames) {
  const auto key = mav::SigningKey::from_passphrase("right");
  mav::Encoder good(1, 1), wrong(1, 1), plain(1, 1);
  good.enable_signing(key, 3);
  wrong.enable_signing(mav::SigningKey::from_passphrase("wrong"), 3);
  const Bytes signed1 = frame_of(mavlink_sample<mav::Heartbeat>(1), good);  // timestamp 1000
  const Bytes signed2 = frame_of(mavlink_sample<mav::Heartbeat>(2), good);  // timestamp 1001
  const Bytes bad = frame_of(mavlink_sample<mav::Heartbeat>(1), wrong);
  const Bytes unsigned_frame = frame_of(mavlink_sample<mav::Heartbeat>(1), plain);
  std::array<std::uint8_t, mav::kMaxFrameLength> v1{};
  const auto payload = mavlink_payload(mavlink_sample<mav::Heartbeat>(1));
  const std::size_t v1_length = mav::encode_frame_v1(mav::Heartbeat::kInfo, {0, 1, 1}, payload.data(), v1);
  const Bytes v1_frame(v1.begin(), v1.begin() + static_cast<std::ptrdiff_t>(v1_length));

  mav::Parser parser(mav::ParserConfig{.signing_key = key});
  const auto parsed = feed(parser, concat({signed1, unsigned_frame, v1_frame, bad, signed1, signed2, signed2}));
  EXPECT_EQ(parsed.raw, (std::vector<Bytes>{signed1, signed2}));
  EXPECT_EQ(parser.stats().unsigned_refused, 2u);  // the v2 and the v1 frame
  EXPECT_EQ(parser.stats().bad_signature, 1u);
  EXPECT_EQ(parser.stats().replayed, 2u);  // signed1 again, signed2 again
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);

  // Another link id is another stream: its own timestamps.
  mav::Encoder other_link(1, 1);
  other_link.enable_signing(key, 4);
  EXPECT_EQ(feed(parser, frame_of(mavlink_sample<mav::Heartbeat>(1), other_link)).ids.size(), 1u);

  // Without a key, signed frames are accepted (and marked), unsigned too.
  mav::Parser open;
  const auto accepted = feed(open, concat({signed1, unsigned_frame, bad}));
  EXPECT_EQ(accepted.ids.size(), 3u);
}

TEST(MavlinkParser, SignatureCutShortDoesNotSwallowTheNextFrame) {
  // The checksum does not cover the signature: a frame cut in its signature has a valid checksum,
  // and its claimed trailer runs into the next frame (the fuzz target's first finding).
  const auto key = mav::SigningKey::from_passphrase("right");
  mav::Encoder encoder(1, 1);
  encoder.enable_signing(key, 3);
  const Bytes cut_source = frame_of(mavlink_sample<mav::MessageInterval>(1), encoder);
  const Bytes cut(cut_source.begin(), cut_source.end() - 1);
  const Bytes next = frame_of(mavlink_sample<mav::Heartbeat>(2), encoder);
  mav::Parser parser(mav::ParserConfig{.signing_key = key});
  EXPECT_EQ(feed(parser, concat({cut, next})).raw, (std::vector<Bytes>{next}));
  EXPECT_EQ(parser.stats().truncated, 1u);
  EXPECT_EQ(parser.stats().bad_signature, 0u);
  // A wrong signature without a frame inside it is a bad signature.
  Bytes forged = frame_of(mavlink_sample<mav::Heartbeat>(3), encoder);
  forged.back() ^= 0x01;
  feed(parser, concat({forged, frame_of(mavlink_sample<mav::Heartbeat>(4), encoder)}));
  EXPECT_EQ(parser.stats().bad_signature, 1u);
  EXPECT_EQ(parser.stats().frames, 2u);
}

TEST(MavlinkParser, RefusedUnsignedFrameIsRescannedForTheFramesInsideIt) {
  // Garbage whose checksum matches by chance looks like an unsigned frame; refusing it must not
  // lose the signed frame it happens to cover (the fuzz target's second finding).
  const auto key = mav::SigningKey::from_passphrase("right");
  mav::Encoder encoder(1, 1);
  encoder.enable_signing(key, 3);
  const Bytes inner = frame_of(mavlink_sample<mav::Heartbeat>(1), encoder);
  Bytes outer = {mav::kStxV2, static_cast<std::uint8_t>(inner.size() + 4), 0, 0, 0, 9, 9, 0, 0, 0, 1, 2};
  outer.insert(outer.end(), inner.begin(), inner.end());
  outer.insert(outer.end(), {3, 4, 0, 0});
  fix_checksum(outer, mav::Heartbeat::kInfo.crc_extra);
  mav::Parser open;
  EXPECT_EQ(feed(open, outer).ids.size(), 1u);  // without a key, the outer frame is valid
  mav::Parser parser(mav::ParserConfig{.signing_key = key});
  EXPECT_EQ(feed(parser, outer).raw, (std::vector<Bytes>{inner}));
  EXPECT_EQ(parser.stats().unsigned_refused, 1u);
  EXPECT_EQ(parser.stats().refused_frames(), 1u);
}

TEST(MavlinkParser, SigningStreamsAreBounded) {
  const auto key = mav::SigningKey::from_passphrase("k");
  mav::Parser parser(mav::ParserConfig{.signing_key = key});
  for (std::size_t i = 0; i <= mav::kMaxSigningStreams; ++i) {
    mav::Encoder encoder(static_cast<std::uint8_t>(i + 1), 1);
    encoder.enable_signing(key, 0);
    feed(parser, frame_of(mav::Heartbeat{}, encoder));
  }
  EXPECT_EQ(parser.stats().frames, mav::kMaxSigningStreams);
  EXPECT_EQ(parser.stats().streams_full, 1u);
}

TEST(MavlinkParserProperty, RandomBytesNeverYieldABadChecksum) {
  std::mt19937 rng(1401);
  mav::Parser parser;
  std::uint64_t delivered = 0;
  for (int round = 0; round < 200; ++round) {
    Bytes bytes(1 + rng() % 4096);
    for (auto& b : bytes) {
      // Start bytes and small lengths often, so that headers of known ids do occur.
      const unsigned r = rng() % 16;
      b = r == 0 ? mav::kStxV2 : r == 1 ? mav::kStxV1 : static_cast<std::uint8_t>(rng());
    }
    const auto parsed = feed(parser, bytes, {1 + rng() % 300});
    for (const auto& f : parsed.raw) ASSERT_TRUE(checksum_valid(f));
    delivered += parsed.raw.size();
  }
  // A valid frame after all that is found.
  mav::Encoder encoder(7, 7);
  Bytes tail = frame_of(mavlink_sample<mav::Statustext>(9), encoder);
  tail.resize(tail.size() + mav::kMaxFrameLength, 0);
  const auto parsed = feed(parser, tail);
  ASSERT_FALSE(parsed.ids.empty());
  EXPECT_EQ(parsed.ids.back(), mav::Statustext::kInfo.id);
  EXPECT_LE(delivered, 2u);  // a random frame passing a 16-bit checksum is rare
}

TEST(MavlinkParserProperty, MutatedFramesNeverYieldABadChecksumAndTheNextValidFrameIsFound) {
  std::mt19937 rng(1402);
  mav::Encoder encoder(1, 1);
  const auto frames = every_message(encoder);
  for (int round = 0; round < 2000; ++round) {
    const Bytes original = concat(frames);
    Bytes stream = original;
    const int mutations = 1 + static_cast<int>(rng() % 8);
    for (int m = 0; m < mutations; ++m) {
      const std::size_t at = rng() % stream.size();
      switch (rng() % 4) {
        case 0: stream[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;      // bit flip
        case 1: stream[at] = static_cast<std::uint8_t>(rng()); break;                   // byte
        case 2: stream.erase(stream.begin() + static_cast<std::ptrdiff_t>(at)); break;  // deletion
        default: stream.insert(stream.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(rng()));
      }
    }
    const bool damaged = stream != original;
    mav::Encoder sentinel_encoder(99, 99);
    const Bytes sentinel = frame_of(mavlink_sample<mav::Timesync>(round), sentinel_encoder);
    stream.insert(stream.end(), sentinel.begin(), sentinel.end());
    stream.resize(stream.size() + mav::kMaxFrameLength, 0);
    mav::Parser parser;
    const auto parsed = feed(parser, stream, {1 + rng() % 64, 1 + rng() % 300});
    for (const auto& f : parsed.raw) ASSERT_TRUE(checksum_valid(f));
    ASSERT_FALSE(parsed.raw.empty());
    bool found = false;
    for (const auto& f : parsed.raw) found = found || f == sentinel;
    ASSERT_TRUE(found) << "round " << round;
    EXPECT_EQ(parser.stats().frames, parsed.raw.size());
    if (damaged) {
      EXPECT_GE(parser.stats().refused_frames() + parser.stats().garbage_bytes, 1u) << "round " << round;
    }
  }
}

TEST(MavlinkParserProperty, SplitReadsGiveTheSameFramesAndCounts) {
  std::mt19937 rng(1403);
  mav::Encoder encoder(1, 1);
  Bytes stream;
  for (int i = 0; i < 20; ++i) {
    Bytes part = concat(every_message(encoder, i));
    if (i % 3 == 0) part[rng() % part.size()] ^= 0x40;
    stream.insert(stream.end(), part.begin(), part.end());
    for (unsigned g = rng() % 5; g > 0; --g) stream.push_back(static_cast<std::uint8_t>(rng()));
  }
  mav::Parser whole;
  const auto reference = feed(whole, stream);
  for (int round = 0; round < 50; ++round) {
    std::vector<std::size_t> chunks;
    for (int i = 0; i < 32; ++i) chunks.push_back(1 + rng() % 200);
    mav::Parser split;
    const auto parsed = feed(split, stream, chunks);
    ASSERT_EQ(parsed.raw, reference.raw);
    EXPECT_EQ(split.stats().bad_crc, whole.stats().bad_crc);
    EXPECT_EQ(split.stats().truncated, whole.stats().truncated);
    EXPECT_EQ(split.stats().garbage_bytes, whole.stats().garbage_bytes);
    EXPECT_EQ(split.stats().unknown_message, whole.stats().unknown_message);
  }
}
