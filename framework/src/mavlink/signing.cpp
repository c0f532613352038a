// MAVLink 2 signing (osprey/mavlink/signing.hpp). SHA-256 is OpenSSL's libcrypto; the framing of the
// signature is written by hand from the MAVLink specification (Debian packages no MAVLink library).
#include "osprey/mavlink/signing.hpp"

#include <openssl/evp.h>

#include <cctype>
#include <memory>
#include <string>

#include "osprey/check.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/value.hpp"

namespace osprey::mavlink {

namespace fs = std::filesystem;

namespace {

/// One digest context per thread, created once: signing a frame allocates nothing after the first.
class Sha256 {
 public:
  Sha256() : md_(EVP_MD_fetch(nullptr, "SHA256", nullptr)), ctx_(EVP_MD_CTX_new()) {
    OSPREY_DEMAND(md_ != nullptr && ctx_ != nullptr, "OpenSSL has no SHA-256");
  }
  ~Sha256() {
    EVP_MD_CTX_free(ctx_);
    EVP_MD_free(md_);
  }
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  std::array<std::uint8_t, 32> digest(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
    std::array<std::uint8_t, 32> out{};
    unsigned int n = 0;
    const bool ok = EVP_DigestInit_ex(ctx_, md_, nullptr) == 1 && EVP_DigestUpdate(ctx_, a.data(), a.size()) == 1 &&
                    EVP_DigestUpdate(ctx_, b.data(), b.size()) == 1 && EVP_DigestFinal_ex(ctx_, out.data(), &n) == 1;
    OSPREY_DEMAND(ok && n == out.size(), "OpenSSL SHA-256 failed");
    return out;
  }

 private:
  EVP_MD* md_;
  EVP_MD_CTX* ctx_;
};

Sha256& sha256() {
  thread_local Sha256 instance;
  return instance;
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
  key.bytes = sha256().digest({reinterpret_cast<const std::uint8_t*>(passphrase.data()), passphrase.size()}, {});
  return key;
}

SigningKey load_signing_key(const fs::path& file) {
  const std::string named = "MAVLink signing key file '" + file.string() + "'";
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (fs::is_regular_file(status)) {
    const std::uintmax_t size = fs::file_size(file, ec);
    if (!ec && size > kMaxSigningKeyFileBytes)
      throw InputError(named + " is " + std::to_string(size) + " bytes; a key file holds 64 hexadecimal digits (at most " +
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
      throw InputError(named + ": expected 64 hexadecimal digits (the 32-byte key, e.g. from `openssl rand -hex 32`), "
                       "found a character that is not one");
    digits += c;
  }
  if (digits.size() != 64)
    throw InputError(named + ": expected 64 hexadecimal digits (the 32-byte key, e.g. from `openssl rand -hex 32`), found " +
                     std::to_string(digits.size()));
  SigningKey key;
  for (std::size_t i = 0; i < 32; ++i)
    key.bytes[i] = static_cast<std::uint8_t>(hex_value(digits[2 * i]) * 16 + hex_value(digits[2 * i + 1]));
  return key;
}

std::array<std::uint8_t, 6> compute_signature(const SigningKey& key, std::span<const std::uint8_t> signed_bytes) {
  const auto digest = sha256().digest(key.bytes, signed_bytes);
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
  const auto elapsed = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - steady_origin_);
  std::uint64_t t = origin_ + static_cast<std::uint64_t>(elapsed.count() / 10);
  if (t <= last_) t = last_ + 1;
  last_ = t & 0xFFFFFFFFFFFFull;
  return last_;
}

}  // namespace osprey::mavlink
