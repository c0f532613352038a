// A NatNet client's connection (framework/src/natnet/README.md): the handshake, keep-alive and
// reconnection of the natnet driver and `osprey natnet listen`, over osprey's UDP transport and the
// NatNet codec. Non-blocking: poll() drains at most max_datagrams_per_poll datagrams and never
// waits.
//
// Unicast (Motive's "Transmission Type: Unicast"): NAT_CONNECT to the server's command port every
// retry_period until SERVERINFO answers (its NatNet version decides how frames are parsed), then
// REQUEST_MODELDEF until MODELDEF answers (rigid-body names), then frames, which Motive sends to
// the socket that connected; NAT_KEEPALIVE every keepalive_period keeps them coming. Nothing from
// the server for server_timeout starts over (a restarted server). A frame that says "tracked
// models changed" asks for MODELDEF again.
// Multicast: the same handshake on the command port; frames arrive on the group, joined on the
// named interface (osprey/natnet/multicast.hpp); no keep-alive.
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "osprey/natnet/multicast.hpp"
#include "osprey/natnet/protocol.hpp"
#include "osprey/time.hpp"
#include "osprey/transport/udp.hpp"

namespace osprey::natnet {

/// udp://HOST:PORT, the server's command port (numeric IPv4 or localhost; port 1..65535). Throws
/// InputError naming the URL, the part, and the form expected.
sockaddr_in parse_server_url(std::string_view url);

struct ClientConfig {
  std::string server = "udp://127.0.0.1:1510";
  std::string local_address = "127.0.0.1";  ///< the interface that faces the server
  std::uint16_t local_port = 0;             ///< 0: any free port
  Time retry_period = 500'000'000;          ///< NAT_CONNECT / REQUEST_MODELDEF resent this often
  Time keepalive_period = 1'000'000'000;
  Time server_timeout = 2'000'000'000;  ///< silence this long while streaming: connect again
  std::uint64_t fallback_clock_hz = 0;  ///< frame ticks per second when SERVERINFO has none
  std::string multicast_group;          ///< empty: unicast
  std::string multicast_interface;
  std::uint16_t data_port = kDefaultDataPort;  ///< multicast only
  int max_datagrams_per_poll = 64;
};

/// What the connection delivers. Called from poll().
class ClientSink {
 public:
  virtual ~ClientSink() = default;
  virtual void on_server_info(const ServerInfo&) {}
  virtual void on_model_def(const ModelDef&) {}
  /// A frame of a connected, described stream; `latency_s` = (transmit - mid-exposure) / clock,
  /// the server's own latency, 0 when the clock frequency is unknown.
  virtual void on_frame(const Frame&, double latency_s) = 0;
};

class Client {
 public:
  enum class State { Connecting, Describing, Streaming };
  struct Counters {
    std::uint64_t connects_sent = 0;
    std::uint64_t model_requests_sent = 0;
    std::uint64_t keepalives_sent = 0;
    std::uint64_t reconnects = 0;     ///< silences that started the handshake over
    std::uint64_t frames = 0;         ///< delivered
    std::uint64_t frames_early = 0;   ///< before SERVERINFO and MODELDEF (ignored)
    std::uint64_t datagrams_cut = 0;  ///< longer than the receive buffer (refused)
    std::uint64_t writes_dropped = 0;
  };

  /// Opens the socket(s). Throws InputError naming the URL or address.
  Client(const ClientConfig& config, ClientSink& sink);
  ~Client();

  /// Drains what arrived (bounded), answers it, and sends what is due at `now`.
  void poll(Time now);

  State state() const { return state_; }
  bool ever_connected() const { return ever_connected_; }
  /// When the current handshake began (the first poll, or the last reconnect).
  Time connecting_since() const { return connecting_since_; }
  /// When anything last came from the server (nullopt: never).
  std::optional<Time> last_heard() const { return last_heard_; }
  const ServerInfo& server_info() const { return parser_.server_info(); }
  std::uint64_t clock_hz() const { return clock_hz_; }
  const Parser& parser() const { return parser_; }
  const Counters& counters() const { return counters_; }
  const std::string& server_url() const { return config_.server; }
  std::uint16_t local_port() const { return udp_->local_port(); }
  bool multicast() const { return multicast_ != nullptr; }

 private:
  void handle(std::span<const std::uint8_t> datagram, Time now);
  void send(std::size_t n);
  void start_handshake(Time now);

  ClientConfig config_;
  ClientSink& sink_;
  std::unique_ptr<transport::UdpTransport> udp_;
  std::unique_ptr<MulticastReceiver> multicast_;
  Parser parser_;
  State state_ = State::Connecting;
  bool started_ = false;
  bool ever_connected_ = false;
  Time connecting_since_ = 0;
  Time last_sent_ = 0;
  Time last_keepalive_ = 0;
  std::optional<Time> last_heard_;
  std::uint64_t clock_hz_ = 0;
  Counters counters_;
  std::array<std::uint8_t, kMaxPacketSize> in_{};
  std::array<std::uint8_t, 512> out_{};
};

const char* state_name(Client::State s);

}  // namespace osprey::natnet
