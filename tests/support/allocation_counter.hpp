// Counts heap allocations in a test executable: the SDK's osprey::allocation_counter
// (osprey/testing/allocation_counter.hpp) counts every malloc of the process, so Eigen's
// allocations too, which an operator-new counter misses. tests/CMakeLists.txt links it into the
// *_allocation_test executables only, and not under the sanitizers, which own the allocator.
#pragma once

#include "osprey/testing/allocation_counter.hpp"

namespace osprey::test {

/// Number of heap allocations (malloc and the like, so every operator new) so far in this process.
inline long allocation_count() { return osprey::testing::allocation_count(); }

}  // namespace osprey::test
