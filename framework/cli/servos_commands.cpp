// osprey servos scan / move: bring-up of a Dynamixel bus (plugins/dynamixel/README.md) before the
// driver runs on it. Both speak Protocol 2.0 through osprey's hand-written codec and bus master
// (osprey/dynamixel/: Debian and npm package no Dynamixel library), over the serial transport.
// A bus on which nothing answers is an error within the timeout (exit 1), not a hang; input that
// does not parse, or a device that cannot be opened, exit 2 (osprey::InputError, in main).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>

#include "command.hpp"
#include "numbers.hpp"
#include "osprey/dynamixel/bus.hpp"
#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/format.hpp"
#include "osprey/transport/byte_transport.hpp"
#include "osprey/value.hpp"

namespace osprey::cli {
namespace {

namespace dxl = osprey::dynamixel;
namespace xm = osprey::dynamixel::xm430;

struct ServoArgs {
  std::string port;
  unsigned baud = 1000000;
  double timeout_s = 0.05;
  int first_id = 0;
  int last_id = 252;
  int id = -1;
  double position = 0.0;
  double current_limit = 0.5;
  double wait_s = 3.0;
};

/// PORT as a URL: serial://... as given, else a device path at --baud.
std::string url_of(const ServoArgs& a) {
  if (a.port.rfind("serial://", 0) == 0) return a.port;
  return "serial://" + a.port + ":" + std::to_string(a.baud);
}

std::string no_answer_hint(const std::string& url) {
  return "is the bus powered (a U2D2 does not power the servos), the baud rate the servos' (XM430 leave the "
         "factory at 57600: --baud 57600), the adapter's TTL/RS-485 switch right, and nothing else (the "
         "dynamixel driver) on " +
         url + "?";
}

Time steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class Session {
 public:
  explicit Session(const ServoArgs& a)
      : url_(url_of(a)), transport_(transport::open_transport(url_)), bus_(*transport_, from_seconds(a.timeout_s)) {}

  /// One instruction to `id` and its status; nullptr when it does not answer in time.
  const dxl::Reply* ask(std::size_t n, std::uint8_t id) {
    const std::uint8_t expect[1] = {id};
    if (!bus_.transact(std::span<const std::uint8_t>(out_.data(), n), expect)) return nullptr;
    return &bus_.reply(0);
  }
  const dxl::Reply* ping(std::uint8_t id) { return ask(dxl::encode_ping(out_, id), id); }
  const dxl::Reply* read(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
    return ask(dxl::encode_read(out_, id, address, length), id);
  }
  const dxl::Reply* write(std::uint8_t id, std::uint16_t address, std::uint32_t value, std::uint8_t size) {
    std::uint8_t data[4];
    dxl::put_u32(data, value);
    return ask(dxl::encode_write(out_, id, address, std::span<const std::uint8_t>(data, size)), id);
  }
  const std::string& url() const { return url_; }
  dxl::Bus& bus() { return bus_; }

 private:
  std::string url_;
  std::unique_ptr<transport::ByteTransport> transport_;
  dxl::Bus bus_;
  std::array<std::uint8_t, dxl::kMaxPacketSize> out_{};
};

std::string angle_text(std::int32_t ticks) {
  return std::to_string(ticks) + " (" + format_significant(xm::radians_from_ticks(ticks), 4) + " rad)";
}

int scan(const ServoArgs& a) {
  if (a.first_id > a.last_id)
    throw InputError("--from " + std::to_string(a.first_id) + " is above --to " + std::to_string(a.last_id));
  Session s(a);
  int found = 0;
  for (int id = a.first_id; id <= a.last_id; ++id) {
    const auto u = static_cast<std::uint8_t>(id);
    const dxl::Reply* r = s.ping(u);
    if (!r) continue;
    ++found;
    if (r->size < 3) {
      std::cout << "id " << id << "  answers PING with " << int(r->size) << " bytes (" << dxl::describe_error(r->error)
                << ")\n";
      continue;
    }
    const std::uint16_t model = dxl::get_u16(r->data(), 0);
    const int firmware = r->params[2];
    std::string line = "id " + std::to_string(id) + "  " + xm::model_name(model) + " (" + std::to_string(model) +
                       ")  firmware " + std::to_string(firmware);
    if (const dxl::Reply* p = s.read(u, xm::kPresentPosition, 4); p && p->size == 4)
      line += "  position " + angle_text(static_cast<std::int32_t>(dxl::get_u32(p->data(), 0)));
    if (r->error & dxl::kErrorAlert) {
      const dxl::Reply* h = s.read(u, xm::kHardwareErrorStatus, 1);
      line += "  HARDWARE ERROR: " + (h && h->size == 1 ? xm::hardware_error_text(h->params[0]) : std::string("?"));
    }
    std::cout << line << "\n";
  }
  if (found == 0) {
    const auto& ps = s.bus().parser().stats();
    std::cerr << "error: no servo answered PING " << a.first_id << ".." << a.last_id << " on " << s.url() << " within "
              << format_significant(a.timeout_s) << " s each: " << no_answer_hint(s.url()) << "\n";
    if (ps.refused() + ps.garbage_bytes > 0)
      std::cerr << "  (received " << ps.garbage_bytes << " bytes outside any packet and " << ps.refused()
                << " refused packets (" << ps.bad_crc << " bad CRC): another baud rate, or Protocol 1.0 servos?)\n";
    return 1;
  }
  std::cout << found << (found == 1 ? " servo" : " servos") << " on " << s.url() << "\n";
  return 0;
}

int move(const ServoArgs& a) {
  const double lo = xm::radians_from_ticks(0), hi = xm::radians_from_ticks(xm::kMaxTick);
  if (!std::isfinite(a.position) || a.position < lo || a.position > hi)
    throw InputError("--position " + format_significant(a.position) + " rad is outside the servo's range [" +
                     format_significant(lo, 5) + ", " + format_significant(hi, 5) + "] rad (0 at tick 2048)");
  Session s(a);
  const auto id = static_cast<std::uint8_t>(a.id);
  const std::string who = "servo " + std::to_string(a.id) + " on " + s.url();
  const dxl::Reply* r = s.ping(id);
  if (!r) {
    std::cerr << "error: " << who << " does not answer PING within " << format_significant(a.timeout_s)
              << " s: `osprey servos scan " << a.port << "` lists the ids on the bus; " << no_answer_hint(s.url())
              << "\n";
    return 1;
  }
  const auto check = [&](const dxl::Reply* reply, const char* what) {
    if (!reply) {
      std::cerr << "error: " << who << ": no answer to " << what << "\n";
      return false;
    }
    if (reply->error & dxl::kErrorMask) {
      std::cerr << "error: " << who << ": " << what << " refused: " << dxl::describe_error(reply->error) << "\n";
      return false;
    }
    return true;
  };
  // The torque limit: current-based position mode, with Goal Current = --current-limit.
  if (!check(s.write(id, xm::kTorqueEnable, 0, 1), "torque off") ||
      !check(s.write(id, xm::kOperatingMode, xm::kModeCurrentBasedPosition, 1), "operating mode 5") ||
      !check(s.write(id, xm::kGoalCurrent, static_cast<std::uint16_t>(xm::units_from_amperes(a.current_limit)), 2),
             "goal current") ||
      !check(s.write(id, xm::kTorqueEnable, 1, 1), "torque on"))
    return 1;
  const std::int32_t goal = xm::ticks_from_radians(a.position);
  if (!check(s.write(id, xm::kGoalPosition, static_cast<std::uint32_t>(goal), 4), "goal position")) return 1;
  const Time deadline = steady_ns() + from_seconds(a.wait_s);
  std::int32_t present = 0;
  while (true) {
    const dxl::Reply* p = s.read(id, xm::kPresentPosition, 4);
    if (p && p->size == 4) present = static_cast<std::int32_t>(dxl::get_u32(p->data(), 0));
    if (p && (p->error & dxl::kErrorAlert)) {
      const dxl::Reply* h = s.read(id, xm::kHardwareErrorStatus, 1);
      std::cerr << "error: " << who << ": hardware error "
                << (h && h->size == 1 ? xm::hardware_error_text(h->params[0]) : std::string("?"))
                << " while moving (the servo turned its torque off)\n";
      return 1;
    }
    if (std::abs(present - goal) <= 2) break;
    if (steady_ns() > deadline) {
      std::cerr << "error: " << who << " stopped at " << angle_text(present) << ", goal " << angle_text(goal)
                << " after " << format_significant(a.wait_s) << " s: blocked, or the current limit ("
                << format_significant(a.current_limit) << " A) too low for the load (--current-limit)\n";
      return 1;
    }
    s.bus().transport().wait_readable(std::chrono::milliseconds(10));
  }
  std::cout << who << " at " << angle_text(present) << " (goal " << angle_text(goal) << ", current limit "
            << format_significant(a.current_limit) << " A, torque on)\n";
  return 0;
}

/// A finite number in [lo, hi].
CLI::Validator real_option(double lo, double hi, const std::string& unit) {
  const std::string range = "[" + format_significant(lo) + ", " + format_significant(hi) + "] " + unit;
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double v = 0;
        const char* end = text.data() + text.size();
        const auto [p, ec] = std::from_chars(text.data(), end, v);
        if (ec == std::errc() && p == end && std::isfinite(v) && v >= lo && v <= hi) return {};
        return "expected a number in " + range + ", got '" + text + "'";
      },
      "NUMBER in " + range);
}

void add_common(CLI::App& sub, ServoArgs& a) {
  sub.add_option("port", a.port, "the bus: a device (/dev/ttyUSB0) or serial://DEVICE:BAUD")->required();
  sub.add_option("--baud", a.baud, "baud rate for a device path (default 1000000)")
      ->check(integer_option(9600, 4000000));
  sub.add_option("--timeout", a.timeout_s, "seconds to wait for each reply (scan 0.05, move 0.2)")
      ->check(seconds_option(60));
}

}  // namespace

void add_servos_commands(CLI::App& app, Action& selected) {
  CLI::App* cmd = app.add_subcommand("servos", "Dynamixel (Protocol 2.0) bus bring-up: scan, move");
  cmd->require_subcommand(1);
  static ServoArgs scan_args;
  CLI::App* scan_cmd = add_command(*cmd, "scan", "PING every id; print id, model, firmware and position", selected,
                                   [] { return scan(scan_args); });
  add_common(*scan_cmd, scan_args);
  scan_cmd->add_option("--from", scan_args.first_id, "first id (default 0)")->check(integer_option(0, 252));
  scan_cmd->add_option("--to", scan_args.last_id, "last id (default 252)")->check(integer_option(0, 252));
  static ServoArgs move_args;
  move_args.timeout_s = 0.2;
  CLI::App* move_cmd =
      add_command(*cmd, "move", "Move one servo to an angle with a current (torque) limit; leaves its torque on",
                  selected, [] { return move(move_args); });
  add_common(*move_cmd, move_args);
  move_cmd->add_option("--id", move_args.id, "the servo's id")->required()->check(integer_option(0, 252));
  move_cmd->add_option("--position", move_args.position, "servo angle [rad], 0 at tick 2048")
      ->required()
      ->check(real_option(-std::numbers::pi, std::numbers::pi, "rad"));
  move_cmd->add_option("--current-limit", move_args.current_limit, "Goal Current [A] (default 0.5)")
      ->check(real_option(0.01, 3.2, "A"));
  move_cmd->add_option("--wait", move_args.wait_s, "seconds to reach the goal (default 3)")->check(seconds_option(600));
}

}  // namespace osprey::cli
