#pragma once
#include <cstdint>

namespace osprey {

/// Time on the executor's clock (sim or real), integer nanoseconds since the start of the run.
/// Integer so that sim-time scheduling is exact and logs are bit-identical across runs.
using Time = std::int64_t;

inline constexpr Time kNanosecondsPerSecond = 1'000'000'000;

constexpr double to_seconds(Time t) { return static_cast<double>(t) * 1e-9; }
constexpr Time from_seconds(double s) { return static_cast<Time>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace osprey
