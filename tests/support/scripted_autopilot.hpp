// A scripted PX4 for the px4 driver's tests: the autopilot side of the protocol written with
// osprey's MAVLink codec, on any ByteTransport (an in-memory pair for the deterministic unit tests,
// UDP on 127.0.0.1 for the integration tests). Time is given by the caller, in the autopilot's own
// clock's terms: its clock is the caller's plus clock_offset_ns.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4.hpp"
#include "osprey/time.hpp"
#include "osprey/transport/byte_transport.hpp"

namespace osprey::testing {

/// Two in-memory datagram queues: what one end writes, the other reads.
class MemoryTransport final : public transport::ByteTransport {
 public:
  MemoryTransport(std::deque<std::vector<std::uint8_t>>& in, std::deque<std::vector<std::uint8_t>>& out)
      : in_(in), out_(out) {}
  std::size_t read(std::span<std::uint8_t> buffer) override {
    if (in_.empty()) return 0;
    const std::vector<std::uint8_t> d = std::move(in_.front());
    in_.pop_front();
    const std::size_t n = std::min(d.size(), buffer.size());
    std::copy_n(d.begin(), n, buffer.begin());
    stats_.bytes_read += n;
    ++stats_.reads;
    return n;
  }
  bool write(std::span<const std::uint8_t> bytes) override {
    if (drop_writes) {
      ++stats_.writes_dropped;
      return false;
    }
    out_.emplace_back(bytes.begin(), bytes.end());
    stats_.bytes_written += bytes.size();
    return true;
  }
  bool message_boundaries() const override { return true; }
  int native_handle() const override { return -1; }
  const std::string& url() const override { return url_; }
  const transport::TransportStats& stats() const override { return stats_; }
  bool drop_writes = false;

 private:
  std::deque<std::vector<std::uint8_t>>& in_;
  std::deque<std::vector<std::uint8_t>>& out_;
  std::string url_ = "memory://";
  transport::TransportStats stats_;
};

/// A pair of MemoryTransports connected back to back.
struct MemoryLink {
  std::deque<std::vector<std::uint8_t>> to_driver, to_autopilot;
  MemoryTransport driver{to_driver, to_autopilot};
  MemoryTransport autopilot{to_autopilot, to_driver};
};

class ScriptedAutopilot {
 public:
  /// How the autopilot answers one MAV_CMD.
  struct CommandScript {
    int ignore_first = 0;  ///< attempts that get no answer
    std::uint8_t result = 0;
    std::string text;              ///< a STATUSTEXT with a refusal
    bool text_before_ack = false;  ///< sent before the COMMAND_ACK (else after it)
  };
  struct Received {
    Time at = 0;
    mavlink::Frame frame;
  };

  explicit ScriptedAutopilot(transport::ByteTransport& t, std::uint8_t system_id = 1, std::uint8_t component_id = 1)
      : transport_(t), encoder_(system_id, component_id) {}

  bool heartbeats = true;                          ///< sends its HEARTBEAT at 1 Hz
  std::int64_t clock_offset_ns = 0;                ///< its clock - the caller's
  Time reply_delay = 0;                            ///< every reply leaves this much later
  std::map<std::uint16_t, CommandScript> scripts;  ///< default: ACCEPTED
  std::uint32_t custom_mode = mavlink::px4::custom_mode(mavlink::px4::MainMode::Posctl);
  bool armed = false;
  std::vector<Received> received;         ///< every frame from the driver
  std::map<std::uint16_t, int> attempts;  ///< COMMAND_LONGs per MAV_CMD

  /// Handles what the driver sent, sends what is due at `now` (the caller's clock).
  void serve(Time now) {
    std::array<std::uint8_t, 2048> buf;
    while (const std::size_t n = transport_.read(buf)) {
      std::span<const std::uint8_t> rest(buf.data(), n);
      while (const mavlink::Frame* f = parser_.next(rest)) handle(*f, now);
      while (const mavlink::Frame* f = parser_.finish()) handle(*f, now);
    }
    if (heartbeats && now >= next_heartbeat_) {
      mavlink::Heartbeat hb;
      hb.type = mavlink::px4::kTypeQuadrotor;
      hb.autopilot = mavlink::px4::kAutopilotPx4;
      hb.custom_mode = custom_mode;
      hb.base_mode = static_cast<std::uint8_t>(mavlink::px4::kModeFlagCustomModeEnabled |
                                               (armed ? mavlink::px4::kModeFlagSafetyArmed : 0));
      hb.system_status =
          static_cast<std::uint8_t>(armed ? mavlink::px4::SystemState::Active : mavlink::px4::SystemState::Standby);
      send_now(hb);
      next_heartbeat_ = now + kNanosecondsPerSecond;
    }
    while (!delayed_.empty() && delayed_.front().first <= now) {
      transport_.write(delayed_.front().second);
      delayed_.pop_front();
    }
  }

  template <class M>
  void send_now(const M& m) {
    std::array<std::uint8_t, mavlink::kMaxFrameLength> out;
    transport_.write({out.data(), encoder_.encode(m, out)});
  }
  template <class M>
  void send_later(const M& m, Time at) {
    std::array<std::uint8_t, mavlink::kMaxFrameLength> out;
    const std::size_t n = encoder_.encode(m, out);
    delayed_.emplace_back(at, std::vector<std::uint8_t>(out.begin(), out.begin() + static_cast<long>(n)));
  }

  /// The frames received of message M, decoded.
  template <class M>
  std::vector<M> all() const {
    std::vector<M> out;
    for (const auto& r : received)
      if (auto m = mavlink::decode<M>(r.frame)) out.push_back(*m);
    return out;
  }
  template <class M>
  std::vector<Time> times() const {
    std::vector<Time> out;
    for (const auto& r : received)
      if (r.frame.message_id == M::kInfo.id) out.push_back(r.at);
    return out;
  }

 private:
  void handle(const mavlink::Frame& f, Time now) {
    received.push_back({now, f});
    namespace px4 = mavlink::px4;
    if (auto c = mavlink::decode<mavlink::CommandLong>(f)) {
      const int attempt = attempts[c->command]++;
      CommandScript s;
      if (auto it = scripts.find(c->command); it != scripts.end()) s = it->second;
      if (attempt < s.ignore_first) return;
      const Time at = now + reply_delay;
      mavlink::Statustext text;
      text.severity = static_cast<std::uint8_t>(px4::Severity::Critical);
      text.set_text(s.text);
      if (!s.text.empty() && s.text_before_ack) send_later(text, at);
      mavlink::CommandAck ack;
      ack.command = c->command;
      ack.result = s.result;
      ack.target_system = f.system_id;
      ack.target_component = f.component_id;
      send_later(ack, at);
      if (!s.text.empty() && !s.text_before_ack) send_later(text, at + reply_delay + kNanosecondsPerSecond / 20);
      if (s.result == static_cast<std::uint8_t>(px4::Result::Accepted)) {
        if (c->command == px4::kCmdDoSetMode)
          custom_mode = px4::custom_mode(static_cast<px4::MainMode>(static_cast<int>(c->param2)));
        if (c->command == px4::kCmdComponentArmDisarm) armed = c->param1 > 0.5f;
        if (c->command == px4::kCmdNavLand) custom_mode = px4::custom_mode(px4::MainMode::Auto, px4::AutoSubMode::Land);
        next_heartbeat_ = at;  // PX4 sends a HEARTBEAT soon after a state change
      }
    } else if (auto ts = mavlink::decode<mavlink::Timesync>(f)) {
      if (ts->tc1 != 0) return;
      mavlink::Timesync reply;
      reply.tc1 = now + reply_delay / 2 + clock_offset_ns;  // the request arrives half-way
      reply.ts1 = ts->ts1;
      reply.target_system = f.system_id;
      reply.target_component = f.component_id;
      send_later(reply, now + reply_delay);
    }
  }

  transport::ByteTransport& transport_;
  mavlink::Encoder encoder_;
  mavlink::Parser parser_;
  Time next_heartbeat_ = 0;
  std::deque<std::pair<Time, std::vector<std::uint8_t>>> delayed_;
};

}  // namespace osprey::testing
