// Byte transports: URL errors, UDP on 127.0.0.1 (ephemeral ports, replies to the last sender,
// nothing blocks), and the serial transport over a pseudo-terminal (openpty), with the errors for a
// missing, busy or forbidden device.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <string>
#include <vector>

#include "../support/mavlink_samples.hpp"
#include "../support/paths.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/transport/byte_transport.hpp"
#include "osprey/transport/pty.hpp"
#include "osprey/transport/serial.hpp"
#include "osprey/transport/udp.hpp"
#include "osprey/value.hpp"

namespace mav = osprey::mavlink;
namespace tr = osprey::transport;
using namespace std::chrono_literals;

namespace {

std::string open_error(const std::string& url) {
  try {
    tr::open_transport(url);
  } catch (const osprey::InputError& e) {
    return e.what();
  }
  return "no error";
}

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

/// Reads from `t` until `parser` has yielded `count` frames or 2 s passed; the message ids.
std::vector<std::uint32_t> receive(tr::ByteTransport& t, mav::Parser& parser, std::size_t count) {
  std::vector<std::uint32_t> ids;
  std::array<std::uint8_t, 2048> buffer{};
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (ids.size() < count && std::chrono::steady_clock::now() < deadline) {
    if (!t.wait_readable(100ms)) continue;
    std::span<const std::uint8_t> in(buffer.data(), t.read(buffer));
    while (const mav::Frame* f = parser.next(in)) ids.push_back(f->message_id);
    if (t.message_boundaries()) {
      while (const mav::Frame* f = parser.finish()) ids.push_back(f->message_id);
    }
  }
  return ids;
}

std::vector<std::uint8_t> frame_of_heartbeat(mav::Encoder& encoder) {
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  const std::size_t n = encoder.encode(osprey::test::mavlink_sample<mav::Heartbeat>(), out);
  return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n)};
}

}  // namespace

TEST(TransportUrl, ErrorsNameTheUrlAndTheExpectedForm) {
  EXPECT_CONTAINS(open_error("tcp://127.0.0.1:5760"), "transport URL 'tcp://127.0.0.1:5760' does not parse");
  EXPECT_CONTAINS(open_error("tcp://127.0.0.1:5760"), "serial://DEVICE:BAUD");
  EXPECT_CONTAINS(open_error("udp://127.0.0.1"), "has no ':PORT'");
  EXPECT_CONTAINS(open_error("udp://127.0.0.1:99999"), "port '99999' is not a number from 0 to 65535");
  EXPECT_CONTAINS(open_error("udp://px4.local:14540"), "host 'px4.local' is not a numeric IPv4 address");
  EXPECT_CONTAINS(open_error("udp://127.0.0.1:0?peer=1"), "unknown option 'peer=1'");
  EXPECT_CONTAINS(open_error("udp://127.0.0.1:0?remote=127.0.0.1:0"), "the remote port is 0");
  EXPECT_CONTAINS(open_error("serial:///dev/ttyACM0"), "no ':BAUD' after the device");
  EXPECT_CONTAINS(open_error("serial:///dev/ttyACM0:fast"), "baud rate 'fast' is not a number");
  EXPECT_CONTAINS(open_error("serial:///dev/ttyACM0:12345"), "baud rate 12345 is not one termios supports");
  EXPECT_CONTAINS(open_error("serial:///dev/ttyACM0:12345"), "921600");
  EXPECT_CONTAINS(open_error("serial://ttyACM0:57600"), "absolute path");
  const auto parsed = tr::parse_serial_url("serial:///dev/ttyACM0:921600");
  EXPECT_EQ(parsed.device, "/dev/ttyACM0");
  EXPECT_EQ(parsed.baud, 921600u);
  const auto udp = tr::parse_udp_url("udp://127.0.0.1:14580?remote=127.0.0.1:14540");
  EXPECT_TRUE(udp.has_remote);
  EXPECT_EQ(ntohs(udp.bind.sin_port), 14580);
  EXPECT_EQ(ntohs(udp.remote.sin_port), 14540);
  // No host: loopback, never every interface unless the user names 0.0.0.0.
  EXPECT_EQ(ntohl(tr::parse_udp_url("udp://:14540").bind.sin_addr.s_addr), INADDR_LOOPBACK);
  EXPECT_EQ(ntohl(tr::parse_udp_url("udp://0.0.0.0:14540").bind.sin_addr.s_addr), INADDR_ANY);
}

TEST(TransportUdp, LoopbackBothWaysRepliesToTheLastSender) {
  tr::UdpTransport a("udp://127.0.0.1:0");
  const std::string b_url = "udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(a.local_port());
  auto b_owner = tr::open_transport(b_url);
  tr::ByteTransport& b = *b_owner;
  EXPECT_EQ(b.url(), b_url);
  EXPECT_TRUE(a.message_boundaries());

  // Nothing to send to yet, nothing to read: neither call waits.
  mav::Encoder encoder(1, 191);
  const auto frame = frame_of_heartbeat(encoder);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(a.write(frame));
  std::array<std::uint8_t, 512> buffer{};
  EXPECT_EQ(a.read(buffer), 0u);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 50ms);
  EXPECT_EQ(a.stats().writes_dropped, 1u);

  mav::Parser pa, pb;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(b.write(frame_of_heartbeat(encoder)));
  EXPECT_EQ(receive(a, pa, 5).size(), 5u);
  EXPECT_EQ(a.stats().reads, 5u);
  EXPECT_TRUE(a.has_remote());
  ASSERT_TRUE(a.write(frame));  // to b, the last sender
  EXPECT_EQ(receive(b, pb, 1), (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(pa.stats().refused_frames(), 0u);
}

// Pinned to its remote (the NatNet client's server): a third socket's datagrams are dropped and
// counted, and the replies keep going to the remote.
TEST(TransportUdp, APinnedTransportIgnoresOtherSendersAndKeepsItsRemote) {
  tr::UdpTransport server("udp://127.0.0.1:0");
  tr::UdpTransport client("udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(server.local_port()));
  client.pin_remote();
  tr::UdpTransport stranger("udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(client.local_port()));
  mav::Encoder encoder(1, 191);
  mav::Parser pc, ps, px;
  ASSERT_TRUE(stranger.write(frame_of_heartbeat(encoder)));
  ASSERT_TRUE(client.write(frame_of_heartbeat(encoder)));  // the client speaks first, to its server
  EXPECT_EQ(receive(server, ps, 1).size(), 1u);
  ASSERT_TRUE(server.write(frame_of_heartbeat(encoder)));
  EXPECT_EQ(receive(client, pc, 1).size(), 1u) << "the server's datagram arrives";
  EXPECT_EQ(client.stats().foreign_datagrams, 1u) << "the stranger's was dropped";
  ASSERT_TRUE(client.write(frame_of_heartbeat(encoder)));  // still to the server
  EXPECT_EQ(receive(server, ps, 1).size(), 1u);
  std::array<std::uint8_t, 512> buffer{};
  EXPECT_EQ(stranger.read(buffer), 0u) << "nothing went to the stranger";
}

TEST(TransportUdp, PortInUseIsAnInputErrorNamingTheAddress) {
  tr::UdpTransport a("udp://127.0.0.1:0");
  const std::string url = "udp://127.0.0.1:" + std::to_string(a.local_port());
  const std::string message = open_error(url);
  EXPECT_CONTAINS(message, "cannot bind 127.0.0.1:" + std::to_string(a.local_port()));
  EXPECT_CONTAINS(message, "ss -ulpn");
}

TEST(TransportSerial, PseudoTerminalBothWays) {
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  ::close(slave);  // the transport opens it by name, as a real port
  const std::string url = std::string("serial://") + name + ":921600";
  auto port = tr::open_transport(url);
  EXPECT_FALSE(port->message_boundaries());
  EXPECT_EQ(dynamic_cast<tr::SerialTransport&>(*port).baud(), 921600u);

  // Nothing to read: returns at once.
  std::array<std::uint8_t, 512> buffer{};
  EXPECT_EQ(port->read(buffer), 0u);

  // Frames written on the other end, one byte at a time for the first, come out of the parser.
  mav::Encoder encoder(1, 1);
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 10; ++i) {
    const auto f = frame_of_heartbeat(encoder);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  ASSERT_EQ(::write(master, stream.data(), stream.size()), static_cast<ssize_t>(stream.size()));
  mav::Parser parser;
  EXPECT_EQ(receive(*port, parser, 10).size(), 10u);

  // And the other way.
  const auto f = frame_of_heartbeat(encoder);
  ASSERT_TRUE(port->write(f));
  std::vector<std::uint8_t> got;
  pollfd p{master, POLLIN, 0};
  while (got.size() < f.size() && ::poll(&p, 1, 1000) > 0) {
    std::uint8_t b[256];
    const ssize_t n = ::read(master, b, sizeof b);
    if (n <= 0) break;
    got.insert(got.end(), b, b + n);
  }
  EXPECT_EQ(got, f);

  // A second opener is refused: busy, with what to do.
  const std::string busy = open_error(url);
  EXPECT_CONTAINS(busy, std::string("serial device '") + name + "' is busy");
  EXPECT_CONTAINS(busy, "fuser");
  port.reset();
  ::close(master);
}

TEST(TransportSerial, MissingForbiddenAndNonSerialDevicesAreInputErrors) {
  const std::string missing = open_error("serial:///dev/osprey-no-such-tty:57600");
  EXPECT_CONTAINS(missing, "serial device '/dev/osprey-no-such-tty' does not exist");
  EXPECT_CONTAINS(missing, "/dev/serial/by-id");
  // Permission: the text for EACCES (the test may run as root, which open(2) never refuses).
  const std::string denied = tr::serial_open_error("/dev/ttyACM0", EACCES);
  EXPECT_CONTAINS(denied, "permission denied opening serial device '/dev/ttyACM0'");
  EXPECT_CONTAINS(denied, "'dialout' group");
  EXPECT_CONTAINS(tr::serial_open_error("/dev/ttyACM0", EBUSY), "is busy");
  osprey::test::TempDir dir;
  const auto file = dir.write("not_a_tty", "x");
  EXPECT_CONTAINS(open_error("serial://" + file.string() + ":57600"), "is not a serial device");
}

TEST(TransportPty, AnEmulatorsPtyIsADriversSerialPort) {
  // The emulator's side: a pty pair; the driver's side: the slave as serial://PATH:BAUD.
  osprey::transport::PtyTransport emulator;
  EXPECT_EQ(emulator.url(), "pty://" + emulator.slave_path());
  auto driver = tr::open_transport("serial://" + emulator.slave_path() + ":921600");
  mav::Encoder autopilot(1, 1), companion(255, 191);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(emulator.write(frame_of_heartbeat(autopilot)));
  mav::Parser at_driver, at_emulator;
  EXPECT_EQ(receive(*driver, at_driver, 3).size(), 3u);
  ASSERT_TRUE(driver->write(frame_of_heartbeat(companion)));
  EXPECT_EQ(receive(emulator, at_emulator, 1), (std::vector<std::uint32_t>{0}));
  std::array<std::uint8_t, 64> buffer{};
  EXPECT_EQ(emulator.read(buffer), 0u);  // nothing more, and no wait
}
