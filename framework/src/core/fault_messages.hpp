// nan_output's poisoned copies (docs/reliability.md, "Fault injection"): a message of a type
// the SDK ships (osprey/messages/, but camera frames) copied with every floating-point field NaN.
// Private to the framework.
#pragma once

#include <memory>
#include <string_view>

namespace osprey::fault {

/// Whether messages of `type_name` can be poisoned (an SDK type with a floating-point field).
bool can_poison(std::string_view type_name);
/// A copy of `message` (of `type_name`, can_poison) with every float and double field NaN
/// (integers, flags and strings unchanged).
std::shared_ptr<const void> poisoned_copy(std::string_view type_name, const void* message);

}  // namespace osprey::fault
