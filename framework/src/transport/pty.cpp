// The pseudo-terminal transport (osprey/transport/pty.hpp).
#include "osprey/transport/pty.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "osprey/value.hpp"
#include "stream_io.hpp"

namespace osprey::transport {

PtyTransport::PtyTransport() {
  char name[256] = {};
  termios raw{};
  ::cfmakeraw(&raw);
  if (::openpty(&master_, &slave_, name, &raw, nullptr) != 0)
    throw InputError(std::string("cannot create a pseudo-terminal: ") + std::strerror(errno));
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_, F_SETFD, FD_CLOEXEC);
  slave_path_ = name;
  url_ = "pty://" + slave_path_;
}

PtyTransport::~PtyTransport() {
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
}

std::size_t PtyTransport::read(std::span<std::uint8_t> buffer) { return read_stream(master_, buffer, stats_); }

bool PtyTransport::write(std::span<const std::uint8_t> bytes) { return write_stream(master_, bytes, stats_); }

}  // namespace osprey::transport
