// Reading and writing a non-blocking byte-stream file descriptor (a serial port, a pseudo-
// terminal's master) the way every stream transport counts it: private to the transports.
#pragma once

#include <cstdint>
#include <span>

#include "osprey/transport/byte_transport.hpp"

namespace osprey::transport {

/// What is there now, without waiting: the byte count, 0 when nothing (a failure other than
/// "nothing to read" is counted in read_errors).
std::size_t read_stream(int fd, std::span<std::uint8_t> buffer, TransportStats& stats);
/// All of `bytes` or false: what the kernel's buffer does not take (a link slower than the
/// sender) is dropped and counted, and the far end's parser resynchronises on the next frame.
bool write_stream(int fd, std::span<const std::uint8_t> bytes, TransportStats& stats);

}  // namespace osprey::transport
