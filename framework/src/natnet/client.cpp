// The NatNet client connection (osprey/natnet/client.hpp).
#include "osprey/natnet/client.hpp"

#include <arpa/inet.h>

#include <charconv>

#include "osprey/value.hpp"

namespace osprey::natnet {

namespace {

constexpr std::string_view kServerForm = "udp://HOST:PORT, the server's command port (e.g. udp://127.0.0.1:1510)";

[[noreturn]] void bad_server(std::string_view url, const std::string& why) {
  throw InputError("NatNet server URL '" + std::string(url) + "': " + why + "; expected " + std::string(kServerForm));
}

}  // namespace

sockaddr_in parse_server_url(std::string_view url) {
  if (!url.starts_with("udp://")) bad_server(url, "it does not start with udp://");
  const std::string_view rest = url.substr(6);
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) bad_server(url, "no ':PORT'");
  std::string host(rest.substr(0, colon));
  const std::string_view port_text = rest.substr(colon + 1);
  if (host == "localhost") host = "127.0.0.1";
  if (host.empty()) bad_server(url, "no host");
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (port_text.empty() || ec != std::errc() || end != port_text.data() + port_text.size() || port == 0 || port > 65535)
    bad_server(url, "port '" + std::string(port_text) + "' is not a number from 1 to 65535");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1)
    bad_server(url, "host '" + host + "' is not a numeric IPv4 address (names are not resolved)");
  return a;
}

const char* state_name(Client::State s) {
  switch (s) {
    case Client::State::Connecting: return "connecting";
    case Client::State::Describing: return "describing";
    case Client::State::Streaming: return "streaming";
  }
  return "?";
}

Client::Client(const ClientConfig& config, ClientSink& sink) : config_(config), sink_(sink) {
  const sockaddr_in server = parse_server_url(config_.server);
  char host[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &server.sin_addr, host, sizeof host);
  const std::string url = "udp://" + config_.local_address + ":" + std::to_string(config_.local_port) +
                          "?remote=" + host + ":" + std::to_string(ntohs(server.sin_port));
  udp_ = std::make_unique<transport::UdpTransport>(url);
  udp_->pin_remote();  // the server's address is known: nobody else redirects the keep-alives
  if (!config_.multicast_group.empty())
    multicast_ =
        std::make_unique<MulticastReceiver>(config_.multicast_group, config_.multicast_interface, config_.data_port);
}

Client::~Client() = default;

void Client::send(std::size_t n) {
  if (n == 0 || !udp_->write(std::span<const std::uint8_t>(out_.data(), n))) ++counters_.writes_dropped;
}

void Client::start_handshake(Time now) {
  state_ = State::Connecting;
  connecting_since_ = now;
  last_sent_ = now;
  send(encode_connect(out_, Version{4, 1, 0, 0}));
  ++counters_.connects_sent;
}

void Client::handle(std::span<const std::uint8_t> datagram, Time now) {
  const Kind kind = parser_.parse(datagram);
  if (kind == Kind::Refused) return;
  last_heard_ = now;
  switch (kind) {
    case Kind::ServerInfo: {
      const ServerInfo& s = parser_.server_info();
      clock_hz_ = s.has_connection_info && s.clock_frequency > 0 ? s.clock_frequency : config_.fallback_clock_hz;
      ever_connected_ = true;
      state_ = State::Describing;
      last_sent_ = now;
      send(encode_request_model_def(out_));
      ++counters_.model_requests_sent;
      sink_.on_server_info(s);
      break;
    }
    case Kind::ModelDef:
      if (state_ == State::Connecting) break;  // an answer to a request of before a restart
      state_ = State::Streaming;
      last_keepalive_ = now;
      sink_.on_model_def(parser_.model_def());
      break;
    case Kind::Frame: {
      if (state_ != State::Streaming) {
        ++counters_.frames_early;
        break;
      }
      const Frame& f = parser_.frame();
      double latency = 0.0;
      if (clock_hz_ > 0 && f.transmit >= f.mid_exposure)
        latency = static_cast<double>(f.transmit - f.mid_exposure) / static_cast<double>(clock_hz_);
      ++counters_.frames;
      sink_.on_frame(f, latency);
      if (f.models_changed()) {
        state_ = State::Describing;
        last_sent_ = now;
        send(encode_request_model_def(out_));
        ++counters_.model_requests_sent;
      }
      break;
    }
    default: break;
  }
}

void Client::poll(Time now) {
  if (!started_) {
    started_ = true;
    start_handshake(now);
  }
  for (int i = 0; i < config_.max_datagrams_per_poll; ++i) {
    const std::uint64_t cut_before = udp_->stats().truncated_reads;
    const std::size_t n = udp_->read(in_);
    if (n == 0) break;
    if (udp_->stats().truncated_reads != cut_before) {
      ++counters_.datagrams_cut;
      continue;
    }
    handle({in_.data(), n}, now);
  }
  if (multicast_) {
    for (int i = 0; i < config_.max_datagrams_per_poll; ++i) {
      bool cut = false;
      const std::size_t n = multicast_->read(in_, cut);
      if (n == 0) break;
      if (cut) {
        ++counters_.datagrams_cut;
        continue;
      }
      handle({in_.data(), n}, now);
    }
  }
  switch (state_) {
    case State::Connecting:
      if (now - last_sent_ >= config_.retry_period) {
        last_sent_ = now;
        send(encode_connect(out_, Version{4, 1, 0, 0}));
        ++counters_.connects_sent;
      }
      break;
    case State::Describing:
      if (now - last_sent_ >= config_.retry_period) {
        last_sent_ = now;
        send(encode_request_model_def(out_));
        ++counters_.model_requests_sent;
      }
      break;
    case State::Streaming:
      if (!multicast_ && now - last_keepalive_ >= config_.keepalive_period) {
        last_keepalive_ = now;
        send(encode_keep_alive(out_));
        ++counters_.keepalives_sent;
      }
      break;
  }
  if (state_ != State::Connecting && last_heard_ && now - *last_heard_ > config_.server_timeout) {
    ++counters_.reconnects;
    start_handshake(now);
  }
}

}  // namespace osprey::natnet
