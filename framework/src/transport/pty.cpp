// The pseudo-terminal transport (osprey/transport/pty.hpp).
#include "osprey/transport/pty.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "osprey/value.hpp"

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

std::size_t PtyTransport::read(std::span<std::uint8_t> buffer) {
  while (true) {
    const ssize_t n = ::read(master_, buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++stats_.read_errors;
      return 0;
    }
    if (n > 0) ++stats_.reads;
    stats_.bytes_read += static_cast<std::size_t>(n);
    return static_cast<std::size_t>(n);
  }
}

bool PtyTransport::write(std::span<const std::uint8_t> bytes) {
  while (true) {
    const ssize_t n = ::write(master_, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    const std::size_t written = n > 0 ? static_cast<std::size_t>(n) : 0;
    stats_.bytes_written += written;
    if (written == bytes.size()) return true;
    ++stats_.writes_dropped;
    return false;
  }
}

}  // namespace osprey::transport
