// osprey's Dynamixel codec and serial transport against an independent implementation: a chain of
// fake XM430 servos in Python (fake_servo.py, standard library only) on a pseudo-terminal. The
// driver's side opens the pty's slave as it would a USB adapter (serial://PATH:1000000) and does
// what bring-up and the driver do: scan (PING 1..5), READ, WRITE, SYNC_WRITE, SYNC_READ, and gets
// error statuses back (a goal outside the position limits, EEPROM written with the torque on, a
// servo with a hardware alert). Skips only when python3 is not there.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "../../dds/child_process.hpp"
#include "../../support/paths.hpp"
#include "osprey/dynamixel/bus.hpp"
#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/transport/serial.hpp"

namespace dxl = osprey::dynamixel;
namespace xm = osprey::dynamixel::xm430;
using namespace std::chrono_literals;

namespace {

constexpr osprey::Time kTimeout = 500'000'000;  // generous: a loaded CI machine, a Python peer

class PythonPeer : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access("/usr/bin/python3", X_OK) != 0) GTEST_SKIP() << "python3 is not installed";
    const std::string script = (osprey::test::source_dir() / "tests/peers/dynamixel/fake_servo.py").string();
    peer_ = std::make_unique<osprey::test::ChildProcess>(
        std::vector<std::string>{"/usr/bin/python3", script, "--ids", "1,2,3", "--alert-id", "3"});
    ASSERT_TRUE(peer_->started());
    const auto line = peer_->read_line(10s);
    ASSERT_TRUE(line && line->rfind("SLAVE ", 0) == 0) << (line ? *line : "no line from fake_servo.py");
    transport_ = std::make_unique<osprey::transport::SerialTransport>("serial://" + line->substr(6) + ":1000000");
    bus_ = std::make_unique<dxl::Bus>(*transport_, kTimeout);
  }

  /// One instruction to `id`, expecting its status.
  const dxl::Reply* ask(std::size_t n, std::uint8_t id) {
    const std::uint8_t expect[1] = {id};
    if (!bus_->transact(std::span<const std::uint8_t>(out_.data(), n), expect)) return nullptr;
    return &bus_->reply(0);
  }
  const dxl::Reply* write_u32(std::uint8_t id, std::uint16_t address, std::uint32_t value) {
    std::uint8_t data[4];
    dxl::put_u32(data, value);
    return ask(dxl::encode_write(out_, id, address, data), id);
  }
  const dxl::Reply* write_u8(std::uint8_t id, std::uint16_t address, std::uint8_t value) {
    const std::uint8_t data[1] = {value};
    return ask(dxl::encode_write(out_, id, address, data), id);
  }

  std::unique_ptr<osprey::test::ChildProcess> peer_;
  std::unique_ptr<osprey::transport::SerialTransport> transport_;
  std::unique_ptr<dxl::Bus> bus_;
  std::array<std::uint8_t, dxl::kMaxPacketSize> out_{};
};

}  // namespace

TEST_F(PythonPeer, ScanFindsTheChainAndNothingElse) {
  std::vector<int> found;
  for (std::uint8_t id = 1; id <= 5; ++id) {
    bus_->set_reply_timeout(id <= 3 ? kTimeout : 50'000'000);
    const dxl::Reply* r = ask(dxl::encode_ping(out_, id), id);
    if (!r) continue;
    found.push_back(id);
    ASSERT_EQ(r->size, 3u);
    EXPECT_EQ(dxl::get_u16(r->data(), 0), xm::kModelW350);
    EXPECT_EQ(r->params[2], 46);  // firmware
  }
  EXPECT_EQ(found, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(bus_->stats().timeouts, 2u);
  EXPECT_EQ(bus_->stats().missing, 2u);
  EXPECT_EQ(bus_->parser().stats().refused(), 0u);
}

TEST_F(PythonPeer, ReadWriteAndStuffingBothWays) {
  const dxl::Reply* r = ask(dxl::encode_read(out_, 1, xm::kPresentPosition, 4), 1);
  ASSERT_TRUE(r);
  EXPECT_EQ(dxl::get_u32(r->data(), 0), 2148u);  // the peer starts servo N at 2048 + 100 N
  ASSERT_TRUE(write_u8(1, xm::kTorqueEnable, 1));
  r = write_u32(1, xm::kGoalPosition, 3000);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->error, 0);
  r = ask(dxl::encode_read(out_, 1, xm::kPresentPosition, 4), 1);
  ASSERT_TRUE(r);
  EXPECT_EQ(dxl::get_u32(r->data(), 0), 3000u);
  // 0x00FDFFFF holds FF FF FD: stuffed by osprey, unstuffed by the peer, stuffed back, unstuffed here.
  ASSERT_TRUE(write_u32(2, xm::kProfileVelocity, 0x00FDFFFFu));
  r = ask(dxl::encode_read(out_, 2, xm::kProfileVelocity - 1, 6), 2);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size, 6u);
  EXPECT_EQ(dxl::get_u32(r->data(), 1), 0x00FDFFFFu);
  EXPECT_EQ(bus_->parser().stats().refused(), 0u);
}

TEST_F(PythonPeer, SyncWriteThenSyncRead) {
  for (std::uint8_t id = 1; id <= 3; ++id) ASSERT_TRUE(write_u8(id, xm::kTorqueEnable, 1));
  const std::uint8_t ids[3] = {1, 2, 3};
  std::uint8_t goals[12];
  for (int i = 0; i < 3; ++i) dxl::put_u32(goals + 4 * i, static_cast<std::uint32_t>(1000 + 500 * i));
  ASSERT_TRUE(bus_->transact(
      std::span<const std::uint8_t>(out_.data(), dxl::encode_sync_write(out_, xm::kGoalPosition, 4, ids, goals)), {}));
  // Present current, velocity and position of all three in one transaction, as the driver reads them.
  const std::size_t n = dxl::encode_sync_read(out_, xm::kPresentBlock, xm::kPresentBlockLength, ids);
  ASSERT_TRUE(bus_->transact(std::span<const std::uint8_t>(out_.data(), n), ids));
  for (int i = 0; i < 3; ++i) {
    const dxl::Reply& r = bus_->reply(static_cast<std::size_t>(i));
    EXPECT_EQ(r.id, i + 1);
    ASSERT_EQ(r.size, xm::kPresentBlockLength);
    EXPECT_EQ(dxl::get_u32(r.data(), xm::kPresentPosition - xm::kPresentBlock), 1000u + 500u * i);
    EXPECT_EQ(r.error & dxl::kErrorAlert, i == 2 ? dxl::kErrorAlert : 0) << "servo " << i + 1;
  }
}

TEST_F(PythonPeer, ErrorStatuses) {
  ASSERT_TRUE(write_u8(1, xm::kTorqueEnable, 1));
  const dxl::Reply* r = write_u32(1, xm::kGoalPosition, 5000);  // beyond Max Position Limit 4095
  ASSERT_TRUE(r);
  EXPECT_EQ(r->error, dxl::kErrorDataLimit) << dxl::describe_error(r->error);
  r = write_u8(1, xm::kOperatingMode, xm::kModeCurrentBasedPosition);  // EEPROM with the torque on
  ASSERT_TRUE(r);
  EXPECT_EQ(r->error, dxl::kErrorAccess);
  r = ask(dxl::encode_read(out_, 1, 200, 4), 1);  // beyond the table
  ASSERT_TRUE(r);
  EXPECT_EQ(r->error, dxl::kErrorDataRange);
  // The servo with the hardware alert: the alert bit on every status, the cause at address 70.
  r = ask(dxl::encode_read(out_, 3, xm::kHardwareErrorStatus, 1), 3);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->error, dxl::kErrorAlert);
  EXPECT_EQ(xm::hardware_error_text(r->params[0]), "overload");
  EXPECT_EQ(bus_->stats().error_status, 3u);
  EXPECT_EQ(bus_->stats().alerts, 1u);
}
