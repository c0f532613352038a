// MAVLink 2 message signing (framework/src/mavlink/README.md): a 13-byte trailer of link id,
// 48-bit timestamp (10 us units since 2015-01-01T00:00:00Z) and the first 6 bytes of
// SHA-256(key || frame from STX through CRC || link id || timestamp). SHA-256 is OpenSSL's
// libcrypto; the rest is written by hand (Debian packages no MAVLink library).
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace osprey::mavlink {

/// A 32-byte secret key shared by the two ends of a link.
struct SigningKey {
  std::array<std::uint8_t, 32> bytes{};

  /// SHA-256 of `passphrase`: the key Mission Planner and node-mavlink derive from a passphrase.
  static SigningKey from_passphrase(std::string_view passphrase);
  bool operator==(const SigningKey&) const = default;
};

/// The most bytes a key file may hold (64 hexadecimal digits and a line end, with room for spaces).
inline constexpr std::uintmax_t kMaxSigningKeyFileBytes = 256;

/// Reads a key file: 64 hexadecimal digits (the 32 key bytes in order), surrounding white space
/// allowed. Through the input layer (osprey/core/yaml_document.hpp): a regular file only, at most
/// kMaxSigningKeyFileBytes; anything else is an InputError naming the file and what it must hold.
SigningKey load_signing_key(const std::filesystem::path& file);

/// The 6-byte signature of `frame_without_signature` (STX through CRC, then link id and the 6
/// timestamp bytes: the frame's first length - 6 bytes).
std::array<std::uint8_t, 6> compute_signature(const SigningKey& key, std::span<const std::uint8_t> signed_bytes);

/// 2015-01-01T00:00:00Z in Unix seconds: the epoch of signing timestamps.
inline constexpr std::int64_t kSigningEpochUnixSeconds = 1420070400;

/// Signing timestamps for frames this process sends: the wall clock at construction, advanced by
/// the steady clock (so a wall-clock step never makes it go back), and strictly increasing from one
/// call to the next, as the receivers' replay check requires.
class SigningClock {
 public:
  SigningClock();
  /// The next timestamp [10 us since 2015-01-01], greater than every one returned before.
  std::uint64_t next();

 private:
  std::uint64_t origin_ = 0;  ///< timestamp at steady_origin_
  std::chrono::steady_clock::time_point steady_origin_;
  std::uint64_t last_ = 0;
};

}  // namespace osprey::mavlink
