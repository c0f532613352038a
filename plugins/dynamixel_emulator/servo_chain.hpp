// A chain of emulated XM430 servos on one Protocol 2.0 bus, sans I/O (README.md): instruction
// packets in, status packets out, each servo a control table (the XM430's addresses, little
// endian) with the behaviour the driver relies on: PING with the model number and firmware, READ,
// WRITE (EEPROM locked while the torque is on, goals beyond the position limits refused, read-only
// registers), SYNC_READ answered in the order asked, SYNC_WRITE, REBOOT (clears a hardware error),
// the alert bit while Hardware Error Status is set (an overload also turns the torque off, as on
// the real servo). The position profile (Profile Velocity) moves the setpoint the plant follows
// toward the goal; present position, velocity and current come from the plant (set_present()).
// Faults: a servo that does not reply, CRC errors at a rate, an overload at a time.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/time.hpp"

namespace osprey::dynamixel_emulator {

namespace xm430 = osprey::dynamixel::xm430;

struct ServoFaults {
  bool no_reply = false;           ///< never answers (a servo off the bus)
  double no_reply_after_s = -1.0;  ///< >= 0: stops answering at this time (a connector coming loose)
  double overload_after_s = -1.0;  ///< >= 0: Hardware Error Status overload from this time on
};

class ServoChain {
 public:
  struct Servo {
    std::uint8_t id = 1;
    std::uint16_t model_number = xm430::kModelW350;
    std::uint8_t firmware = 46;
    ServoFaults faults;
  };

  /// `crc_error_rate`: the fraction of status packets sent with a corrupted CRC (seeded, so a run
  /// repeats).
  ServoChain(std::vector<Servo> servos, double crc_error_rate = 0.0, std::uint64_t seed = 1);

  /// Handles one instruction (from osprey::dynamixel::Parser with Accept::Instructions) at `now`;
  /// the replies (if any) are appended to `out` (cleared first).
  void handle(const dynamixel::Packet& packet, Time now, std::vector<std::uint8_t>& out);
  /// Advances the profiles and the faults by `dt` [s] at `now`.
  void update(Time now, double dt);

  std::size_t size() const { return tables_.size(); }
  /// Present position [ticks], velocity [units] and current [units] of servo `i` (config order), from the plant.
  void set_present(std::size_t i, std::int32_t ticks, std::int32_t velocity, std::int16_t current);
  /// The position the plant should hold [ticks] (the profiled goal), and whether the torque is on.
  std::int32_t setpoint(std::size_t i) const { return setpoint_[i]; }
  bool torque_on(std::size_t i) const { return tables_[i][xm430::kTorqueEnable] != 0; }
  std::uint8_t operating_mode(std::size_t i) const { return tables_[i][xm430::kOperatingMode]; }
  std::int32_t goal(std::size_t i) const;
  std::int16_t goal_current(std::size_t i) const;
  std::int16_t current_limit(std::size_t i) const;
  std::uint8_t hardware_error(std::size_t i) const { return tables_[i][xm430::kHardwareErrorStatus]; }

  struct Counters {
    std::uint64_t instructions = 0;
    std::uint64_t replies = 0;
    std::uint64_t crc_errors_injected = 0;
    std::uint64_t not_answered = 0;  ///< instructions to a servo with the no-reply fault
  };
  const Counters& counters() const { return counters_; }

 private:
  using Table = std::array<std::uint8_t, xm430::kControlTableSize>;
  int index_of(std::uint8_t id) const;
  bool silent(std::size_t i, Time now) const {
    const ServoFaults& f = servos_[i].faults;
    return f.no_reply || (f.no_reply_after_s >= 0 && to_seconds(now) >= f.no_reply_after_s);
  }
  void reply(std::size_t i, std::uint8_t error, std::span<const std::uint8_t> params, std::vector<std::uint8_t>& out);
  std::uint8_t read(std::size_t i, std::uint16_t address, std::uint16_t length, std::span<const std::uint8_t>& data);
  std::uint8_t write(std::size_t i, std::uint16_t address, std::span<const std::uint8_t> data);
  void reset_table(std::size_t i);
  std::int32_t get32(std::size_t i, std::uint16_t address) const;
  void set32(std::size_t i, std::uint16_t address, std::int32_t v);

  std::vector<Servo> servos_;
  std::vector<Table> tables_;
  std::vector<std::int32_t> setpoint_;
  std::vector<double> setpoint_exact_;
  double crc_error_rate_;
  std::mt19937_64 rng_;
  std::array<std::uint8_t, dynamixel::kMaxPacketSize> packet_{};
  Counters counters_;
};

}  // namespace osprey::dynamixel_emulator
