// What several benchmark files share: the thread's CPU clock and wall-clock intervals, for the
// benchmarks that report both (a solve's CPU time next to its wall time).
#pragma once

#include <time.h>

#include <chrono>

namespace osprey::bench {

using SteadyClock = std::chrono::steady_clock;

/// CPU time of the calling thread, ns.
inline double thread_cpu_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

/// Wall time from `begin` to `end`, ns.
inline double elapsed_ns(SteadyClock::time_point begin, SteadyClock::time_point end) {
  return std::chrono::duration<double, std::nano>(end - begin).count();
}

}  // namespace osprey::bench
