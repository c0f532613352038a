#include <algorithm>
#include <mutex>
#include <thread>

#include "executors.hpp"

namespace osprey::run {
namespace {

class RealTimeExecutor {
 public:
  RealTimeExecutor(NodeSet& nodes, Shared& shared, Time end)
      : nodes_(nodes), shared_(shared), end_(end), start_(shared.start), start_now_(shared.now()) {}

  RunResult run(const ValidatedGraph& graph) {
    std::vector<std::thread> threads;
    for (int index : graph.step_order) threads.emplace_back([this, index] { node_loop(nodes_.at(index)); });
    for (auto& th : threads) th.join();
    const Time stopped_at = shared_.now();
    result_.sim_time_s = to_seconds(std::min(stopped_at, end_));
    if (result_.success) {
      std::lock_guard lock(shared_.mutex);
      if (shared_.stop.load()) {
        result_.success = shared_.stop_success;
        result_.stop_reason = shared_.stop_reason;
      } else {
        result_.stop_reason = "duration reached";
      }
    }
    return result_;
  }

 private:
  /// One node's thread: released every period on the steady clock until the end or a stop.
  void node_loop(Node& n) {
    const Time period = n.resolved->period;
    // The first release at or after the clock's current time (a process that adopted another's
    // clock starts late).
    std::uint64_t k = start_now_ > period ? static_cast<std::uint64_t>(start_now_ / period) : 0;
    while (!shared_.stop.load()) {
      const Time release = n.resolved->release_time(k);
      if (release >= end_) break;
      const auto release_time = start_ + std::chrono::nanoseconds(release);
      std::this_thread::sleep_until(release_time);
      if (shared_.stop.load()) break;
      const auto begin = SteadyClock::now();
      if (!step(n)) break;
      const auto finish = SteadyClock::now();
      ++n.stats.steps;
      n.total_step_s += std::chrono::duration<double>(finish - begin).count();
      n.stats.worst_latency_s =
          std::max(n.stats.worst_latency_s, std::chrono::duration<double>(finish - release_time).count());
      k = next_release(n, k, finish);
    }
  }

  bool step(Node& n) {
    try {
      const Time t = shared_.now();
      if (n.faults) n.faults->before_step(t);  // real time: a stall blocks here
      n.component->step(shared_.now());
      if (n.faults) n.faults->after_step(shared_.now());
      return true;
    } catch (const std::exception& e) {
      std::lock_guard lock(failure_mutex_);
      if (result_.success) {
        result_.success = false;
        result_.failed_node = n.resolved->spec->name;
        result_.stop_reason =
            describe(n) + " failed at t=" + std::to_string(to_seconds(shared_.now())) + " s: " + e.what();
      }
      shared_.request_stop(false, result_.stop_reason);
      return false;
    }
  }

  /// Skips releases that already passed; each skipped period is an overrun.
  std::uint64_t next_release(Node& n, std::uint64_t k, SteadyClock::time_point finish) {
    const Time elapsed = std::chrono::duration_cast<std::chrono::nanoseconds>(finish - start_).count();
    std::uint64_t next = k + 1;
    if (elapsed >= n.resolved->release_time(next)) {
      const auto late_to = static_cast<std::uint64_t>(elapsed / n.resolved->period) + 1;
      n.stats.overruns += late_to - next;
      next = late_to;
    }
    return next;
  }

  NodeSet& nodes_;
  Shared& shared_;
  const Time end_;
  const SteadyClock::time_point start_;
  const Time start_now_;
  std::mutex failure_mutex_;
  RunResult result_;
};

}  // namespace

RunResult run_real_time(const ValidatedGraph& graph, NodeSet& nodes, Shared& shared, Time end) {
  return RealTimeExecutor(nodes, shared, end).run(graph);
}

}  // namespace osprey::run
