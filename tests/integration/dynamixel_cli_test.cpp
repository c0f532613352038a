// osprey servos scan / move against the fake XM430 chain in Python (tests/peers/dynamixel/) on a
// pseudo-terminal, and their failures: a bus where nothing answers (exit 1 within the timeout), an
// id that does not answer, a missing device, a URL that does not parse, a position out of range
// (exit 2).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "../dds/child_process.hpp"
#include "../support/cli.hpp"
#include "osprey/transport/pty.hpp"

using osprey::test::run_cli;
using namespace std::chrono_literals;

namespace {

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

class ServosCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access("/usr/bin/python3", X_OK) != 0) GTEST_SKIP() << "python3 is not installed";
    const std::string script = (osprey::test::source_dir() / "tests/peers/dynamixel/fake_servo.py").string();
    peer_ = std::make_unique<osprey::test::ChildProcess>(
        std::vector<std::string>{"/usr/bin/python3", script, "--ids", "1,4", "--alert-id", "4"});
    const auto line = peer_->read_line(10s);
    ASSERT_TRUE(line && line->rfind("SLAVE ", 0) == 0) << (line ? *line : "no line from fake_servo.py");
    device_ = line->substr(6);
  }
  std::unique_ptr<osprey::test::ChildProcess> peer_;
  std::string device_;
};

}  // namespace

TEST_F(ServosCli, ScanListsIdModelFirmwarePosition) {
  const auto r = run_cli("servos scan " + device_ + " --to 6 --timeout 0.2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, "id 1  XM430-W350 (1020)  firmware 46  position 2148 (0.1534 rad)");
  EXPECT_CONTAINS(r.output,
                  "id 4  XM430-W350 (1020)  firmware 46  position 2448 (0.6136 rad)  HARDWARE ERROR: overload");
  EXPECT_CONTAINS(r.output, "2 servos on serial://" + device_ + ":1000000");
}

TEST_F(ServosCli, MoveWithACurrentLimit) {
  auto r = run_cli("servos move serial://" + device_ + ":1000000 --id 1 --position -0.5 --current-limit 0.3");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, "at 1722 (-0.5001 rad) (goal 1722 (-0.5001 rad), current limit 0.3 A, torque on)");
  r = run_cli("servos scan " + device_ + " --to 1 --timeout 0.2");
  EXPECT_CONTAINS(r.output, "position 1722");
  r = run_cli("servos move " + device_ + " --id 2 --position 0.5");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_CONTAINS(r.output, "servo 2 on serial://" + device_ + ":1000000 does not answer PING within 0.2 s");
}

TEST(ServosCliErrors, NothingAnswersIsExit1WithinTheTimeout) {
  osprey::transport::PtyTransport silent;  // a bus nobody answers on
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_cli("servos scan " + silent.slave_path() + " --to 9 --timeout 0.02");
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_CONTAINS(r.output,
                  "no servo answered PING 0..9 on serial://" + silent.slave_path() + ":1000000 within 0.02 s");
  EXPECT_CONTAINS(r.output, "the baud rate the servos'");
}

TEST(ServosCliErrors, BadInputIsExit2) {
  auto r = run_cli("servos scan /dev/ttyUSB-osprey-missing");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "serial device '/dev/ttyUSB-osprey-missing' does not exist");
  r = run_cli("servos scan serial://ttyUSB0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "serial URL 'serial://ttyUSB0': no ':BAUD' after the device");
  r = run_cli("servos move /dev/ttyUSB0 --id 1 --position 7");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "--position: expected a number in [-3.14159, 3.14159] rad, got '7'");
  r = run_cli("servos move /dev/ttyUSB0 --id 300 --position 0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_cli("servos scan /dev/ttyUSB0 --baud 1234");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(ServosCliSitl, ScanFindsTheEmulatedServosOfARealTimeSimulation) {
  // The simulator's process as in software-in-the-loop: the MuJoCo plant behind the servo-bus
  // emulator, `osprey run --real-time`; the bring-up CLI from another process on the pty the
  // emulator names in <out>/servos.serial_device.
  osprey::test::TempDir dir;
  const std::string model = osprey::test::source_path("configs/models/quadrotor_arm.yaml").string();
  const auto graph = dir.write("sitl_servos.yaml", R"(osprey: 1
name: sitl_servos
seed: 1
duration: 60.0
nodes:
  - name: plant
    plugin: sim_mujoco
    rate: 500
    params: {model: ')" + model + R"(', initial_position: [0, 0, 2], start_in_hover: true, object: false}
  - name: servos
    plugin: dynamixel_emulator
    rate: 1000
    params:
      model: ')" + model + R"('
      servos:
        shoulder: {id: 1, model: xm430-w350, joint: joint_1, zero_offset: 2.0}
        elbow: {id: 2, model: xm430-w350, joint: joint_2, direction: -1, zero_offset: 0.5}
        gripper: {id: 3, model: xm430-w350, joint: gripper, open: 0.6, closed: -0.3, grip_current: 0.5}
connections:
  - {from: plant.joint_state, to: servos.joint_state}
  - {from: plant.gripper_state, to: servos.gripper_state}
  - {from: servos.joint_command, to: plant.joint_command}
  - {from: servos.gripper_command, to: plant.gripper_command}
)");
  const auto out = dir.path() / "out";
  osprey::test::ChildProcess sim({OSPREY_CLI, "run", graph.string(), "--real-time", "--out", out.string()}, {},
                                 (dir.path() / "run.log").string());
  ASSERT_TRUE(sim.started());
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  std::string device;
  while (device.empty() && std::chrono::steady_clock::now() < deadline) {
    std::string text = osprey::test::read_file(out / "servos.serial_device");
    if (!text.empty() && text.back() == '\n') device = text.substr(0, text.size() - 1);
    if (device.empty()) std::this_thread::sleep_for(20ms);  // polling for the file, not a synchronisation
  }
  ASSERT_FALSE(device.empty()) << osprey::test::read_file(dir.path() / "run.log");
  const auto r = run_cli("servos scan " + device + " --to 5 --timeout 0.2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, "id 1  XM430-W350 (1020)  firmware 46  position 1");
  EXPECT_CONTAINS(r.output, "id 3  XM430-W350 (1020)  firmware 46  position ");
  EXPECT_CONTAINS(r.output, "3 servos on serial://" + device + ":1000000");
  sim.signal(SIGTERM);
  EXPECT_TRUE(sim.wait(20s).has_value());
}
