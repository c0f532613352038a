// Transport URLs (osprey/transport/byte_transport.hpp).
#include "osprey/transport/byte_transport.hpp"

#include <poll.h>

#include <cerrno>

#include "osprey/transport/serial.hpp"
#include "osprey/transport/udp.hpp"
#include "osprey/value.hpp"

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

std::unique_ptr<ByteTransport> open_transport(std::string_view url) {
  if (url.starts_with("udp://")) return std::make_unique<UdpTransport>(url);
  if (url.starts_with("serial://")) return std::make_unique<SerialTransport>(url);
  throw InputError("transport URL '" + std::string(url) +
                   "' does not parse: expected udp://HOST:PORT[?remote=HOST:PORT] or serial://DEVICE:BAUD "
                   "(e.g. udp://127.0.0.1:14540, serial:///dev/ttyACM0:921600)");
}

}  // namespace osprey::transport
