// A non-blocking UDP socket (osprey/transport/byte_transport.hpp): udp://BIND_HOST:PORT[?remote=HOST:PORT].
// IPv4 numeric addresses (or "localhost"; an empty host is 127.0.0.1, all interfaces only when
// 0.0.0.0 is named); nothing resolves names, so nothing blocks opening it.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "osprey/transport/byte_transport.hpp"

namespace osprey::transport {

/// The parts of a udp:// URL.
struct UdpUrl {
  sockaddr_in bind{};  ///< where the socket binds (port 0: an ephemeral port, see local_port())
  bool has_remote = false;
  sockaddr_in remote{};  ///< where writes go until a datagram arrives from elsewhere
};

/// Parses udp://HOST:PORT[?remote=HOST:PORT]; throws InputError naming the URL and the part.
UdpUrl parse_udp_url(std::string_view url);

class UdpTransport final : public ByteTransport {
 public:
  /// Binds the socket. Throws InputError naming the address (in use, not local, ...).
  explicit UdpTransport(std::string_view url);
  ~UdpTransport() override;

  std::size_t read(std::span<std::uint8_t> buffer) override;
  bool write(std::span<const std::uint8_t> bytes) override;
  bool message_boundaries() const override { return true; }
  int native_handle() const override { return fd_; }
  const std::string& url() const override { return url_; }
  const TransportStats& stats() const override { return stats_; }

  /// The bound port (the ephemeral one when the URL says port 0).
  std::uint16_t local_port() const;
  /// Whether writes have somewhere to go: the URL's remote, or the last datagram's sender.
  bool has_remote() const { return has_remote_; }
  /// Sends to `remote` from now on, until a datagram arrives from elsewhere.
  void set_remote(const sockaddr_in& remote);
  /// Pinned to its remote (a peer whose address is known, e.g. a NatNet server): datagrams from any
  /// other address are dropped and counted (stats().foreign_datagrams) instead of becoming the
  /// new remote, so that a stray or hostile sender on the machine cannot redirect the replies.
  void pin_remote() { pinned_ = has_remote_; }

 private:
  std::string url_;
  int fd_ = -1;
  sockaddr_in remote_{};
  bool has_remote_ = false;
  bool pinned_ = false;
  TransportStats stats_;
};

}  // namespace osprey::transport
