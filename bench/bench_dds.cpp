// DDS benchmarks (docs/dds.md, bench/README.md): round trip and throughput between two osprey
// processes on the loopback config, and ddsperf's ping-pong on the same machine and config for
// reference. Each benchmark starts its own far end (`osprey dds-echo`, or ddsperf pong).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "../tests/dds/child_process.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/dds/network_config.hpp"
#include "osprey/dds/security.hpp"
#include "osprey/messages/state.hpp"

namespace {

using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;
using osprey::test::ChildProcess;

constexpr std::uint32_t kBenchDomain = 141;
constexpr std::uint32_t kDdsperfDomain = 142;
constexpr std::uint32_t kSecuredDomain = 143;

std::string topic(const std::string& name) { return "osprey_bench/" + std::to_string(::getpid()) + "/" + name; }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

/// DDS Security files for the secured round trip (docs/security.md): identities `bench` and `echo`
/// that may write and read any topic of kSecuredDomain, made once per run by `scripts/osprey-dev
/// certs` in a temp dir (removed at exit). Empty on failure.
const std::string& security_dir() {
  struct Dir {
    std::string path;
    Dir() {
      char name[] = "/tmp/osprey_bench_certs_XXXXXX";
      if (!mkdtemp(name)) return;
      const std::string cmd = std::string("env OSPREY_CLI=") + OSPREY_CLI + " OSPREY_DDS_TEST_SECURITY=" + name +
                              " OSPREY_DDS_TEST_DOMAIN=" + std::to_string(kSecuredDomain) + " " + OSPREY_SOURCE_DIR +
                              "/scripts/osprey-dev certs " + OSPREY_SOURCE_DIR +
                              "/tests/dds/graphs/secure_two_process.yaml " + name +
                              " --days 1 --wildcard bench --wildcard echo >/dev/null 2>&1";
      if (std::system(cmd.c_str()) == 0) path = name;
    }
    ~Dir() {
      if (!path.empty()) std::filesystem::remove_all(path);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// The bench's network config: loopback, secured as identity `bench` when `secured`.
osprey::dds::NetworkConfig bench_config(bool secured) {
  osprey::dds::NetworkConfig c = osprey::dds::loopback_config();
  if (secured) {
    if (security_dir().empty()) throw std::runtime_error("scripts/osprey-dev certs failed (is openssl installed?)");
    c.security = osprey::dds::identity_files(security_dir(), "bench");
  }
  return c;
}

/// This process and an `osprey dds-echo` that writes every message of `type` back. With
/// `listener`, replies are taken and timestamped on Cyclone's receive thread (as ddsperf's ping
/// does) and handed to on_reply_at; otherwise receive() waits on a waitset.
struct EchoPair {
  std::unique_ptr<ChildProcess> echo;
  osprey::dds::Participant participant;
  std::unique_ptr<osprey::dds::MessageWriter> writer;
  std::unique_ptr<osprey::dds::MessageReader> reader;
  std::atomic<bool> listening{false};
  std::atomic<std::uint64_t> replies{0};

  /// `secured`: both ends under DDS Security (identities `bench` and `echo`, domain kSecuredDomain).
  EchoPair(const std::string& name, std::string_view type, std::int32_t history, bool listener = false,
           bool secure = false)
      : participant(secure ? kSecuredDomain : kBenchDomain, bench_config(secure)) {
    const std::string ping = topic(name + "_ping"), pong = topic(name + "_pong");
    std::vector<std::string> argv = {OSPREY_CLI,       "dds-echo",
                                     "--domain",       std::to_string(secure ? kSecuredDomain : kBenchDomain),
                                     "--in",           ping,
                                     "--out",          pong,
                                     "--type",         std::string(type),
                                     "--idle-timeout", "60",
                                     "--history",      std::to_string(history)};
    if (secure) {
      argv.push_back("--identity");
      argv.push_back(security_dir() + "/echo");
    }
    echo = std::make_unique<ChildProcess>(argv);
    if (echo->read_line(10s).value_or("") != "ready") throw std::runtime_error("osprey dds-echo did not start");
    osprey::dds::QosSpec qos;
    qos.history_depth = history;
    writer = std::make_unique<osprey::dds::MessageWriter>(participant, ping, type, qos);
    if (listener) {
      reader = std::make_unique<osprey::dds::MessageReader>(
          participant, pong, type, qos, osprey::dds::IncompatibleQosHandler{},
          [this](std::shared_ptr<const void> m) { on_reply(m.get()); });
      listening.store(true);
    } else {
      reader = std::make_unique<osprey::dds::MessageReader>(participant, pong, type, qos);
    }
    if (!writer->writer().wait_for_readers(1, 10s) || !reader->reader().wait_for_writers(1, 10s))
      throw std::runtime_error("osprey dds-echo was not discovered");
  }
  /// Set before replies are expected: called on the receive thread with the time each reply was
  /// taken and the reply (a message of `type`). Whoever sets it stops the listener
  /// (stop_listening()) before it goes.
  std::function<void(SteadyClock::time_point, const void* reply)> on_reply_at;
  void on_reply(const void* reply) {
    if (!listening.load(std::memory_order_acquire)) return;
    const auto t1 = SteadyClock::now();
    replies.fetch_add(1, std::memory_order_release);
    if (on_reply_at) on_reply_at(t1, reply);
  }
  /// No listener call after this returns (deleting the reader waits for one in progress).
  void stop_listening() {
    listening.store(false);
    reader.reset();
  }
  ~EchoPair() { stop_listening(); }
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

/// Ping-pong driven from the reply listener, as ddsperf's ping does: Cyclone's receive thread
/// takes the reply, timestamps it, and writes the next ping itself, so a round trip involves only
/// the two processes' receive threads (no wake-up of another thread on the path). The benchmark
/// thread asks for a batch of round trips and sleeps until the listener has done them.
struct ListenerPing {
  EchoPair& pair;
  osprey::msg::MultibodyState message;
  std::mutex mutex;
  std::condition_variable done;
  std::vector<double> rtt_us;  // written by the listener while a batch runs
  std::size_t wanted = 0;
  SteadyClock::time_point t0;

  explicit ListenerPing(EchoPair& p) : pair(p) {
    message.x = Eigen::VectorXd::LinSpaced(17, 0.0, 1.0);
    rtt_us.reserve(1 << 20);
  }
  /// Called on the reply listener after each reply (EchoPair::on_reply). Only the reply to the
  /// ping in flight counts: a late reply to an earlier (timed-out) ping must not start a second
  /// chain of pings, which would measure from the other chain's send time.
  void on_reply(SteadyClock::time_point t1, osprey::Time stamp) {
    std::unique_lock lock(mutex);
    if (stamp != message.stamp || rtt_us.size() >= wanted) return;
    rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (rtt_us.size() < wanted) {
      send_locked();
    } else {
      lock.unlock();
      done.notify_one();
    }
  }
  void send_locked() {
    ++message.stamp;
    t0 = SteadyClock::now();
    pair.writer->write(&message);
  }
  /// Runs `n` more round trips; false if a reply did not come within `timeout`.
  bool run(std::size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex);
    wanted = rtt_us.size() + n;
    send_locked();
    return done.wait_for(lock, timeout, [&] { return rtt_us.size() >= wanted; });
  }
};

// A state message of the paper's vehicle with a 2-joint arm: x has 13 + 2 * 2 = 17 values. One
// iteration is a batch of 100 round trips (its time is theirs: divide by 100), and the counters
// are the percentiles over every round trip.
void round_trip_state(benchmark::State& state, bool secured) {
  try {
    EchoPair pair(secured ? "state_secured" : "state", osprey::msg::MultibodyState::kTypeName, 1, true, secured);
    ListenerPing ping(pair);
    // Stops the listener before `ping` goes, on every exit path (it calls into `ping`).
    struct StopListening {
      EchoPair& pair;
      ~StopListening() { pair.stop_listening(); }
    } stop_listening{pair};
    pair.on_reply_at = [&ping](SteadyClock::time_point t1, const void* reply) {
      ping.on_reply(t1, static_cast<const osprey::msg::MultibodyState*>(reply)->stamp);
    };
    constexpr std::size_t kBatch = 100;
    // Warm-up: the echo's writer may match this reader a little after discovery said ready (a
    // reply to nobody is gone: volatile), so retry single pings until one comes back.
    int tries = 0;
    while (!ping.run(1, 200ms))
      if (++tries == 50) throw std::runtime_error("no reply to 50 pings (warm-up)");
    if (!ping.run(kBatch, 2000ms)) throw std::runtime_error("no reply within 2 s (warm-up)");
    std::size_t from = 0;
    {
      std::lock_guard lock(ping.mutex);
      ping.rtt_us.clear();
      ping.wanted = 0;
    }
    for (auto _ : state) {
      if (!ping.run(kBatch, 2000ms)) {
        state.SkipWithError("no reply within 2 s");
        break;
      }
      std::lock_guard lock(ping.mutex);
      double sum = 0;
      for (std::size_t i = from; i < ping.rtt_us.size(); ++i) sum += ping.rtt_us[i];
      state.SetIterationTime(1e-6 * sum);
      from = ping.rtt_us.size();
    }
    pair.stop_listening();  // the percentiles below read rtt_us without a writer
    std::lock_guard lock(ping.mutex);
    state.counters["rtt_p50_us"] = percentile(ping.rtt_us, 0.5);
    state.counters["rtt_p90_us"] = percentile(ping.rtt_us, 0.9);
    state.counters["rtt_p99_us"] = percentile(ping.rtt_us, 0.99);
    state.counters["round_trips"] = static_cast<double>(ping.rtt_us.size());
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
void BM_DdsRoundTrip_state(benchmark::State& state) { round_trip_state(state, false); }
BENCHMARK(BM_DdsRoundTrip_state)
    ->Name("BM_DdsRoundTrip/state")
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0);

// The same under DDS Security (docs/security.md): both participants authenticated, the governance
// of secure_two_process.yaml (discovery, liveliness and data encrypted, RTPS messages signed).
void BM_DdsRoundTrip_state_secured(benchmark::State& state) { round_trip_state(state, true); }
BENCHMARK(BM_DdsRoundTrip_state_secured)
    ->Name("BM_DdsRoundTrip/state_secured")
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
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
    state.counters["states_per_s"] =
        benchmark::Counter(static_cast<double>(received) * 101, benchmark::Counter::kIsRate);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_DdsThroughput_reference_N100)
    ->Name("BM_DdsThroughput/reference_N100")
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0)
    ->UseRealTime();

/// Median of the "50%" figures of ddsperf ping's per-second lines ("... 50% 16.074us ..."). These
/// are half round trips: ddsperf's ping records (time the pong was taken - its ping's source
/// timestamp) / 2 (process_pong in its ddsperf.c).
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
// CYCLONEDDS_URI, payload 152 bytes (about the CDR size of the state message above). ddsperf
// prints half round trips; the time and ddsperf_rtt_p50_us are twice its median "50%" figure, the
// round trip. One iteration runs ddsperf for 4 s.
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
    const double half = ddsperf_median_us(out);
    if (half <= 0) {
      state.SkipWithError("no round trip figures from ddsperf");
      break;
    }
    state.SetIterationTime(2.0 * half * 1e-6);
    state.counters["ddsperf_rtt_p50_us"] = 2.0 * half;  // the round trip, as BM_DdsRoundTrip's rtt_p50_us
    state.counters["ddsperf_printed_p50_us"] = half;    // what ddsperf prints: half of it
  }
}
BENCHMARK(BM_DdsperfRoundTrip_size152)
    ->Name("BM_DdsperfRoundTrip/size152")
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
