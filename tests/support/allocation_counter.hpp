// Counts heap allocations in a test executable: allocation_counter.cpp replaces the global
// operator new / delete with counting ones. Link it into *_allocation_test executables only
// (tests/CMakeLists.txt does), never under AddressSanitizer, which owns operator new.
#pragma once

namespace osprey::test {

/// Number of calls to any form of global operator new so far in this process.
long allocation_count();

}  // namespace osprey::test
