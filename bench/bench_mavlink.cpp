// MAVLink codec benchmarks (framework/src/mavlink/README.md): encoding the NMPC's setpoint, and the
// streaming parser on a telemetry stream of every message, read in 512-byte pieces as from a
// serial port. Frames per second are the items/s; the parse target is >= 1 M frames/s.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <string>
#include <vector>

#include "../tests/support/mavlink_samples.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4_link.hpp"
#include "osprey/transport/udp.hpp"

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

// ---- The px4 driver's command path (issue 14) ----------------------------------------------------

/// Controller output to UDP datagram sent: one VehicleAttitudeSetpoint through what the px4
/// driver's step does with it (poll the socket, frame conversion, SET_ATTITUDE_TARGET encoding,
/// sendto, the periodic part), on 127.0.0.1. Counters: the median and p99 of the per-command
/// latency [us] (target: median <= 50 us). The receiving socket is drained outside the timing.
void BM_Px4CommandLatency(benchmark::State& state) {
  osprey::transport::UdpTransport sink("udp://127.0.0.1:0");
  osprey::transport::UdpTransport driver("udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(sink.local_port()));
  mav::px4::Link link(driver, mav::px4::LinkConfig{});
  osprey::msg::VehicleAttitudeSetpoint sp;
  sp.orientation = Eigen::Vector4d(0.9238795, 0.0, 0.0, 0.3826834);
  sp.body_rates = Eigen::Vector3d(0.1, -0.2, 0.05);
  sp.thrust = 0.45;
  std::vector<double> latencies;
  latencies.reserve(1 << 20);
  std::array<std::uint8_t, 2048> drain{};
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const osprey::Time now = std::chrono::duration_cast<std::chrono::nanoseconds>(t0 - start).count();
    link.poll(now);
    link.send_setpoint(sp, now);
    link.update(now);
    const auto t1 = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(seconds);
    if (latencies.size() < latencies.capacity()) latencies.push_back(seconds * 1e6);
    while (sink.read(drain) > 0) {}
  }
  if (latencies.empty()) return;
  std::sort(latencies.begin(), latencies.end());
  state.counters["median_us"] = latencies[latencies.size() / 2];
  state.counters["p99_us"] = latencies[std::min(latencies.size() - 1, latencies.size() * 99 / 100)];
  state.counters["sent"] = static_cast<double>(link.stats().setpoints_sent);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_Px4CommandLatency)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
