// Transport URLs (osprey/transport/byte_transport.hpp).
#include "osprey/transport/byte_transport.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>

#include "osprey/transport/serial.hpp"
#include "osprey/transport/udp.hpp"
#include "osprey/value.hpp"
#include "stream_io.hpp"

namespace osprey::transport {

bool ByteTransport::wait_readable(std::chrono::milliseconds timeout) {
  pollfd p{native_handle(), POLLIN, 0};
  const int ms = static_cast<int>(std::max<std::chrono::milliseconds::rep>(0, timeout.count()));
  while (true) {
    const int n = ::poll(&p, 1, ms);
    if (n < 0 && errno == EINTR) continue;
    return n > 0 && (p.revents & POLLIN) != 0;
  }
}

std::size_t read_stream(int fd, std::span<std::uint8_t> buffer, TransportStats& stats) {
  while (true) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++stats.read_errors;
      return 0;
    }
    if (n > 0) ++stats.reads;
    stats.bytes_read += static_cast<std::size_t>(n);
    return static_cast<std::size_t>(n);
  }
}

bool write_stream(int fd, std::span<const std::uint8_t> bytes, TransportStats& stats) {
  while (true) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    const std::size_t written = n > 0 ? static_cast<std::size_t>(n) : 0;
    stats.bytes_written += written;
    if (written == bytes.size()) return true;
    ++stats.writes_dropped;
    return false;
  }
}

std::unique_ptr<ByteTransport> open_transport(std::string_view url) {
  if (url.starts_with("udp://")) return std::make_unique<UdpTransport>(url);
  if (url.starts_with("serial://")) return std::make_unique<SerialTransport>(url);
  throw InputError("transport URL '" + std::string(url) +
                   "' does not parse: expected udp://HOST:PORT[?remote=HOST:PORT] or serial://DEVICE:BAUD "
                   "(e.g. udp://127.0.0.1:14540, serial:///dev/ttyACM0:921600)");
}

}  // namespace osprey::transport
