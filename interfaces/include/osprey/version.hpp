#pragma once
#include <cstdint>

namespace osprey {

/// Version of the framework release the SDK headers come from.
inline constexpr const char* kFrameworkVersion = "0.1.0";

/// Binary interface version between host and plugins. Bumped whenever a type that crosses the
/// plugin boundary (descriptor, Value, Component, ports, family interfaces) changes layout or
/// virtual table. The loader refuses plugins built against another value.
inline constexpr std::uint32_t kFrameworkAbiVersion = 3;  // 3: member ports carry doc and need; report keys

}  // namespace osprey
