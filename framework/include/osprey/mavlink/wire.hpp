// A message struct to and from its payload bytes: little-endian, fields in the order the struct's
// OSPREY_FIELDS lists them (wire order, osprey/mavlink/messages.hpp). Written by hand (Debian
// packages no MAVLink library). No allocation; the payload is always the full max_length.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace osprey::mavlink::wire {

template <class T>
inline void put(std::uint8_t*& out, T value) {
  if constexpr (std::is_floating_point_v<T>) {
    using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
    put(out, std::bit_cast<Bits>(value));
  } else {
    using U = std::make_unsigned_t<T>;
    const U u = static_cast<U>(value);
    for (std::size_t i = 0; i < sizeof(T); ++i) *out++ = static_cast<std::uint8_t>(u >> (8 * i));
  }
}

template <class T>
inline void get(const std::uint8_t*& in, T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
    Bits bits{};
    get(in, bits);
    value = std::bit_cast<T>(bits);
  } else {
    using U = std::make_unsigned_t<T>;
    U u = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) u = static_cast<U>(u | (static_cast<U>(*in++) << (8 * i)));
    value = static_cast<T>(u);
  }
}

template <class T, std::size_t N>
inline void put(std::uint8_t*& out, const std::array<T, N>& values) {
  for (const T& v : values) put(out, v);
}

template <class T, std::size_t N>
inline void get(const std::uint8_t*& in, std::array<T, N>& values) {
  for (T& v : values) get(in, v);
}

/// The payload length of M with every extension field [bytes], from its field list.
template <class M>
std::size_t payload_length() {
  std::size_t n = 0;
  M m{};
  M::fields(m, [&](std::string_view, const auto& field) { n += sizeof(field); });
  return n;
}

/// Writes M's full payload (M::kInfo.max_length bytes) to `out`.
template <class M>
inline void pack(const M& message, std::uint8_t* out) {
  M::fields(message, [&](std::string_view, const auto& field) { put(out, field); });
}

/// Reads M from M::kInfo.max_length bytes at `in` (a received payload, zero-padded to that length).
template <class M>
inline void unpack(const std::uint8_t* in, M& message) {
  M::fields(message, [&](std::string_view, auto& field) { get(in, field); });
}

}  // namespace osprey::mavlink::wire
