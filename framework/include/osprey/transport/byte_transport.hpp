// Byte transports for device protocols (DESIGN.md "Devices"): a UDP socket or a serial port,
// opened from a URL, non-blocking. A driver or an emulator never opens a file descriptor itself; it
// polls a transport (or waits on native_handle() in its I/O thread) and hands the bytes to its
// protocol's codec (e.g. osprey/mavlink/parser.hpp).
//
//   udp://127.0.0.1:14540                          bind 127.0.0.1:14540; replies go to the last sender
//   udp://127.0.0.1:14580?remote=127.0.0.1:14540   bind, and send to the remote from the start
//   serial:///dev/ttyACM0:921600                   a serial device at 921600 baud, 8N1, raw, no flow control
//
// and, created rather than opened, a pseudo-terminal's master end (osprey/transport/pty.hpp) whose
// slave an emulator offers as a serial port.
//
// Nothing here blocks and nothing allocates per read or write after opening.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace osprey::transport {

/// What a transport counted since it was opened.
struct TransportStats {
  std::uint64_t bytes_read = 0;
  std::uint64_t bytes_written = 0;
  std::uint64_t reads = 0;              ///< reads that returned bytes (datagrams, for UDP)
  std::uint64_t writes_dropped = 0;     ///< writes refused because the kernel buffer was full, or
                                        ///< (UDP) because no remote is known yet
  std::uint64_t read_errors = 0;        ///< failed reads other than "nothing to read"
  std::uint64_t truncated_reads = 0;    ///< UDP datagrams larger than the read buffer (their tail is lost)
  std::uint64_t foreign_datagrams = 0;  ///< UDP, pinned: datagrams from another address than the remote, dropped
};

class ByteTransport {
 public:
  virtual ~ByteTransport() = default;
  ByteTransport(const ByteTransport&) = delete;
  ByteTransport& operator=(const ByteTransport&) = delete;

  /// Reads what is available now into `buffer`, without waiting: the byte count, 0 when there is
  /// nothing. A datagram transport returns one whole datagram per call (a frame boundary: call the
  /// parser's finish() after it when message_boundaries()).
  virtual std::size_t read(std::span<std::uint8_t> buffer) = 0;
  /// Writes `bytes` (one frame) without waiting: true when the whole of it was queued; false when
  /// it was dropped (counted in stats().writes_dropped), never a partial frame on a datagram
  /// transport. A serial port may queue part of it: the rest is dropped and counted.
  virtual bool write(std::span<const std::uint8_t> bytes) = 0;
  /// Waits at most `timeout` for bytes to read (poll(2)); for an I/O thread, never a control loop.
  virtual bool wait_readable(std::chrono::milliseconds timeout);
  /// True when one read() is one message (UDP); false for byte streams (serial).
  virtual bool message_boundaries() const = 0;
  /// The file descriptor, to poll together with others. Owned by the transport.
  virtual int native_handle() const = 0;
  /// The URL it was opened from (for messages): "udp://127.0.0.1:14540".
  virtual const std::string& url() const = 0;
  virtual const TransportStats& stats() const = 0;

 protected:
  ByteTransport() = default;
};

/// Opens the transport `url` names (the forms above). Throws osprey::InputError naming the URL and
/// what was expected when it does not parse, and naming the device or address and what to do when
/// it cannot be opened (no such device, busy, permission: the dialout group).
std::unique_ptr<ByteTransport> open_transport(std::string_view url);

}  // namespace osprey::transport
