// NatNet multicast membership (osprey/natnet/multicast.hpp).
#include "osprey/natnet/multicast.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "osprey/value.hpp"

namespace osprey::natnet {

ip_mreq multicast_membership(std::string_view group, std::string_view interface) {
  ip_mreq m{};
  const std::string g(group);
  const std::string i(interface);
  if (::inet_pton(AF_INET, g.c_str(), &m.imr_multiaddr) != 1)
    throw InputError("multicast_group '" + g + "': not a numeric IPv4 address (Motive's default: 239.255.42.99)");
  if ((ntohl(m.imr_multiaddr.s_addr) >> 28) != 0xE)
    throw InputError("multicast_group '" + g + "': not a multicast address (224.0.0.0 to 239.255.255.255)");
  if (i.empty())
    throw InputError(
        "multicast_interface: empty; name the address of the interface that faces the Motive PC "
        "(the group is never joined on every interface)");
  if (::inet_pton(AF_INET, i.c_str(), &m.imr_interface) != 1)
    throw InputError("multicast_interface '" + i + "': not a numeric IPv4 address of a local interface");
  if (m.imr_interface.s_addr == htonl(INADDR_ANY))
    throw InputError("multicast_interface '" + i +
                     "': 0.0.0.0 lets the kernel pick the interface; name the one that faces the Motive PC");
  return m;
}

MulticastReceiver::MulticastReceiver(std::string_view group, std::string_view interface, std::uint16_t port) {
  const ip_mreq m = multicast_membership(group, interface);
  description_ = "multicast " + std::string(group) + ":" + std::to_string(port) + " on " + std::string(interface);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw InputError(description_ + ": cannot create a socket: " + std::strerror(errno));
  const auto fail = [&](const char* what) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    throw InputError(description_ + ": " + what + ": " + std::strerror(error));
  };
  const int one = 1;
  const int zero = 0;
  if (::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) fail("SO_REUSEADDR");
  // Bound to the group's address: only datagrams to the group arrive, not unicast to the port.
  sockaddr_in bind_address{};
  bind_address.sin_family = AF_INET;
  bind_address.sin_port = htons(port);
  bind_address.sin_addr = m.imr_multiaddr;
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&bind_address), sizeof bind_address) != 0) fail("cannot bind");
  if (::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero) != 0) fail("IP_MULTICAST_ALL");
  if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof m) != 0)
    fail("cannot join the group on that interface (is it this machine's address, and up?)");
}

MulticastReceiver::~MulticastReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t MulticastReceiver::read(std::span<std::uint8_t> buffer, bool& truncated) {
  truncated = false;
  while (true) {
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_TRUNC);
    if (n < 0) {
      if (errno == EINTR) continue;
      return 0;
    }
    std::size_t got = static_cast<std::size_t>(n);
    if (got > buffer.size()) {
      truncated = true;
      got = buffer.size();
    }
    return got;
  }
}

}  // namespace osprey::natnet
