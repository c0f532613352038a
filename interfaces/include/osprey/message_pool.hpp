// A few preallocated messages reused for publishing, so that a node's step does not allocate.
//
// Published messages are shared_ptr<const T> that readers keep as long as they need them; a slot
// is reused only when the pool holds its last reference (use_count() == 1), i.e. every reader
// has let go. The pool grows when all slots are in use (a reader with a deep queue); growth is
// bounded by the readers' queue depths, so it stops after the first few steps.
//
// Part of the SDK so that every plugin (in-tree or third-party) can publish without allocating.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace osprey {

template <class T>
class MessagePool {
 public:
  /// `prototype` sizes every slot (vectors keep their capacity across reuse).
  explicit MessagePool(const T& prototype, std::size_t slots = 4) : prototype_(prototype) {
    slots_.reserve(kMaxSlots);
    for (std::size_t i = 0; i < slots; ++i) slots_.push_back(std::make_shared<T>(prototype_));
  }

  /// A message nobody else holds. Its fields keep the values of its last use.
  std::shared_ptr<T> acquire() {
    const std::size_t n = slots_.size();
    for (std::size_t k = 0; k < n; ++k) {
      std::shared_ptr<T>& slot = slots_[(next_ + k) % n];
      if (slot.use_count() == 1) {
        // Readers on other threads released it; their reads happen before our writes.
        std::atomic_thread_fence(std::memory_order_acquire);
        next_ = (next_ + k + 1) % n;
        return slot;
      }
    }
    if (slots_.size() < kMaxSlots) {
      slots_.push_back(std::make_shared<T>(prototype_));
      return slots_.back();
    }
    return std::make_shared<T>(prototype_);  // every slot held by readers: a one-off message
  }

 private:
  static constexpr std::size_t kMaxSlots = 64;
  T prototype_;
  std::vector<std::shared_ptr<T>> slots_;
  std::size_t next_ = 0;
};

}  // namespace osprey
