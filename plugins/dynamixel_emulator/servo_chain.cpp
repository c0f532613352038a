// The emulated XM430 chain (servo_chain.hpp).
#include "servo_chain.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace osprey::dynamixel_emulator {

namespace dxl = osprey::dynamixel;
namespace xm = osprey::dynamixel::xm430;

namespace {
/// Bytes that are read-only: the model, firmware, and every present value and status in RAM.
bool read_only(std::uint16_t address) {
  return address < xm::kFirmwareVersion + 1 || address == xm::kHardwareErrorStatus ||
         (address >= xm::kRealtimeTick && address < xm::kControlTableSize);
}
}  // namespace

ServoChain::ServoChain(std::vector<Servo> servos, double crc_error_rate, std::uint64_t seed)
    : servos_(std::move(servos)),
      tables_(servos_.size()),
      setpoint_(servos_.size(), xm::kCentreTick),
      setpoint_exact_(servos_.size(), xm::kCentreTick),
      crc_error_rate_(crc_error_rate),
      rng_(seed) {
  for (std::size_t i = 0; i < servos_.size(); ++i) reset_table(i);
}

void ServoChain::reset_table(std::size_t i) {
  Table& t = tables_[i];
  t.fill(0);
  dxl::put_u16(&t[xm::kModelNumber], servos_[i].model_number);
  t[xm::kFirmwareVersion] = servos_[i].firmware;
  t[xm::kId] = servos_[i].id;
  t[xm::kBaudRate] = 3;  // 1 Mbit/s
  t[xm::kReturnDelayTime] = 0;
  t[xm::kOperatingMode] = xm::kModePosition;
  t[xm::kTemperatureLimit] = 80;
  dxl::put_u16(&t[xm::kMaxVoltageLimit], 160);
  dxl::put_u16(&t[xm::kMinVoltageLimit], 95);
  dxl::put_u16(&t[xm::kCurrentLimit], static_cast<std::uint16_t>(xm::kMaxCurrentUnits));
  dxl::put_u32(&t[xm::kVelocityLimit], 200);
  dxl::put_u32(&t[xm::kMaxPositionLimit], xm::kMaxTick);
  dxl::put_u32(&t[xm::kMinPositionLimit], 0);
  t[xm::kShutdown] = 0x34;  // overheating, electrical shock, overload
  t[xm::kStatusReturnLevel] = 2;
  dxl::put_u16(&t[xm::kPresentInputVoltage], 120);
  t[xm::kPresentTemperature] = 35;
  set32(i, xm::kGoalPosition, get32(i, xm::kPresentPosition) == 0 ? xm::kCentreTick : get32(i, xm::kPresentPosition));
}

std::int32_t ServoChain::get32(std::size_t i, std::uint16_t address) const {
  return static_cast<std::int32_t>(dxl::get_u32(tables_[i], address));
}
void ServoChain::set32(std::size_t i, std::uint16_t address, std::int32_t v) {
  dxl::put_u32(&tables_[i][address], static_cast<std::uint32_t>(v));
}
std::int32_t ServoChain::goal(std::size_t i) const { return get32(i, xm::kGoalPosition); }
std::int16_t ServoChain::goal_current(std::size_t i) const {
  return static_cast<std::int16_t>(dxl::get_u16(tables_[i], xm::kGoalCurrent));
}
std::int16_t ServoChain::current_limit(std::size_t i) const {
  return static_cast<std::int16_t>(dxl::get_u16(tables_[i], xm::kCurrentLimit));
}

int ServoChain::index_of(std::uint8_t id) const {
  for (std::size_t i = 0; i < servos_.size(); ++i)
    if (tables_[i][xm::kId] == id) return static_cast<int>(i);
  return -1;
}

void ServoChain::set_present(std::size_t i, std::int32_t ticks, std::int32_t velocity, std::int16_t current) {
  set32(i, xm::kPresentPosition, ticks);
  set32(i, xm::kPresentVelocity, velocity);
  const std::int16_t limit = current_limit(i);
  dxl::put_u16(&tables_[i][xm::kPresentCurrent],
               static_cast<std::uint16_t>(std::clamp<std::int16_t>(current, static_cast<std::int16_t>(-limit), limit)));
  tables_[i][xm::kMoving] = std::abs(velocity) > 1 ? 1 : 0;
}

void ServoChain::update(Time now, double dt) {
  for (std::size_t i = 0; i < servos_.size(); ++i) {
    const ServoFaults& f = servos_[i].faults;
    if (f.overload_after_s >= 0 && to_seconds(now) >= f.overload_after_s &&
        !(tables_[i][xm::kHardwareErrorStatus] & xm::kHwOverload)) {
      tables_[i][xm::kHardwareErrorStatus] |= xm::kHwOverload;
      tables_[i][xm::kTorqueEnable] = 0;  // Shutdown: the servo lets go
    }
    dxl::put_u16(&tables_[i][xm::kRealtimeTick],
                 static_cast<std::uint16_t>((now / 1'000'000) % 32768));  // 1 ms, wrapping at 32767
    if (!torque_on(i)) {
      setpoint_exact_[i] = get32(i, xm::kPresentPosition);  // limp: the setpoint is where it is
    } else {
      // Profile Velocity: the setpoint moves toward the goal at most this fast (0: at once).
      const double goal_ticks = goal(i);
      const std::uint32_t pv = dxl::get_u32(tables_[i], xm::kProfileVelocity);
      if (pv == 0) {
        setpoint_exact_[i] = goal_ticks;
      } else {
        const double step = pv * 0.229 / 60.0 * 4096.0 * dt;
        const double e = goal_ticks - setpoint_exact_[i];
        setpoint_exact_[i] += std::clamp(e, -step, step);
      }
    }
    setpoint_[i] = static_cast<std::int32_t>(std::lround(setpoint_exact_[i]));
  }
}

void ServoChain::reply(std::size_t i, std::uint8_t error, std::span<const std::uint8_t> params,
                       std::vector<std::uint8_t>& out) {
  if (tables_[i][xm::kHardwareErrorStatus] != 0) error |= dxl::kErrorAlert;
  const std::size_t n = dxl::encode_status(packet_, tables_[i][xm::kId], error, params);
  if (n == 0) return;
  if (crc_error_rate_ > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < crc_error_rate_) {
    packet_[n - 1] ^= 0x5A;  // the CRC's high byte: a corrupted reply
    ++counters_.crc_errors_injected;
  }
  out.insert(out.end(), packet_.begin(), packet_.begin() + static_cast<std::ptrdiff_t>(n));
  ++counters_.replies;
}

std::uint8_t ServoChain::read(std::size_t i, std::uint16_t address, std::uint16_t length,
                              std::span<const std::uint8_t>& data) {
  if (length == 0 || std::size_t{address} + length > tables_[i].size()) return dxl::kErrorDataRange;
  data = std::span<const std::uint8_t>(tables_[i].data() + address, length);
  return 0;
}

std::uint8_t ServoChain::write(std::size_t i, std::uint16_t address, std::span<const std::uint8_t> data) {
  if (data.empty() || std::size_t{address} + data.size() > tables_[i].size()) return dxl::kErrorDataRange;
  for (std::size_t k = 0; k < data.size(); ++k)
    if (read_only(static_cast<std::uint16_t>(address + k))) return dxl::kErrorAccess;
  if (address < xm::kTorqueEnable && torque_on(i)) return dxl::kErrorAccess;  // EEPROM locked
  if (address == xm::kGoalPosition && data.size() == 4) {
    const auto g = static_cast<std::int32_t>(dxl::get_u32(data, 0));
    if (g < get32(i, xm::kMinPositionLimit) || g > get32(i, xm::kMaxPositionLimit)) return dxl::kErrorDataLimit;
  }
  if (address == xm::kGoalCurrent && data.size() == 2) {
    const auto c = static_cast<std::int16_t>(dxl::get_u16(data, 0));
    if (std::abs(c) > current_limit(i)) return dxl::kErrorDataLimit;
  }
  if (address == xm::kTorqueEnable && data[0] != 0 && tables_[i][xm::kHardwareErrorStatus] != 0)
    return dxl::kErrorResultFail;  // no torque until a REBOOT clears the error
  const bool torque_was_on = torque_on(i);
  std::memcpy(tables_[i].data() + address, data.data(), data.size());
  if (!torque_was_on && torque_on(i)) {
    setpoint_exact_[i] = get32(i, xm::kPresentPosition);
    set32(i, xm::kGoalPosition, get32(i, xm::kPresentPosition));  // torque on holds where it is
    if (address <= xm::kGoalPosition && address + data.size() >= xm::kGoalPosition + 4u)
      std::memcpy(tables_[i].data() + xm::kGoalPosition, data.data() + (xm::kGoalPosition - address), 4);
  }
  return 0;
}

void ServoChain::handle(const dxl::Packet& p, Time now, std::vector<std::uint8_t>& out) {
  out.clear();
  ++counters_.instructions;
  const auto params = p.params;
  if (p.id == dxl::kBroadcastId && (p.instruction == dxl::kSyncRead || p.instruction == dxl::kSyncWrite)) {
    if (params.size() < 4) return;
    const std::uint16_t address = dxl::get_u16(params, 0), length = dxl::get_u16(params, 2);
    if (p.instruction == dxl::kSyncRead) {
      for (std::size_t k = 4; k < params.size(); ++k) {
        const int i = index_of(params[k]);
        if (i < 0) continue;
        const auto u = static_cast<std::size_t>(i);
        if (silent(u, now)) {
          ++counters_.not_answered;
          continue;
        }
        std::span<const std::uint8_t> data;
        const std::uint8_t error = read(u, address, length, data);
        reply(u, error, data, out);
      }
    } else {
      for (std::size_t k = 4; k + 1 + length <= params.size(); k += 1 + std::size_t{length}) {
        const int i = index_of(params[k]);
        if (i >= 0 && !silent(static_cast<std::size_t>(i), now))
          (void)write(static_cast<std::size_t>(i), address, params.subspan(k + 1, length));
      }
    }
    return;
  }
  for (std::size_t u = 0; u < servos_.size(); ++u) {
    if (p.id != dxl::kBroadcastId && tables_[u][xm::kId] != p.id) continue;
    if (silent(u, now)) {
      ++counters_.not_answered;
      continue;
    }
    const bool answer = p.id != dxl::kBroadcastId || p.instruction == dxl::kPing;
    std::uint8_t error = 0;
    std::span<const std::uint8_t> data;
    std::array<std::uint8_t, 3> ping{};
    switch (p.instruction) {
      case dxl::kPing:
        dxl::put_u16(ping.data(), servos_[u].model_number);
        ping[2] = servos_[u].firmware;
        data = ping;
        break;
      case dxl::kRead:
        error = params.size() == 4 ? read(u, dxl::get_u16(params, 0), dxl::get_u16(params, 2), data)
                                   : dxl::kErrorDataLength;
        break;
      case dxl::kWrite:
        error = params.size() >= 3 ? write(u, dxl::get_u16(params, 0), params.subspan(2)) : dxl::kErrorDataLength;
        break;
      case dxl::kReboot: {
        const std::int32_t present = get32(u, xm::kPresentPosition);
        const std::int32_t velocity = get32(u, xm::kPresentVelocity);
        reset_table(u);
        set32(u, xm::kPresentPosition, present);
        set32(u, xm::kPresentVelocity, velocity);
        servos_[u].faults.overload_after_s = -1.0;  // a reboot clears the injected overload too
        break;
      }
      default: error = dxl::kErrorInstruction;
    }
    if (answer) reply(u, error, data, out);
  }
}

}  // namespace osprey::dynamixel_emulator
