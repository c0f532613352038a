// A non-blocking serial port (osprey/transport/byte_transport.hpp): serial://DEVICE:BAUD, termios raw
// 8N1 without flow control, locked against a second opener (flock and TIOCEXCL).
#pragma once

#include <termios.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "osprey/transport/byte_transport.hpp"

namespace osprey::transport {

/// The parts of a serial:// URL.
struct SerialUrl {
  std::string device;  ///< "/dev/ttyACM0"
  unsigned baud = 0;   ///< 921600
  speed_t speed = 0;   ///< its termios constant (B921600)
};

/// Parses serial://DEVICE:BAUD; throws InputError naming the URL and listing the baud rates termios has.
SerialUrl parse_serial_url(std::string_view url);

/// The message for a failed open(2) of `device` with `error` (errno): missing device, permission
/// (the dialout group), busy, or the system's text.
std::string serial_open_error(const std::string& device, int error);

class SerialTransport final : public ByteTransport {
 public:
  /// Opens and configures the port. Throws InputError naming the device and what to do.
  explicit SerialTransport(std::string_view url);
  ~SerialTransport() override;

  std::size_t read(std::span<std::uint8_t> buffer) override;
  bool write(std::span<const std::uint8_t> bytes) override;
  bool message_boundaries() const override { return false; }
  int native_handle() const override { return fd_; }
  const std::string& url() const override { return url_; }
  const TransportStats& stats() const override { return stats_; }
  unsigned baud() const { return baud_; }
  /// Whether the adapter's driver took ASYNC_LOW_LATENCY (TIOCSSERIAL); false where it has no such
  /// mode (a pseudo-terminal, CDC-ACM).
  bool low_latency() const { return low_latency_; }

 private:
  std::string url_;
  int fd_ = -1;
  unsigned baud_ = 0;
  bool low_latency_ = false;
  TransportStats stats_;
};

}  // namespace osprey::transport
