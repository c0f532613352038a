// osprey natnet listen: bring-up of a motion-capture stream (plugins/natnet/README.md) before the
// driver runs on it. It connects as the natnet driver does (osprey::natnet::Client over osprey's
// hand-written NatNet codec, osprey/natnet/: Debian and npm package no NatNet library) and prints
// every rigid body of every frame as a JSON line, in osprey's z-up world after the up-axis
// conversion. A server that never answers is an error naming it within --timeout (exit 1), not a
// hang; a URL that does not parse is exit 2 (osprey::InputError, in main).
#include <chrono>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "command.hpp"
#include "numbers.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/format.hpp"
#include "osprey/natnet/client.hpp"
#include "osprey/natnet/up_axis.hpp"
#include "osprey/value.hpp"

namespace osprey::cli {
namespace {

namespace nn = osprey::natnet;
using Clock = std::chrono::steady_clock;

struct NatNetArgs {
  std::string url;
  std::size_t count = 0;
  double timeout_s = 5.0;
  std::string up_axis = "y";
  std::string local_address = "127.0.0.1";
  std::string multicast_group;
  std::string multicast_interface;
};

class Printer final : public nn::ClientSink {
 public:
  Printer(nn::UpAxis up, Clock::time_point start) : up_(up), start_(start) {}
  void on_server_info(const nn::ServerInfo& s) override {
    std::cerr << "connected: " << s.app_name << " " << int(s.app_version[0]) << "." << int(s.app_version[1])
              << ", NatNet " << s.natnet.text()
              << (s.has_connection_info ? ", clock " + std::to_string(s.clock_frequency) + " Hz" : ", clock unknown")
              << "\n";
  }
  void on_model_def(const nn::ModelDef& m) override {
    names_.clear();
    for (const auto& d : m.rigid_bodies) names_[d.id] = d.name;
    std::cerr << "rigid bodies:";
    for (const auto& d : m.rigid_bodies) std::cerr << " " << d.name << " (" << d.id << ")";
    std::cerr << (m.rigid_bodies.empty() ? " none" : "") << "\n";
  }
  void on_frame(const nn::Frame& f, double latency_s) override {
    const double now = std::chrono::duration<double>(Clock::now() - start_).count();
    for (const nn::RigidBody& b : f.bodies()) {
      const nn::WorldPose w = nn::to_world(up_, b);
      nlohmann::ordered_json j;
      const auto name = names_.find(b.id);
      j["name"] = name != names_.end() ? name->second : std::string();
      j["id"] = b.id;
      j["frame"] = f.frame_number;
      j["position"] = {w.position.x() + 0.0, w.position.y() + 0.0, w.position.z() + 0.0};  // + 0.0: no -0
      j["orientation"] = {w.orientation[0] + 0.0, w.orientation[1] + 0.0, w.orientation[2] + 0.0,
                          w.orientation[3] + 0.0};
      j["tracked"] = b.tracking_valid();
      j["mean_error"] = b.mean_error;
      j["stamp"] = now - latency_s;
      j["latency_ms"] = latency_s * 1e3;
      std::cout << j.dump() << "\n";
    }
    std::cout << std::flush;
    ++frames_;
  }
  std::size_t frames() const { return frames_; }

 private:
  nn::UpAxis up_;
  Clock::time_point start_;
  std::map<std::int32_t, std::string> names_;
  std::size_t frames_ = 0;
};

std::string hint() {
  return "is Motive streaming (Streaming pane: Broadcast Frame Data on, Transmission Type Unicast, or "
         "--multicast-group and --multicast-interface), the Local Interface the address in the URL, the Command "
         "Port its port, and the firewall open for UDP?";
}

int listen(const NatNetArgs& a) {
  nn::UpAxis up = nn::UpAxis::Y;
  nn::parse_up_axis(a.up_axis, up);
  nn::ClientConfig config;
  config.server = a.url;
  config.local_address = a.local_address;
  config.multicast_group = a.multicast_group;
  config.multicast_interface = a.multicast_interface;
  config.server_timeout = from_seconds(a.timeout_s);
  config.retry_period = from_seconds(std::min(0.5, a.timeout_s / 4));
  const auto start = Clock::now();
  Printer printer(up, start);
  nn::Client client(config, printer);  // InputError (exit 2) naming the URL
  const auto since = [&] { return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count(); };
  const Time timeout = from_seconds(a.timeout_s);
  Time last_progress = 0;
  std::size_t frames_before = 0;
  nn::Client::State state_before = nn::Client::State::Connecting;
  while (a.count == 0 || printer.frames() < a.count) {
    const Time now = since();
    client.poll(now);
    if (client.state() != state_before || printer.frames() != frames_before) {
      state_before = client.state();
      frames_before = printer.frames();
      last_progress = now;
    }
    if (a.count != 0 && printer.frames() >= a.count) break;
    if (now - last_progress > timeout) {
      const std::string within = " within " + format_significant(a.timeout_s) + " s";
      std::cerr << "error: ";
      if (!client.ever_connected())
        std::cerr << "no SERVERINFO from NatNet server " << a.url << within << ": " << hint() << "\n";
      else if (client.state() != nn::Client::State::Streaming)
        std::cerr << "NatNet server " << a.url << " (" << client.server_info().app_name << ", NatNet "
                  << client.server_info().natnet.text() << ") sent no MODELDEF" << within << "\n";
      else
        std::cerr << "no " << (printer.frames() == 0 ? "" : "further ") << "FRAMEOFDATA from NatNet server " << a.url
                  << within << " (" << client.parser().stats().refused() << " datagrams refused): is the timeline "
                  << "playing, or live, and something tracked?\n";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const nn::Stats& s = client.parser().stats();
  if (s.refused() > 0)
    std::cerr << s.refused() << " datagrams refused (" << s.truncated << " truncated, " << s.oversized << " oversized, "
              << s.malformed << " malformed, " << s.unknown_ids << " unknown ids, " << s.unsupported
              << " of an unsupported version)\n";
  return 0;
}

}  // namespace

void add_natnet_commands(CLI::App& app, Action& selected) {
  CLI::App* cmd = app.add_subcommand("natnet", "OptiTrack Motive (NatNet 3.x/4.x) bring-up: listen");
  cmd->require_subcommand(1);
  static NatNetArgs args;
  CLI::App* listen_cmd =
      add_command(*cmd, "listen", "Connect to a NatNet server and print its rigid bodies as JSON lines (z-up world)",
                  selected, [] { return listen(args); });
  listen_cmd->add_option("url", args.url, "the server's command port: udp://HOST:PORT (e.g. udp://127.0.0.1:1510)")
      ->required();
  listen_cmd->add_option("--count", args.count, "stop after this many frames (default: until interrupted)");
  listen_cmd->add_option("--timeout", args.timeout_s, "exit 1 when the server is silent this many seconds (default 5)")
      ->check(seconds_option(limits::kMaxWaitSeconds));
  listen_cmd->add_option("--up-axis", args.up_axis, "Motive's Streaming > Up Axis: y (default) or z")
      ->check(CLI::IsMember({"y", "z"}));
  listen_cmd->add_option("--local-address", args.local_address,
                         "this machine's address facing the server (default 127.0.0.1)");
  listen_cmd->add_option("--multicast-group", args.multicast_group,
                         "frames on this multicast group (e.g. 239.255.42.99)");
  listen_cmd->add_option("--multicast-interface", args.multicast_interface,
                         "the local interface address the group is joined on (required with --multicast-group)");
}

}  // namespace osprey::cli
