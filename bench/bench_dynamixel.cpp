// The Dynamixel servo bus (framework/src/dynamixel/README.md): one driver cycle for three XM430s
// over a pseudo-terminal pair in one process, the driver's codec and bus master (osprey::dynamixel::
// Bus on a SerialTransport at 1 Mbaud, the slave) against the emulator's codec and servo chain
// (plugins/dynamixel_emulator/servo_chain.hpp, on the PtyTransport's master): SYNC_WRITE of three
// goal positions, SYNC_READ of present current, velocity and position of the three, the three
// status packets parsed. A pty has no baud rate: the time is the codecs' and the kernel's; the
// counter wire_us is what the cycle's bytes take on a 1 Mbit/s bus (10 bits a byte), the rest of
// the 4 ms budget of the 250 Hz loop.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "osprey/dynamixel/bus.hpp"
#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/transport/pty.hpp"
#include "osprey/transport/serial.hpp"
#include "servo_chain.hpp"

namespace {

namespace dxl = osprey::dynamixel;
namespace xm = osprey::dynamixel::xm430;
namespace emu = osprey::dynamixel_emulator;

void BM_DynamixelSyncCycle(benchmark::State& state, std::size_t n) {
  osprey::transport::PtyTransport pty;
  osprey::transport::SerialTransport serial("serial://" + pty.slave_path() + ":1000000");
  dxl::Bus bus(serial, 1'000'000'000);
  std::vector<emu::ServoChain::Servo> servos(n);
  std::vector<std::uint8_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) servos[i].id = ids[i] = static_cast<std::uint8_t>(i + 1);
  emu::ServoChain chain(servos);
  dxl::Parser servo_side(dxl::Accept::Instructions);
  std::vector<std::uint8_t> replies;
  replies.reserve(4096);
  std::array<std::uint8_t, dxl::kMaxPacketSize> write_packet{}, read_packet{};
  std::array<std::uint8_t, 1024> rx{};
  std::vector<std::uint8_t> goals(4 * n);
  const std::size_t read_n = dxl::encode_sync_read(read_packet, xm::kPresentBlock, xm::kPresentBlockLength, ids);
  std::uint32_t goal = 2048;
  std::size_t wire_bytes = 0;
  osprey::Time t = 0;
  // The servos' side: what is on the pty's master answered now.
  const auto serve = [&] {
    while (const std::size_t got = pty.read(rx)) {
      std::span<const std::uint8_t> in(rx.data(), got);
      while (const dxl::Packet* p = servo_side.next(in)) {
        chain.handle(*p, t, replies);
        if (!replies.empty()) pty.write(replies);
      }
    }
  };
  for (auto _ : state) {
    goal = goal == 2048 ? 2100 : 2048;
    for (std::size_t i = 0; i < n; ++i) dxl::put_u32(goals.data() + 4 * i, goal);
    const std::size_t write_n = dxl::encode_sync_write(write_packet, xm::kGoalPosition, 4, ids, goals);
    bus.begin(std::span<const std::uint8_t>(write_packet.data(), write_n), {}, t);
    bus.begin(std::span<const std::uint8_t>(read_packet.data(), read_n), ids, t);
    while (bus.poll(t) == dxl::Bus::State::Waiting) serve();
    if (bus.state() != dxl::Bus::State::Done) state.SkipWithError("a reply was lost");
    benchmark::DoNotOptimize(bus.reply(n - 1).params.data());
    wire_bytes = write_n + read_n + n * (dxl::kHeaderSize + 4 + xm::kPresentBlockLength);
    t += 4'000'000;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["wire_us"] = static_cast<double>(wire_bytes) * 10.0;  // 10 bits a byte at 1 Mbit/s: 10 us
}
BENCHMARK_CAPTURE(BM_DynamixelSyncCycle, 3servos, 3)->UseRealTime();

}  // namespace
