// MAVLink messages with every field set to a distinct non-zero value, for the codec's tests, the
// node-mavlink peer test, the fuzz seeds and the benchmarks. Header-only over the codec's headers.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <type_traits>

#include "osprey/mavlink/frame.hpp"
#include "osprey/mavlink/messages.hpp"
#include "osprey/mavlink/wire.hpp"

namespace osprey::test {

/// M with field k (in wire order, array elements counted) set from `seed` and k: integers
/// (seed * 37 + k * 11 + 1) reduced to the type, floats (seed + 1) * 0.5 + k * 0.25, characters
/// 'A' + (seed + k) % 26 (so a STATUSTEXT has all 50).
template <class M>
M mavlink_sample(int seed = 0) {
  M m{};
  int k = 0;
  const auto set = [&](auto& v) {
    using T = std::remove_reference_t<decltype(v)>;
    if constexpr (std::is_same_v<T, char>) {
      v = static_cast<char>('A' + (seed + k) % 26);
    } else if constexpr (std::is_floating_point_v<T>) {
      v = static_cast<T>((seed + 1) * 0.5 + k * 0.25);
    } else {
      v = static_cast<T>(static_cast<std::uint64_t>(seed * 37 + k * 11 + 1));
    }
    ++k;
  };
  M::fields(m, [&](std::string_view, auto& field) {
    if constexpr (requires { field.size(); }) {
      for (auto& e : field) set(e);
    } else {
      set(field);
    }
  });
  return m;
}

/// M's payload bytes (full length): equal payloads, equal messages (NaN-free samples).
template <class M>
std::array<std::uint8_t, mavlink::kMaxPayloadLength> mavlink_payload(const M& m) {
  std::array<std::uint8_t, mavlink::kMaxPayloadLength> out{};
  mavlink::wire::pack(m, out.data());
  return out;
}

/// M with its extension fields zero (what a MAVLink 1 frame carries).
template <class M>
M without_extensions(const M& m) {
  auto payload = mavlink_payload(m);
  for (std::size_t i = M::kInfo.base_length; i < payload.size(); ++i) payload[i] = 0;
  M out{};
  mavlink::wire::unpack(payload.data(), out);
  return out;
}

inline std::string hex(std::span<const std::uint8_t> bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : bytes) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

}  // namespace osprey::test
