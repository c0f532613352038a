// NatNet's multicast mode (Motive's default: group 239.255.42.99, data port 1511): the group is
// joined on the interface the user names, never on INADDR_ANY (the kernel's pick is the wrong NIC
// on a machine with two: hardware-and-tooling-facts §3.3). Not exercised over a network by the
// tests (they use unicast on 127.0.0.1); the membership and its checks are unit-tested.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace osprey::natnet {

/// The ip_mreq for `group` (a 224.0.0.0/4 address) on the interface with address `interface`.
/// Throws InputError naming the field (multicast_group, multicast_interface) when the group is not
/// a multicast address or the interface address is missing, not numeric or 0.0.0.0.
ip_mreq multicast_membership(std::string_view group, std::string_view interface);

/// A non-blocking UDP socket bound to the group's `port`, member of the group on the named
/// interface only (IP_MULTICAST_ALL off, so that only this group's datagrams arrive).
class MulticastReceiver {
 public:
  MulticastReceiver(std::string_view group, std::string_view interface, std::uint16_t port);
  ~MulticastReceiver();
  MulticastReceiver(const MulticastReceiver&) = delete;
  MulticastReceiver& operator=(const MulticastReceiver&) = delete;
  /// One datagram into `buffer` (its size; longer ones are cut and `truncated` set), 0 when none.
  std::size_t read(std::span<std::uint8_t> buffer, bool& truncated);
  const std::string& description() const { return description_; }

 private:
  int fd_ = -1;
  std::string description_;
};

}  // namespace osprey::natnet
