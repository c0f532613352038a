// Counts heap allocations of the whole process, for the "does not allocate" checks of the
// conformance suites: link osprey::allocation_counter into a test executable (never into a
// library, and not under AddressSanitizer, which owns the allocator) and pass
// &osprey::testing::allocation_count (DynamicsConformanceConfig::allocation_count).
//
// It counts every call of malloc, calloc, realloc and the aligned allocators, which the
// executable defines over glibc's (__libc_malloc & co.): so also the allocations of Eigen (which
// calls malloc, not operator new) and of plugins loaded later, which operator-new counters miss.
// glibc only; elsewhere allocation_count() is unavailable (the target is not built).
#pragma once

namespace osprey::testing {

/// Number of heap allocations (malloc, calloc, realloc, aligned allocations, and so every
/// operator new) in this process so far.
long allocation_count();

}  // namespace osprey::testing
