// The serial transport (osprey/transport/serial.hpp).
#include "osprey/transport/serial.hpp"

#include <fcntl.h>
#include <linux/serial.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <utility>

#include "osprey/value.hpp"
#include "stream_io.hpp"

namespace osprey::transport {

namespace {

constexpr std::array<std::pair<unsigned, speed_t>, 18> kSpeeds{{
    {9600, B9600},
    {19200, B19200},
    {38400, B38400},
    {57600, B57600},
    {115200, B115200},
    {230400, B230400},
    {460800, B460800},
    {500000, B500000},
    {576000, B576000},
    {921600, B921600},
    {1000000, B1000000},
    {1152000, B1152000},
    {1500000, B1500000},
    {2000000, B2000000},
    {2500000, B2500000},
    {3000000, B3000000},
    {3500000, B3500000},
    {4000000, B4000000},
}};

std::string speed_list() {
  std::string s;
  for (const auto& [baud, speed] : kSpeeds) s += (s.empty() ? "" : ", ") + std::to_string(baud);
  return s;
}

[[noreturn]] void bad_url(std::string_view url, const std::string& why) {
  throw InputError("serial URL '" + std::string(url) + "': " + why +
                   "; expected serial://DEVICE:BAUD (e.g. serial:///dev/ttyACM0:921600)");
}

std::string busy_message(const std::string& device) {
  return "serial device '" + device + "' is busy: another program has it open (find it with `fuser " + device +
         "`; ModemManager often grabs new ttyACM ports: stop it or add a udev rule)";
}

}  // namespace

SerialUrl parse_serial_url(std::string_view url) {
  if (!url.starts_with("serial://")) bad_url(url, "it does not start with serial://");
  const std::string_view rest = url.substr(9);
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) bad_url(url, "no ':BAUD' after the device");
  SerialUrl out;
  out.device = std::string(rest.substr(0, colon));
  if (out.device.empty() || out.device[0] != '/')
    bad_url(url, "the device must be an absolute path such as /dev/ttyACM0");
  const std::string_view baud_text = rest.substr(colon + 1);
  const auto [end, ec] = std::from_chars(baud_text.data(), baud_text.data() + baud_text.size(), out.baud);
  if (baud_text.empty() || ec != std::errc() || end != baud_text.data() + baud_text.size())
    bad_url(url, "baud rate '" + std::string(baud_text) + "' is not a number");
  for (const auto& [baud, speed] : kSpeeds) {
    if (baud == out.baud) {
      out.speed = speed;
      return out;
    }
  }
  bad_url(url, "baud rate " + std::to_string(out.baud) + " is not one termios supports (" + speed_list() + ")");
}

std::string serial_open_error(const std::string& device, int error) {
  switch (error) {
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return "serial device '" + device +
             "' does not exist: is it plugged in and powered? (`ls /dev/serial/by-id/` lists the ports; a by-id "
             "path stays the same across reboots)";
    case EACCES:
    case EPERM:
      return "permission denied opening serial device '" + device +
             "': add your user to the 'dialout' group (`sudo usermod -aG dialout $USER`, then log out and in) or "
             "give the device a udev rule";
    case EBUSY: return busy_message(device);
    default: return "cannot open serial device '" + device + "': " + std::strerror(error);
  }
}

SerialTransport::SerialTransport(std::string_view url) : url_(url) {
  const SerialUrl parsed = parse_serial_url(url);
  baud_ = parsed.baud;
  fd_ = ::open(parsed.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InputError(serial_open_error(parsed.device, errno));
  const auto fail = [&](const std::string& message) {
    ::close(fd_);
    fd_ = -1;
    throw InputError(message);
  };
  if (!::isatty(fd_)) fail("'" + parsed.device + "' is not a serial device (not a terminal)");
  // Another osprey (or any flock user) holding the port; TIOCEXCL then refuses later openers.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) fail(busy_message(parsed.device));
  ::ioctl(fd_, TIOCEXCL);
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0)
    fail("'" + parsed.device + "' is not a serial device (tcgetattr: " + std::strerror(errno) + ")");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, parsed.speed) != 0 || ::cfsetospeed(&tio, parsed.speed) != 0 ||
      ::tcsetattr(fd_, TCSANOW, &tio) != 0)
    fail("serial device '" + parsed.device + "': cannot set " + std::to_string(parsed.baud) +
         " baud, 8N1, raw: " + std::strerror(errno));
  // Low-latency mode where the adapter's driver has it (FTDI, e.g. a U2D2: otherwise its 16 ms
  // latency timer holds every reply of a half-duplex servo bus back). A pseudo-terminal or a
  // CDC-ACM port has no serial_struct (ENOTTY, EINVAL): nothing to set there.
  serial_struct serial{};
  if (::ioctl(fd_, TIOCGSERIAL, &serial) == 0) {
    serial.flags |= ASYNC_LOW_LATENCY;
    low_latency_ = ::ioctl(fd_, TIOCSSERIAL, &serial) == 0;
  }
  ::tcflush(fd_, TCIOFLUSH);
}

SerialTransport::~SerialTransport() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t SerialTransport::read(std::span<std::uint8_t> buffer) { return read_stream(fd_, buffer, stats_); }

bool SerialTransport::write(std::span<const std::uint8_t> bytes) { return write_stream(fd_, bytes, stats_); }

}  // namespace osprey::transport
