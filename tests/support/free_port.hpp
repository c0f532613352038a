// A UDP port of 127.0.0.1 that nobody holds now (bound to port 0 by the project's own transport,
// then released), for a test's emulator or server to bind. Another process could take it before
// the test does; the tests bind it at once.
#pragma once

#include <cstdint>

#include "osprey/transport/udp.hpp"

namespace osprey::test {

inline std::uint16_t free_udp_port() {
  const transport::UdpTransport probe("udp://127.0.0.1:0");
  return probe.local_port();
}

}  // namespace osprey::test
