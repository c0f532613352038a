// osprey::allocation_counter: counting replacements of the global allocation functions, compiled
// into the test executable that links the target (its INTERFACE_SOURCES), so that the solver
// conformance check IterationsDoNotAllocate can count (osprey/testing/solver_conformance.hpp).
// Not under AddressSanitizer, which owns operator new: do not link it into sanitized builds.
#include <atomic>
#include <cstdlib>
#include <new>

#include "osprey/testing/solver_conformance.hpp"

namespace {

std::atomic<long> g_allocations{0};

long allocation_count() { return g_allocations.load(); }

// Registers the counter with the suite at static initialization (a function pointer: no order
// dependency on the suite's own statics).
[[maybe_unused]] const bool g_registered = (osprey::conformance::set_allocation_counter(&allocation_count), true);

}  // namespace

// GCC flags free() inside a replaced operator delete as mismatched once both are inlined; that is
// exactly the pairing intended here (every operator new below allocates with malloc).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
