// osprey px4 status / listen: bring-up checks of a PX4 link (docs/px4.md) before a first flight.
// Both speak MAVLink through osprey's hand-written codec (osprey/mavlink/, Debian packages no MAVLink
// library) and the same protocol class as the px4 driver (osprey/mavlink/px4_link.hpp), as a ground
// station (system 255, component 190, HEARTBEAT type GCS) so that a running driver is not disturbed.
// A PX4 that never answers is an error within --timeout (exit 1), not a hang.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>

#include "command.hpp"
#include "numbers.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/format.hpp"
#include "osprey/mavlink/frame.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4_link.hpp"
#include "osprey/mavlink/signing.hpp"
#include "osprey/transport/byte_transport.hpp"

namespace osprey::cli {
namespace {

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;
using Clock = std::chrono::steady_clock;

struct Px4Args {
  std::string url;
  std::string signing_key;
  double timeout_s = 5.0;
  double window_s = 2.0;
  std::size_t count = 0;
  int system_id = 255;
  int component_id = 190;
};

std::optional<mav::SigningKey> key_of(const Px4Args& a) {
  if (a.signing_key.empty()) return std::nullopt;
  return mav::load_signing_key(a.signing_key);
}

Time since(Clock::time_point start) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
}

std::string no_answer(const std::string& url, double timeout_s, const char* what) {
  return std::string("no ") + what + " on " + url + " within " + format_significant(timeout_s) +
         " s: is the autopilot powered and sending to this address? (PX4 SITL sends its offboard link to "
         "udp://127.0.0.1:14540; a serial port needs the autopilot's baud rate, e.g. serial:///dev/ttyACM0:921600; "
         "with signing, both ends need the same key; --timeout S waits longer)";
}

const char* type_name(int type) {
  switch (type) {
    case 1: return "FIXED_WING";
    case 2: return "QUADROTOR";
    case 13: return "HEXAROTOR";
    case 14: return "OCTOROTOR";
    case 6: return "GCS";
    case 18: return "ONBOARD_CONTROLLER";
    default: return "MAV_TYPE";
  }
}

int status(const Px4Args& a) {
  px4::LinkConfig config;
  config.system_id = static_cast<std::uint8_t>(a.system_id);
  config.component_id = static_cast<std::uint8_t>(a.component_id);
  config.heartbeat_type = px4::kTypeGcs;
  config.message_rates.clear();  // observe what the autopilot streams, change nothing
  config.signing_key = key_of(a);
  const auto transport = transport::open_transport(a.url);
  px4::Link link(*transport, config);
  const auto start = Clock::now();
  const Time timeout = from_seconds(a.timeout_s);
  Time connected_at = -1;
  std::array<std::uint64_t, 16> counts_at_connect{};
  const auto& table = mav::common_messages();
  while (true) {
    const Time now = since(start);
    link.poll(now);
    link.update(now);
    if (connected_at < 0 && link.connected()) {
      connected_at = now;
      for (std::size_t i = 0; i < table.size(); ++i) counts_at_connect[i] = link.received_count(table[i].id);
    }
    if (connected_at < 0 && now > timeout) {
      std::cerr << "error: " << no_answer(a.url, a.timeout_s, "HEARTBEAT from an autopilot") << "\n";
      const auto& ps = link.parser().stats();
      if (ps.frames + ps.refused_frames() + ps.garbage_bytes > 0)
        std::cerr << "  (received " << ps.frames << " frames of other systems or components, " << ps.refused_frames()
                  << " refused frames (" << ps.bad_crc << " bad CRC, " << ps.unsigned_refused << " unsigned, "
                  << ps.bad_signature << " bad signature), " << ps.garbage_bytes << " garbage bytes)\n";
      return 1;
    }
    if (connected_at >= 0 && now - connected_at >= from_seconds(a.window_s)) break;
    transport->wait_readable(std::chrono::milliseconds(10));
  }
  const Time now = since(start);
  const double window = to_seconds(now - connected_at);
  const auto& id = link.identity();
  const auto& hb = link.autopilot_heartbeat();
  std::cout << "autopilot  system " << int(id.system_id) << ", component " << int(id.component_id) << ": "
            << (id.autopilot == px4::kAutopilotPx4 ? "PX4" : "autopilot") << " (MAV_AUTOPILOT " << int(id.autopilot)
            << "), " << type_name(id.type) << " (" << int(id.type) << "), MAVLink version " << int(id.mavlink_version)
            << "\n";
  std::cout << "mode       " << px4::mode_name(hb.custom_mode) << "\n";
  std::cout << "armed      " << (link.armed() ? "yes" : "no") << "\n";
  std::cout << "state      " << px4::system_state_name(hb.system_status) << "\n";
  std::cout << "landed     "
            << (link.landed_state() == 0 ? std::string("unknown (no EXTENDED_SYS_STATE)")
                                         : px4::landed_state_name(static_cast<std::uint8_t>(link.landed_state())))
            << "\n";
  const auto& bat = link.battery();
  const auto num = [](double v, const char* unit, double scale = 1.0, int digits = 2) {
    return std::isnan(v) ? std::string("?") : format_fixed(v * scale, digits) + unit;
  };
  std::cout << "battery    " << num(bat.voltage_v, " V") << ", " << num(bat.current_a, " A") << ", "
            << num(bat.remaining, " %", 100.0, 0) << "\n";
  if (link.clock_synced())
    std::cout << "clock      offset " << format_fixed(to_seconds(link.clock_offset_ns()), 6) << " s (round trip "
              << format_fixed(to_seconds(link.clock_offset_rtt_ns()) * 1e3, 2) << " ms)\n";
  else
    std::cout << "clock      no TIMESYNC answer\n";
  std::cout << "messages   over " << format_fixed(window, 1) << " s:\n";
  bool any = false;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const std::uint64_t n = link.received_count(table[i].id) - counts_at_connect[i];
    if (n == 0) continue;
    any = true;
    char line[96];
    std::snprintf(line, sizeof line, "  %-22s %8.1f Hz\n", std::string(table[i].name).c_str(),
                  static_cast<double>(n) / window);
    std::cout << line;
  }
  if (!any) std::cout << "  (none)\n";
  const auto& ps = link.parser().stats();
  std::cout << "link       " << ps.frames << " frames, " << ps.bad_crc << " bad CRC, " << ps.refused_frames()
            << " refused, " << ps.garbage_bytes << " garbage bytes, " << link.stats().frames_sent << " sent\n";
  return 0;
}

/// A MAVLink message's fields as JSON (arrays of numbers as arrays, char arrays as strings).
struct JsonFields {
  nlohmann::ordered_json& out;
  template <class F>
  void operator()(std::string_view name, const F& f) {
    const std::string key(name);
    if constexpr (std::is_same_v<F, std::array<char, 50>>) {
      std::size_t n = 0;
      while (n < f.size() && f[n] != '\0') ++n;
      out[key] = std::string(f.data(), n);
    } else if constexpr (requires { f.size(); }) {
      nlohmann::ordered_json arr = nlohmann::ordered_json::array();
      for (const auto& x : f) arr.push_back(+x);
      out[key] = arr;
    } else {
      out[key] = +f;  // promote the 8-bit ones to numbers
    }
  }
};

int listen(const Px4Args& a) {
  const auto key = key_of(a);
  const auto transport = transport::open_transport(a.url);
  mav::Parser parser(mav::ParserConfig{.signing_key = key});
  mav::Encoder encoder(static_cast<std::uint8_t>(a.system_id), static_cast<std::uint8_t>(a.component_id));
  if (key) encoder.enable_signing(*key, 0);
  std::array<std::uint8_t, 2048> in;
  std::array<std::uint8_t, mav::kMaxFrameLength> out;
  const auto start = Clock::now();
  Time last_frame = 0, next_heartbeat = 0;
  std::size_t printed = 0;
  const auto print = [&](const mav::Frame& f, Time now) {
    nlohmann::ordered_json j;
    j["t"] = to_seconds(now);
    j["sys"] = f.system_id;
    j["comp"] = f.component_id;
    j["seq"] = f.sequence;
    j["id"] = f.message_id;
    j["msg"] = std::string(f.info->name);
    if (f.is_signed) j["signed"] = true;
    nlohmann::ordered_json fields = nlohmann::ordered_json::object();
    mav::visit(f, [&](const auto& m) {
      using M = std::remove_cvref_t<decltype(m)>;
      M::fields(m, JsonFields{fields});
    });
    j["fields"] = fields;
    std::cout << j.dump() << "\n" << std::flush;
    last_frame = now;
    ++printed;
  };
  while (a.count == 0 || printed < a.count) {
    const Time now = since(start);
    if (now >= next_heartbeat) {  // present ourselves, so that a link with a remote starts talking
      mav::Heartbeat hb;
      hb.type = px4::kTypeGcs;
      hb.autopilot = px4::kAutopilotInvalid;
      hb.system_status = static_cast<std::uint8_t>(px4::SystemState::Active);
      transport->write({out.data(), encoder.encode(hb, out)});
      next_heartbeat = now + kNanosecondsPerSecond;
    }
    while (const std::size_t n = transport->read(in)) {
      std::span<const std::uint8_t> rest(in.data(), n);
      while (const mav::Frame* f = parser.next(rest))
        if (a.count == 0 || printed < a.count) print(*f, since(start));
      if (transport->message_boundaries())
        while (const mav::Frame* f = parser.finish())
          if (a.count == 0 || printed < a.count) print(*f, since(start));
    }
    if (a.count != 0 && printed >= a.count) break;
    if (since(start) - last_frame > from_seconds(a.timeout_s)) {
      std::cerr << "error: " << no_answer(a.url, a.timeout_s, printed == 0 ? "MAVLink frame" : "further MAVLink frame")
                << "\n";
      return 1;
    }
    transport->wait_readable(std::chrono::milliseconds(20));
  }
  return 0;
}

void add_common(CLI::App& sub, Px4Args& a) {
  sub.add_option("url", a.url, "udp://127.0.0.1:14540[?remote=HOST:PORT] or serial:///dev/ttyACM0:921600")->required();
  sub.add_option("--timeout", a.timeout_s,
                 "Exit 1 when the autopilot does not answer within this many seconds (status 5, listen 10)")
      ->check(seconds_option(limits::kMaxWaitSeconds));
  sub.add_option("--signing-key", a.signing_key, "MAVLink 2 signing key file (64 hex digits)");
  sub.add_option("--system-id", a.system_id, "Our MAVLink system id (default 255, a ground station)")
      ->check(integer_option(1, 255));
  sub.add_option("--component-id", a.component_id, "Our component id (default 190)")->check(integer_option(1, 255));
}

}  // namespace

void add_px4_commands(CLI::App& app, Action& selected) {
  CLI::App* px4_cmd = app.add_subcommand("px4", "PX4 bring-up over MAVLink: status, listen (docs/px4.md)");
  px4_cmd->require_subcommand(1);
  static Px4Args status_args;
  CLI::App* status_cmd =
      add_command(*px4_cmd, "status", "Print the autopilot's identity, mode, armed state, battery and message rates",
                  selected, [] { return status(status_args); });
  add_common(*status_cmd, status_args);
  status_cmd->add_option("--window", status_args.window_s, "Seconds to measure the message rates (default 2)")
      ->check(seconds_option(limits::kMaxWaitSeconds));
  static Px4Args listen_args;
  listen_args.timeout_s = 10.0;
  CLI::App* listen_cmd = add_command(*px4_cmd, "listen", "Print the decoded MAVLink messages as JSON lines", selected,
                                     [] { return listen(listen_args); });
  add_common(*listen_cmd, listen_args);
  listen_cmd->add_option("--count", listen_args.count, "Exit after this many messages")
      ->check(integer_option(1, 1000000000));
}

}  // namespace osprey::cli
