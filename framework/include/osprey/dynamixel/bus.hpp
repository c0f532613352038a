// One Dynamixel bus master over a byte transport (osprey/transport): a transaction is one
// instruction packet and the status replies it expects, in order, within a timeout. Non-blocking
// (begin(), then poll() each step until Done or TimedOut) for a driver, and a waiting form
// (transact()) for the bring-up CLI and tests. No allocation after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "osprey/dynamixel/protocol.hpp"
#include "osprey/time.hpp"
#include "osprey/transport/byte_transport.hpp"

namespace osprey::dynamixel {

/// Servos one transaction can expect replies from, and parameter bytes kept per reply.
inline constexpr std::size_t kMaxReplies = 16;
inline constexpr std::size_t kMaxReplyParams = 64;

struct Reply {
  bool received = false;
  std::uint8_t id = 0;
  std::uint8_t error = 0;  ///< the status packet's ERR byte (alert bit 0x80, error code in the low bits)
  std::uint8_t size = 0;   ///< params kept (at most kMaxReplyParams)
  std::array<std::uint8_t, kMaxReplyParams> params{};

  std::span<const std::uint8_t> data() const { return {params.data(), size}; }
};

struct BusStats {
  std::uint64_t transactions = 0;   ///< instruction packets sent
  std::uint64_t completed = 0;      ///< transactions whose replies all arrived
  std::uint64_t timeouts = 0;       ///< transactions with replies missing at their deadline
  std::uint64_t replies = 0;        ///< status packets expected and received
  std::uint64_t missing = 0;        ///< replies expected and not received in time
  std::uint64_t unexpected = 0;     ///< status packets from an id not expected (or already answered)
  std::uint64_t error_status = 0;   ///< replies with an error code (low 7 bits of ERR)
  std::uint64_t alerts = 0;         ///< replies with the hardware alert bit
  std::uint64_t send_failures = 0;  ///< packets the transport did not take whole
};

class Bus {
 public:
  enum class State { Idle, Waiting, Done, TimedOut };

  /// `transport` must outlive the bus.
  Bus(transport::ByteTransport& transport, Time reply_timeout);

  /// Sends `packet` and waits (through poll()) for a status packet from each of `expect` in order
  /// (empty: no reply, e.g. SYNC_WRITE or a broadcast WRITE: Done at once). A transaction still
  /// waiting is abandoned (its missing replies counted). False when the transport refused the
  /// packet (the state is then TimedOut).
  bool begin(std::span<const std::uint8_t> packet, std::span<const std::uint8_t> expect, Time now);
  /// Reads what is there now and parses it: Done when every reply arrived, TimedOut past the
  /// deadline (missing replies counted; a partial packet counted truncated and dropped).
  State poll(Time now);
  State state() const { return state_; }
  /// The replies of the current (or last) transaction, in the order of `expect`.
  const Reply& reply(std::size_t i) const { return replies_[i]; }
  std::size_t expected() const { return expected_; }

  /// begin() then poll() until done, waiting on the transport (for the CLI and tests; never in a
  /// control loop). True when every reply arrived within the reply timeout.
  bool transact(std::span<const std::uint8_t> packet, std::span<const std::uint8_t> expect);

  void set_reply_timeout(Time t) { timeout_ = t; }
  const BusStats& stats() const { return stats_; }
  const Parser& parser() const { return parser_; }
  transport::ByteTransport& transport() { return transport_; }

 private:
  void accept(const Packet& p);
  void finish_wait(State end);

  transport::ByteTransport& transport_;
  Time timeout_;
  Parser parser_{Accept::Status};
  State state_ = State::Idle;
  Time deadline_ = 0;
  std::array<Reply, kMaxReplies> replies_{};
  std::size_t expected_ = 0;
  std::size_t next_ = 0;  ///< replies arrive in the order asked for: the one due next
  BusStats stats_;
  std::array<std::uint8_t, 1024> rx_{};
};

}  // namespace osprey::dynamixel
