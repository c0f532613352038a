// Recording benchmarks (docs/recording.md): the recorder writing MultibodyState messages as CSV and
// as MCAP (JSON messages in zstd or lz4 chunks), and what a publishing node pays per message in
// each format. What each measures: bench/README.md.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "osprey/core/recorder.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/port.hpp"

namespace {
namespace fs = std::filesystem;
using namespace osprey;

struct Owner : PortOwner {};

/// A state like the main job's truth state (13 + 2 * 2 values), changing smoothly.
std::shared_ptr<const msg::MultibodyState> state_at(int k) {
  auto m = std::make_shared<msg::MultibodyState>();
  m->stamp = static_cast<Time>(k) * 2'000'000;
  m->x.resize(17);
  const double t = k * 0.002;
  for (int i = 0; i < 17; ++i) m->x[i] = std::sin(t * (1 + 0.1 * i)) * (1 + i) + 1e-7 * std::cos(977.0 * t * i);
  return m;
}

enum class Format { csv, mcap_zstd, mcap_lz4 };

fs::path bench_dir(const char* stem) {
  return fs::temp_directory_path() / (std::string(stem) + "_" + std::to_string(::getpid()));
}

/// Messages per second through the whole recorder: the tap's CSV row, the writer's files (CSV),
/// or its JSON messages, chunks, compression and the MCAP file. The writer runs on this thread
/// (flush() every 1000 messages, close() at the end), so the CPU time is all of it.
void write_state(benchmark::State& state, Format format) {
  constexpr int kMessages = 20000;
  std::vector<std::shared_ptr<const msg::MultibodyState>> messages;
  for (int k = 0; k < kMessages; ++k) messages.push_back(state_at(k));
  const fs::path dir = bench_dir("osprey_bench_mcap");
  std::uintmax_t bytes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(dir);
    fs::create_directories(dir);
    RecorderOptions o;
    o.flush_period = std::chrono::hours(1);
    o.sync_period = std::chrono::milliseconds(0);
    if (format != Format::csv) {
      o.csv = false;
      o.mcap_file = dir / "log.mcap";
      o.mcap_compression = format == Format::mcap_zstd ? mcap::Compression::zstd : mcap::Compression::lz4;
    }
    Owner owner;
    OutputPort<msg::MultibodyState> out(owner, "truth_state");
    auto recorder = std::make_unique<Recorder>(dir / "log", o);
    recorder->add(out, "plant.truth_state");
    state.ResumeTiming();
    for (int k = 0; k < kMessages; ++k) {
      out.publish(messages[static_cast<std::size_t>(k)]);
      if (k % 1000 == 999) recorder->flush();
    }
    const RecorderStatus s = recorder->close();
    state.PauseTiming();
    if (!s.complete() || s.rows_written != kMessages) state.SkipWithError("the recorder lost rows");
    bytes = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file()) bytes += e.file_size();
    recorder.reset();
    state.ResumeTiming();
  }
  fs::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * kMessages);
  state.counters["bytes_per_message"] = static_cast<double>(bytes) / kMessages;
}

/// What the publishing node pays per message: OutputPort::publish with the recorder's tap (the
/// CSV row into the topic's buffer, the same in every format), the writer thread running on its
/// period as in a run. One message every 20 us (50 000 a second, about the main job's rate in sim
/// time, which the writer keeps up with in both formats); only the publish is timed (manual time).
/// Counters: median_ns and p99_ns of a publish (the mean also counts the publishes that the
/// scheduler interrupted, more often while the writer thread works on the other core).
void publish_cost(benchmark::State& state, Format format) {
  std::vector<std::shared_ptr<const msg::MultibodyState>> messages;
  for (int k = 0; k < 4096; ++k) messages.push_back(state_at(k));
  const fs::path dir = bench_dir("osprey_bench_publish");
  fs::remove_all(dir);
  fs::create_directories(dir);
  RecorderOptions o;
  if (format != Format::csv) {
    o.csv = false;
    o.mcap_file = dir / "log.mcap";
  }
  std::uint64_t lost = 0;
  std::vector<double> ns;
  ns.reserve(static_cast<std::size_t>(state.max_iterations));
  {
    Owner owner;
    OutputPort<msg::MultibodyState> out(owner, "truth_state");
    Recorder recorder(dir / "log", o);
    recorder.add(out, "plant.truth_state");
    std::size_t k = 0;
    auto next = std::chrono::steady_clock::now();
    for (auto _ : state) {
      while (std::chrono::steady_clock::now() < next) {}
      const auto begin = std::chrono::steady_clock::now();
      out.publish(messages[k++ & 4095]);
      const auto end = std::chrono::steady_clock::now();
      state.SetIterationTime(std::chrono::duration<double>(end - begin).count());
      ns.push_back(std::chrono::duration<double, std::nano>(end - begin).count());
      next = begin + std::chrono::microseconds(20);
    }
    lost = recorder.close().rows_lost();
  }
  fs::remove_all(dir);
  if (lost > 0) state.SkipWithError("the recorder's writer fell behind");
  state.SetItemsProcessed(state.iterations());
  if (!ns.empty()) {
    std::sort(ns.begin(), ns.end());
    state.counters["median_ns"] = ns[ns.size() / 2];
    state.counters["p99_ns"] = ns[ns.size() * 99 / 100];
  }
}

}  // namespace

BENCHMARK_CAPTURE(write_state, csv, Format::csv)->Name("BM_CsvWrite/state")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_state, zstd, Format::mcap_zstd)->Name("BM_McapWrite/state")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_state, lz4, Format::mcap_lz4)->Name("BM_McapWrite/state_lz4")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(publish_cost, csv, Format::csv)
    ->Name("BM_RecordedPublish/csv")
    ->UseManualTime()
    ->Iterations(50000)
    ->Unit(benchmark::kNanosecond);
BENCHMARK_CAPTURE(publish_cost, mcap, Format::mcap_zstd)
    ->Name("BM_RecordedPublish/mcap")
    ->UseManualTime()
    ->Iterations(50000)
    ->Unit(benchmark::kNanosecond);
