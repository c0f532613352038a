// MAVLink 2 signing (osprey/mavlink/signing.hpp). SHA-256 is OpenSSL's libcrypto; the framing of the
// signature is written by hand from the MAVLink specification (Debian packages no MAVLink library).
#include "osprey/mavlink/signing.hpp"

// The SHA256_* functions (see sha256() below).
#define OPENSSL_SUPPRESS_DEPRECATED
#include <openssl/sha.h>

#include <cctype>
#include <string>

#include "osprey/check.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/value.hpp"

namespace osprey::mavlink {

namespace fs = std::filesystem;

namespace {

/// SHA-256 of `a` then `b`. OpenSSL's SHA256_* functions keep their state in a struct on the stack:
/// signing or checking a frame allocates nothing. (OpenSSL 3's EVP_DigestInit_ex allocates a
/// provider context for every digest, even on a reused EVP_MD_CTX: one malloc per frame, measured
/// by tests/unit/mavlink_allocation_test.cpp; the SHA256_* functions are deprecated in OpenSSL 3.0
/// but supported through 3.x, hence OPENSSL_SUPPRESS_DEPRECATED above.)
std::array<std::uint8_t, 32> sha256(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  std::array<std::uint8_t, 32> out{};
  SHA256_CTX ctx;
  const bool ok = SHA256_Init(&ctx) == 1 && SHA256_Update(&ctx, a.data(), a.size()) == 1 &&
                  SHA256_Update(&ctx, b.data(), b.size()) == 1 && SHA256_Final(out.data(), &ctx) == 1;
  OSPREY_DEMAND(ok, "OpenSSL SHA-256 failed");
  return out;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

SigningKey SigningKey::from_passphrase(std::string_view passphrase) {
  SigningKey key;
  key.bytes = sha256({reinterpret_cast<const std::uint8_t*>(passphrase.data()), passphrase.size()}, {});
  return key;
}

SigningKey load_signing_key(const fs::path& file) {
  const std::string named = "MAVLink signing key file '" + file.string() + "'";
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (fs::is_regular_file(status)) {
    const std::uintmax_t size = fs::file_size(file, ec);
    if (!ec && size > kMaxSigningKeyFileBytes)
      throw InputError(named + " is " + std::to_string(size) +
                       " bytes; a key file holds 64 hexadecimal digits (at most " +
                       std::to_string(kMaxSigningKeyFileBytes) + " bytes)");
  }
  // Existence, regular file, size bound and read errors: the input layer's checks and texts.
  const std::string text = yaml::read_input_file(file, yaml::Format{"MAVLink signing key", ""});
  if (text.size() > kMaxSigningKeyFileBytes)
    throw InputError(named + " is over " + std::to_string(kMaxSigningKeyFileBytes) + " bytes");
  std::string digits;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) != 0) continue;
    if (hex_value(c) < 0)
      throw InputError(named +
                       ": expected 64 hexadecimal digits (the 32-byte key, e.g. from `openssl rand -hex 32`), "
                       "found a character that is not one");
    digits += c;
  }
  if (digits.size() != 64)
    throw InputError(named +
                     ": expected 64 hexadecimal digits (the 32-byte key, e.g. from `openssl rand -hex 32`), found " +
                     std::to_string(digits.size()));
  SigningKey key;
  for (std::size_t i = 0; i < 32; ++i)
    key.bytes[i] = static_cast<std::uint8_t>(hex_value(digits[2 * i]) * 16 + hex_value(digits[2 * i + 1]));
  return key;
}

std::array<std::uint8_t, 6> compute_signature(const SigningKey& key, std::span<const std::uint8_t> signed_bytes) {
  const auto digest = sha256(key.bytes, signed_bytes);
  std::array<std::uint8_t, 6> out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = digest[i];
  return out;
}

SigningClock::SigningClock() : steady_origin_(std::chrono::steady_clock::now()) {
  const auto since_unix = std::chrono::system_clock::now().time_since_epoch();
  const auto ten_us = std::chrono::duration_cast<std::chrono::microseconds>(since_unix).count() / 10 -
                      kSigningEpochUnixSeconds * 100000;
  origin_ = ten_us > 0 ? static_cast<std::uint64_t>(ten_us) : 0;
}

std::uint64_t SigningClock::next() {
  const auto elapsed =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - steady_origin_);
  std::uint64_t t = origin_ + static_cast<std::uint64_t>(elapsed.count() / 10);
  if (t <= last_) t = last_ + 1;
  last_ = t & 0xFFFFFFFFFFFFull;
  return last_;
}

}  // namespace osprey::mavlink
