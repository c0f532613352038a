// DDS benchmarks (docs/dds.md, bench/README.md): round trip and throughput between two osprey
// processes on the loopback config, and ddsperf's ping-pong on the same machine and config for
// reference. Each benchmark starts its own far end (`osprey dds-echo`, or ddsperf pong).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <optional>
#include <thread>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "../tests/dds/child_process.hpp"
#include "osprey/framework/dds/message_endpoint.hpp"
#include "osprey/framework/dds/network_config.hpp"
#include "osprey/messages/state.hpp"

namespace {

using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;
using osprey::test::ChildProcess;

constexpr std::uint32_t kBenchDomain = 141;
constexpr std::uint32_t kDdsperfDomain = 142;

std::string topic(const std::string& name) { return "osprey_bench/" + std::to_string(::getpid()) + "/" + name; }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

/// This process and an `osprey dds-echo` that writes every message of `type` back. With
/// `listener`, replies are taken and timestamped on Cyclone's receive thread (as ddsperf's ping
/// does) and receive_listened() waits for that; otherwise receive() waits on a waitset.
struct EchoPair {
  std::unique_ptr<ChildProcess> echo;
  osprey::dds::Participant participant{kBenchDomain};
  std::unique_ptr<osprey::dds::MessageWriter> writer;
  std::unique_ptr<osprey::dds::MessageReader> reader;
  std::atomic<bool> listening{false};
  std::atomic<std::uint64_t> replies{0};
  std::atomic<std::int64_t> last_reply_ns{0};

  EchoPair(const std::string& name, std::string_view type, std::int32_t history, bool listener = false) {
    const std::string ping = topic(name + "_ping"), pong = topic(name + "_pong");
    echo = std::make_unique<ChildProcess>(std::vector<std::string>{
        OSPREY_CLI, "dds-echo", "--domain", std::to_string(kBenchDomain), "--in", ping, "--out", pong, "--type",
        std::string(type), "--idle-timeout", "60", "--history", std::to_string(history)});
    if (echo->read_line(10s).value_or("") != "ready") throw std::runtime_error("osprey dds-echo did not start");
    osprey::dds::QosSpec qos;
    qos.history_depth = history;
    writer = std::make_unique<osprey::dds::MessageWriter>(participant, ping, type, qos);
    if (listener) {
      reader = std::make_unique<osprey::dds::MessageReader>(participant, pong, type, qos, osprey::dds::IncompatibleQosHandler{},
                                                            [this] { on_reply(); });
      listening.store(true);
    } else {
      reader = std::make_unique<osprey::dds::MessageReader>(participant, pong, type, qos);
    }
    if (!writer->writer().wait_for_readers(1, 10s) || !reader->reader().wait_for_writers(1, 10s))
      throw std::runtime_error("osprey dds-echo was not discovered");
  }
  void on_reply() {
    if (!listening.load(std::memory_order_acquire)) return;
    const std::size_t n = reader->take([](std::shared_ptr<const void>) {});
    if (n == 0) return;
    last_reply_ns.store(SteadyClock::now().time_since_epoch().count(), std::memory_order_relaxed);
    replies.fetch_add(n, std::memory_order_release);
  }
  /// Waits until the listener has taken more than `seen` replies; the receive time, or nullopt.
  std::optional<SteadyClock::time_point> receive_listened(std::uint64_t seen, std::chrono::milliseconds timeout) {
    // Spins with yield: a sleeping thread lets the cores idle, and their wake-up adds to the
    // receive path (measured here: p50 26 us blocking on a condition variable against 21 us).
    const auto until = SteadyClock::now() + timeout;
    while (replies.load(std::memory_order_acquire) <= seen) {
      if (SteadyClock::now() >= until) return std::nullopt;
      std::this_thread::yield();
    }
    return SteadyClock::time_point(SteadyClock::duration(last_reply_ns.load(std::memory_order_relaxed)));
  }
  ~EchoPair() {
    listening.store(false);
    reader.reset();
  }
  /// Waits for the next echoed message; false on timeout.
  std::size_t receive(std::chrono::milliseconds timeout) {
    std::size_t n = 0;
    const auto until = SteadyClock::now() + timeout;
    while (n == 0 && SteadyClock::now() < until) {
      reader->wait(timeout);
      n = reader->take([](std::shared_ptr<const void>) {});
    }
    return n;
  }
};

// A state message of the paper's vehicle with a 2-joint arm: x has 13 + 2 * 2 = 17 values.
void BM_DdsRoundTrip_state(benchmark::State& state) {
  try {
    // The reply is timestamped on the receive thread that takes it (ddsperf's ping measures the
    // same way: write, then its listener's time of the pong), not after a waitset wake-up.
    EchoPair pair("state", osprey::msg::MultibodyState::kTypeName, 1, true);
    osprey::msg::MultibodyState m;
    m.x = Eigen::VectorXd::LinSpaced(17, 0.0, 1.0);
    for (int i = 0; i < 100; ++i) {  // warm up
      const std::uint64_t seen = pair.replies.load();
      pair.writer->write(&m);
      pair.receive_listened(seen, 1000ms);
    }
    std::vector<double> rtt_us;
    rtt_us.reserve(1 << 20);
    for (auto _ : state) {
      ++m.stamp;
      const std::uint64_t seen = pair.replies.load();
      const auto t0 = SteadyClock::now();
      pair.writer->write(&m);
      const auto t1 = pair.receive_listened(seen, 1000ms);
      if (!t1) {
        state.SkipWithError("no reply within 1 s");
        break;
      }
      const double s = std::chrono::duration<double>(*t1 - t0).count();
      state.SetIterationTime(s);
      rtt_us.push_back(s * 1e6);
    }
    state.counters["rtt_p50_us"] = percentile(rtt_us, 0.5);
    state.counters["rtt_p90_us"] = percentile(rtt_us, 0.9);
    state.counters["rtt_p99_us"] = percentile(rtt_us, 0.99);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_DdsRoundTrip_state)->Name("BM_DdsRoundTrip/state")->UseManualTime()->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0);

// Reference trajectories (N = 100 stages of the 17-value state, 6 controls: 1717 + 600 doubles,
// 18.5 kB) through `osprey dds-echo` and back, reliable keep-all, up to 4 in flight (with 8, the echo's writer hit its 100 ms blocking time here).
void BM_DdsThroughput_reference_N100(benchmark::State& state) {
  try {
    EchoPair pair("reference", osprey::msg::ReferenceTrajectory::kTypeName, 0);
    osprey::msg::ReferenceTrajectory r;
    r.nx = 17;
    r.nu = 6;
    r.dt = 0.02;
    r.states = Eigen::VectorXd::LinSpaced(17 * 101, 0.0, 1.0);
    r.controls = Eigen::VectorXd::Constant(6 * 100, 4e4);
    constexpr std::size_t kWindow = 4;
    std::size_t in_flight = 0, received = 0;
    for (auto _ : state) {
      ++r.sequence;
      pair.writer->write(&r);
      ++in_flight;
      while (in_flight >= kWindow) {
        const std::size_t n = pair.receive(2000ms);
        if (n == 0) {
          state.SkipWithError("no reply within 2 s");
          return;
        }
        in_flight -= std::min(n, in_flight);
        received += n;
      }
    }
    while (in_flight > 0) {
      const std::size_t n = pair.receive(2000ms);
      if (n == 0) break;
      in_flight -= std::min(n, in_flight);
      received += n;
    }
    const auto bytes = static_cast<std::int64_t>((r.states.size() + r.controls.size()) * sizeof(double));
    state.SetItemsProcessed(static_cast<std::int64_t>(received));
    state.SetBytesProcessed(static_cast<std::int64_t>(received) * bytes);
    state.counters["states_per_s"] = benchmark::Counter(static_cast<double>(received) * 101, benchmark::Counter::kIsRate);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_DdsThroughput_reference_N100)->Name("BM_DdsThroughput/reference_N100")->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0)->UseRealTime();

/// Median of the "50%" figures of ddsperf ping's per-second lines ("... 50% 16.074us ...").
double ddsperf_median_us(const std::string& output) {
  std::vector<double> p50;
  std::size_t at = 0;
  while ((at = output.find(" 50% ", at)) != std::string::npos) {
    at += 5;
    p50.push_back(std::strtod(output.c_str() + at, nullptr));
  }
  return percentile(p50, 0.5);
}

// ddsperf ping-pong between two ddsperf processes, given osprey's loopback config through
// CYCLONEDDS_URI, payload 152 bytes (about the CDR size of the state message above). The time is
// ddsperf's own median round trip; one iteration runs ddsperf for 4 s.
void BM_DdsperfRoundTrip_size152(benchmark::State& state) {
  const std::string uri = "CYCLONEDDS_URI=" + osprey::dds::to_cyclone_xml(osprey::dds::loopback_config());
  const std::string domain = std::to_string(kDdsperfDomain);
  if (access("/usr/bin/ddsperf", X_OK) != 0) {
    state.SkipWithError("/usr/bin/ddsperf not installed (Debian cyclonedds-tools)");
    return;
  }
  for (auto _ : state) {
    ChildProcess pong({"/usr/bin/ddsperf", "-i", domain, "-D", "8", "pong"}, {uri});
    std::this_thread::sleep_for(300ms);
    ChildProcess ping({"/usr/bin/ddsperf", "-i", domain, "-D", "4", "ping", "size", "152"}, {uri});
    const std::string out = ping.read_all(20s);
    const double median = ddsperf_median_us(out);
    if (median <= 0) {
      state.SkipWithError("no round trip figures from ddsperf");
      break;
    }
    state.SetIterationTime(median * 1e-6);
    state.counters["ddsperf_rtt_p50_us"] = median;
  }
}
BENCHMARK(BM_DdsperfRoundTrip_size152)->Name("BM_DdsperfRoundTrip/size152")->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
