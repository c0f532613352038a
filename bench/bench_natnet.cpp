// The NatNet codec (framework/src/natnet/README.md): `BM_NatNetParse/frame`, one Parser::parse of a
// NatNet 4.1 FRAMEOFDATA as Motive streams it with a vehicle and an object tracked: 2 rigid bodies,
// a marker set of 8 markers, 4 unlabeled markers and 8 labeled markers (skipped by their sizes),
// the suffix; then both bodies converted to osprey's z-up world (what the driver does per frame).
#include <benchmark/benchmark.h>

#include <vector>

#include "osprey/natnet/protocol.hpp"
#include "osprey/natnet/up_axis.hpp"

namespace {

namespace nn = osprey::natnet;

void BM_NatNetParse(benchmark::State& state) {
  const nn::Version v{4, 1, 0, 0};
  nn::Frame f;
  f.frame_number = 1000;
  f.rigid_bodies_kept = 2;
  f.rigid_bodies[0] = {1, {0.5f, 1.0f, -2.0f}, {0.0f, 0.7071068f, 0.0f, 0.7071068f}, 0.0003f, 1};
  f.rigid_bodies[1] = {2, {3.0f, 0.1f, 1.0f}, {0.1f, 0.0f, 0.0f, 0.9949874f}, 0.0004f, 1};
  f.mid_exposure = 1'000'000;
  f.data_received = 1'020'000;
  f.transmit = 1'050'000;
  f.has_eod = true;
  std::vector<std::uint8_t> bytes(nn::kMaxPacketSize);
  bytes.resize(nn::encode_frame(bytes, f, v, {8, 4, 8}));
  nn::Parser parser;
  parser.set_version(v);
  for (auto _ : state) {
    if (parser.parse(bytes) != nn::Kind::Frame) state.SkipWithError("frame refused");
    for (const nn::RigidBody& b : parser.frame().bodies()) {
      const nn::WorldPose w = nn::to_world(nn::UpAxis::Y, b);
      benchmark::DoNotOptimize(w);
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["frame_bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_NatNetParse)->Name("BM_NatNetParse/frame");

}  // namespace
