// MAVLink codec benchmarks (framework/src/mavlink/README.md): encoding the NMPC's setpoint, and the
// streaming parser on a telemetry stream of every message, read in 512-byte pieces as from a
// serial port. Frames per second are the items/s; the parse target is >= 1 M frames/s.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "../tests/support/mavlink_samples.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"

namespace {

namespace mav = osprey::mavlink;

void BM_MavlinkEncode(benchmark::State& state, bool sign) {
  mav::Encoder encoder(1, 191);
  if (sign) encoder.enable_signing(mav::SigningKey::from_passphrase("bench"), 1);
  mav::SetAttitudeTarget sp = osprey::test::mavlink_sample<mav::SetAttitudeTarget>(1);
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  std::size_t bytes = 0;
  for (auto _ : state) {
    ++sp.time_boot_ms;
    bytes += encoder.encode(sp, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK_CAPTURE(BM_MavlinkEncode, set_attitude_target, false);
BENCHMARK_CAPTURE(BM_MavlinkEncode, set_attitude_target_signed, true);

/// 64 rounds of one frame of every message (1024 frames, about 100 kB).
std::vector<std::uint8_t> telemetry_stream(bool sign, const mav::SigningKey& key) {
  mav::Encoder encoder(1, 1);
  if (sign) encoder.enable_signing(key, 1);
  std::vector<std::uint8_t> stream;
  std::uint64_t timestamp = 0;
  for (int round = 0; round < 64; ++round) {
    mav::for_each_message_type([&]<class M>() {
      std::array<std::uint8_t, mav::kMaxFrameLength> out{};
      const std::size_t n = encoder.encode_at(osprey::test::mavlink_sample<M>(round), out, ++timestamp);
      stream.insert(stream.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
    });
  }
  return stream;
}

void BM_MavlinkParse(benchmark::State& state, bool sign) {
  const auto key = mav::SigningKey::from_passphrase("bench");
  const auto stream = telemetry_stream(sign, key);
  std::int64_t frames = 0;
  for (auto _ : state) {
    // A fresh parser per pass: a signed stream's timestamps start again (no replay refusals).
    mav::ParserConfig config;
    if (sign) config.signing_key = key;
    mav::Parser parser(config);
    for (std::size_t at = 0; at < stream.size(); at += 512) {
      std::span<const std::uint8_t> chunk(stream.data() + at, std::min<std::size_t>(512, stream.size() - at));
      while (const mav::Frame* f = parser.next(chunk)) {
        benchmark::DoNotOptimize(f->payload.data());
        ++frames;
      }
    }
    if (parser.stats().frames != 1024) state.SkipWithError("the parser lost frames");
  }
  state.SetItemsProcessed(frames);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
}
BENCHMARK_CAPTURE(BM_MavlinkParse, stream, false);
BENCHMARK_CAPTURE(BM_MavlinkParse, stream_signed, true);

}  // namespace
