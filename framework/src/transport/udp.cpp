// The UDP transport (osprey/transport/udp.hpp).
#include "osprey/transport/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

#include "osprey/value.hpp"

namespace osprey::transport {

namespace {

constexpr std::string_view kUdpForm = "udp://HOST:PORT[?remote=HOST:PORT] (e.g. udp://127.0.0.1:14540)";

[[noreturn]] void bad_url(std::string_view url, const std::string& why) {
  throw InputError("UDP URL '" + std::string(url) + "': " + why + "; expected " + std::string(kUdpForm));
}

/// "HOST:PORT" -> address; `what` names the part in messages ("bind address", "remote").
sockaddr_in parse_endpoint(std::string_view url, std::string_view text, const std::string& what) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) bad_url(url, what + " '" + std::string(text) + "' has no ':PORT'");
  std::string host(text.substr(0, colon));
  const std::string_view port_text = text.substr(colon + 1);
  if (host == "localhost") host = "127.0.0.1";
  // No host given: loopback, as every server of osprey binds by default. Every interface only
  // when the user names it (0.0.0.0).
  if (host.empty()) host = "127.0.0.1";
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (port_text.empty() || ec != std::errc() || end != port_text.data() + port_text.size() || port > 65535)
    bad_url(url, what + " port '" + std::string(port_text) + "' is not a number from 0 to 65535");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1)
    bad_url(url, what + " host '" + host + "' is not a numeric IPv4 address (names are not resolved)");
  return address;
}

std::string endpoint_text(const sockaddr_in& a) {
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
}

}  // namespace

UdpUrl parse_udp_url(std::string_view url) {
  if (!url.starts_with("udp://")) bad_url(url, "it does not start with udp://");
  std::string_view rest = url.substr(6);
  UdpUrl out;
  const auto query = rest.find('?');
  if (query != std::string_view::npos) {
    const std::string_view option = rest.substr(query + 1);
    if (!option.starts_with("remote="))
      bad_url(url, "unknown option '" + std::string(option) + "' (the only one is remote=HOST:PORT)");
    out.remote = parse_endpoint(url, option.substr(7), "remote");
    if (out.remote.sin_port == 0) bad_url(url, "the remote port is 0");
    out.has_remote = true;
    rest = rest.substr(0, query);
  }
  out.bind = parse_endpoint(url, rest, "bind address");
  return out;
}

UdpTransport::UdpTransport(std::string_view url) : url_(url) {
  const UdpUrl parsed = parse_udp_url(url);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw InputError("UDP '" + url_ + "': cannot create a socket: " + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&parsed.bind), sizeof parsed.bind) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    std::string hint;
    if (error == EADDRINUSE)
      hint = " (another program, or another osprey process, is bound to it: `ss -ulpn` shows which)";
    if (error == EADDRNOTAVAIL) hint = " (no local interface has that address)";
    if (error == EACCES) hint = " (ports below 1024 need privileges: use a higher port)";
    throw InputError("UDP '" + url_ + "': cannot bind " + endpoint_text(parsed.bind) + ": " + std::strerror(error) +
                     hint);
  }
  if (parsed.has_remote) {
    remote_ = parsed.remote;
    has_remote_ = true;
  }
}

UdpTransport::~UdpTransport() {
  if (fd_ >= 0) ::close(fd_);
}

std::uint16_t UdpTransport::local_port() const {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n);
  return ntohs(a.sin_port);
}

void UdpTransport::set_remote(const sockaddr_in& remote) {
  remote_ = remote;
  has_remote_ = true;
}

std::size_t UdpTransport::read(std::span<std::uint8_t> buffer) {
  while (true) {
    sockaddr_in from{};
    socklen_t from_length = sizeof from;
    const ssize_t n =
        ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &from_length);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++stats_.read_errors;
      return 0;
    }
    if (pinned_) {
      if (from.sin_addr.s_addr != remote_.sin_addr.s_addr || from.sin_port != remote_.sin_port) {
        ++stats_.foreign_datagrams;
        continue;
      }
    } else {
      // Replies go to whoever spoke last (a ground station or an autopilot that moved ports).
      remote_ = from;
      has_remote_ = true;
    }
    std::size_t got = static_cast<std::size_t>(n);
    if (got > buffer.size()) {
      ++stats_.truncated_reads;
      got = buffer.size();
    }
    ++stats_.reads;
    stats_.bytes_read += got;
    return got;
  }
}

bool UdpTransport::write(std::span<const std::uint8_t> bytes) {
  if (!has_remote_) {
    ++stats_.writes_dropped;
    return false;
  }
  while (true) {
    const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                               reinterpret_cast<const sockaddr*>(&remote_), sizeof remote_);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 || static_cast<std::size_t>(n) != bytes.size()) {
      ++stats_.writes_dropped;
      return false;
    }
    stats_.bytes_written += bytes.size();
    return true;
  }
}

}  // namespace osprey::transport
