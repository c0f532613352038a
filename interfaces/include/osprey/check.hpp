// Internal invariants (Drake's DRAKE_DEMAND / DRAKE_ASSERT): a broken invariant is a bug in osprey
// or in a plugin, never bad user input, which gets an osprey::InputError naming its file and line.
//
//   OSPREY_DEMAND(condition, message)   always on: throws osprey::InvariantError
//   OSPREY_ASSERT(condition, message)   the same in debug builds; nothing at all under NDEBUG, so
//                                       it may guard hot loops (a dynamics step, a solver stage)
//
// The thrown error names the condition, the message and the source file and line. It is an
// exception rather than an abort: the host turns it into exit code 1 with that text, and a
// plugin's bug never takes the process (and the other nodes' logs) down without a word.
#pragma once

#include <stdexcept>
#include <string>

namespace osprey {

/// A broken internal invariant (a std::logic_error, so existing handlers of logic_error catch it).
class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] inline void invariant_failed(const char* condition, const std::string& message, const char* file,
                                          int line) {
  throw InvariantError(message + " (invariant '" + condition + "' failed at " + file + ":" + std::to_string(line) +
                       ")");
}
}  // namespace detail

}  // namespace osprey

#define OSPREY_DEMAND(condition, message)                                                       \
  do {                                                                                          \
    if (!(condition)) [[unlikely]]                                                              \
      ::osprey::detail::invariant_failed(#condition, std::string(message), __FILE__, __LINE__); \
  } while (false)

#ifdef NDEBUG
#define OSPREY_ASSERT(condition, message) \
  do {                                    \
  } while (false)
#else
#define OSPREY_ASSERT(condition, message) OSPREY_DEMAND(condition, message)
#endif
