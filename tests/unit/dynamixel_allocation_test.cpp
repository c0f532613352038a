// Nothing on the Dynamixel driver's hot path allocates: encoding SYNC_WRITE and SYNC_READ, the bus
// master's transaction (begin, poll, the parser) and the serial transport, against three servos
// answered from pre-encoded status packets on a pseudo-terminal's master.
#include <gtest/gtest.h>

#include <array>

#include "allocation_counter.hpp"
#include "osprey/dynamixel/bus.hpp"
#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/transport/pty.hpp"
#include "osprey/transport/serial.hpp"

namespace dxl = osprey::dynamixel;
namespace xm = osprey::dynamixel::xm430;
using osprey::test::allocation_count;

TEST(DynamixelAllocation, SyncCycleAllocatesNothing) {
  osprey::transport::PtyTransport pty;
  osprey::transport::SerialTransport serial("serial://" + pty.slave_path() + ":1000000");
  dxl::Bus bus(serial, 1'000'000'000);
  const std::array<std::uint8_t, 3> ids = {1, 2, 3};
  std::array<std::array<std::uint8_t, 64>, 3> replies{};
  std::array<std::size_t, 3> reply_size{};
  for (std::size_t i = 0; i < 3; ++i) {
    std::array<std::uint8_t, xm::kPresentBlockLength> present{};
    dxl::put_u32(present.data() + 6, 2048 + static_cast<std::uint32_t>(i));
    reply_size[i] = dxl::encode_status(replies[i], ids[i], 0, present);
  }
  dxl::Parser servo_side(dxl::Accept::Instructions);
  std::array<std::uint8_t, dxl::kMaxPacketSize> out{};
  std::array<std::uint8_t, 12> goals{};
  std::array<std::uint8_t, 512> rx{};
  std::size_t reads = 0;
  const auto cycle = [&](osprey::Time t) {
    const std::size_t w = dxl::encode_sync_write(out, xm::kGoalPosition, 4, ids, goals);
    bus.begin(std::span<const std::uint8_t>(out.data(), w), {}, t);
    const std::size_t r = dxl::encode_sync_read(out, xm::kPresentBlock, xm::kPresentBlockLength, ids);
    bus.begin(std::span<const std::uint8_t>(out.data(), r), ids, t);
    while (bus.poll(t) == dxl::Bus::State::Waiting) {
      while (const std::size_t n = pty.read(rx)) {
        std::span<const std::uint8_t> in(rx.data(), n);
        while (const dxl::Packet* p = servo_side.next(in))
          if (p->instruction == dxl::kSyncRead)
            for (std::size_t i = 0; i < 3; ++i)
              pty.write(std::span<const std::uint8_t>(replies[i].data(), reply_size[i]));
      }
    }
    if (bus.state() == dxl::Bus::State::Done && dxl::get_u32(bus.reply(2).data(), 6) == 2050) ++reads;
  };
  cycle(0);  // warm-up
  const long before = allocation_count();
  for (int i = 1; i <= 200; ++i) cycle(i * 4'000'000);
  EXPECT_EQ(allocation_count() - before, 0);
  EXPECT_EQ(reads, 201u);
  EXPECT_EQ(bus.stats().timeouts, 0u);
}
