// A pseudo-terminal pair (osprey/transport/byte_transport.hpp): the master end as a non-blocking
// transport, and the slave end's path for the other side to open as a serial port
// (serial://PATH:BAUD). For emulators (an autopilot on a "serial port" in software-in-the-loop) and
// tests; Linux openpty(3).
#pragma once

#include <string>

#include "osprey/transport/byte_transport.hpp"

namespace osprey {
class Context;
}

namespace osprey::transport {

class PtyTransport final : public ByteTransport {
 public:
  /// Creates the pair; the slave is set raw (no echo, no line editing) until its opener configures
  /// it. Throws InputError when the system has no pseudo-terminal left.
  PtyTransport();
  ~PtyTransport() override;

  std::size_t read(std::span<std::uint8_t> buffer) override;
  bool write(std::span<const std::uint8_t> bytes) override;
  bool message_boundaries() const override { return false; }
  int native_handle() const override { return master_; }
  /// "pty:///dev/pts/N" (for messages).
  const std::string& url() const override { return url_; }
  const TransportStats& stats() const override { return stats_; }
  /// The slave's path (/dev/pts/N): the other side opens serial://PATH:BAUD.
  const std::string& slave_path() const { return slave_path_; }

  /// A stable name for the slave, as socat's link= gives one: a symbolic link `link` to
  /// slave_path(), so that a graph names serial://LINK:BAUD before the pty exists. The link's
  /// folder is made (mode 0700) when missing and must be a directory of this user's that nobody
  /// else may write (not a symbolic link: /tmp is everyone's); an old symbolic link at `link` (a
  /// run that died) is replaced, anything else there is refused. Removed with the transport when it
  /// still points here. Throws InputError naming the path and what is wrong.
  void link_slave(const std::string& link);

 private:
  int master_ = -1;
  int slave_ = -1;  ///< held open so that the master never sees a hang-up while no one has the slave
  std::string slave_path_;
  std::string url_;
  std::string link_;
  TransportStats stats_;
};

/// An emulator's pseudo-terminal made known: logged ("WHAT on the serial port /dev/pts/N") and its
/// slave's path written to <out>/<node>.serial_device (for the driver's side to find) when the run
/// has an output folder (a warning when the file cannot be written).
void announce_slave(const PtyTransport& pty, Context& context, const std::string& what);

}  // namespace osprey::transport
