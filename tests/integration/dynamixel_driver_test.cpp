// The dynamixel driver plugin (plugins/dynamixel/) against the servo-bus emulator plugin
// (plugins/dynamixel_emulator/) on a pseudo-terminal, both through the real loader, stepped by hand
// on one clock, with a stub plant between the emulator's joint_command and its joint_state (the
// plant follows at once). The driver sets the servos up, follows a joint command and a gripper
// command, and reports the faults the emulator injects: a servo that never answers, CRC errors, an
// overload. Then the bad inputs: a missing device, a URL that does not parse, a duplicated id,
// limits outside the URDF's, an unknown joint, a joint without a servo.
#include <gtest/gtest.h>

#include <unistd.h>
#include <string>
#include <thread>

#include "../dds/child_process.hpp"

#include "../support/paths.hpp"
#include "node_harness.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/vector.hpp"

using osprey::test::configure_error;
using osprey::test::NodeHarness;

namespace {

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

const std::string kModel = osprey::test::source_dir().string() + "/configs/models/quadrotor_arm.yaml";

// joint_1 [1.309, 2.880], joint_2 [-pi/2, pi] in the URDF.
const std::string kServos =
    "servos: {shoulder: {id: 1, model: xm430-w350, joint: joint_1, zero_offset: 2.0}, "
    "elbow: {id: 2, model: xm430-w350, joint: joint_2, direction: -1, zero_offset: 0.5}, "
    "gripper: {id: 3, model: xm430-w350, joint: gripper, open: 0.6, closed: -0.3, grip_current: 0.5}}";

std::string emulator_params(const std::string& extra = "") {
  return "{model: '" + kModel + "', " + kServos + (extra.empty() ? "" : ", " + extra) + "}";
}
std::string driver_params(const std::string& device, const std::string& extra = "") {
  return "{url: 'serial://" + device + ":1000000', model: '" + kModel + "', " + kServos +
         (extra.empty() ? "" : ", " + extra) + "}";
}

/// The emulator, a stub plant on its ports, and the driver on its pty, stepped together: the
/// driver at 250 Hz, the emulator and the plant at 1 kHz.
struct Bench {
  explicit Bench(const std::string& emulator_extra = "", const std::string& driver_extra = "")
      : emulator("dynamixel_emulator", emulator_params(emulator_extra), 1000.0),
        plant_joints(emulator.writer<osprey::msg::JointState>("joint_state")),
        plant_gripper(emulator.writer<osprey::msg::GripperState>("gripper_state")),
        servo_goals(emulator.reader<osprey::msg::JointCommand>("joint_command", 4)),
        servo_gripper(emulator.reader<osprey::msg::GripperCommand>("gripper_command", 4)) {
    emulator.activate();
    const osprey::Value* device = emulator.reports().find("serial_device");
    if (device == nullptr) throw std::logic_error("the emulator reported no serial_device");
    driver.emplace("dynamixel", driver_params(device->as_string(), driver_extra), 250.0);
    command = &driver->writer<osprey::msg::JointCommand>("joint_command");
    gripper_command = &driver->writer<osprey::msg::GripperCommand>("gripper_command");
    joints = &driver->reader<osprey::msg::JointState>("joint_state", 4);
    gripper = &driver->reader<osprey::msg::GripperState>("gripper_state", 4);
    status = &driver->reader<osprey::msg::Vector>("servo_status", 4);
    driver->activate();
    // The plant at rest: the joints inside their limits, the gripper open.
    publish_plant(Eigen::Vector2d(2.0, 0.0), 1.0);
  }

  void publish_plant(const Eigen::VectorXd& joints_q, double gripper_opening) {
    osprey::msg::JointState s;
    s.stamp = t;
    s.position = joints_q;
    s.velocity = Eigen::Vector2d::Zero();
    s.torque = Eigen::Vector2d(0.1, -0.2);
    plant_joints.publish(s);
    osprey::msg::GripperState g;
    g.stamp = t;
    g.opening = gripper_opening;
    g.closed = gripper_opening == 0.0;
    plant_gripper.publish(g);
  }

  /// `seconds` of simulated time; the stub plant takes every joint command at once.
  void run(double seconds) {
    const osprey::Time end = t + osprey::from_seconds(seconds);
    while (t < end) {
      for (int k = 0; k < 4; ++k) {
        t += 1'000'000;
        emulator.step(t);
        if (const auto c = servo_goals.latest(); c && c->mode == osprey::msg::JointControlMode::kPosition)
          plant_q = c->position;  // in torque mode the stub plant stays where it is
        if (const auto g = servo_gripper.latest()) plant_opening = g->close ? 0.0 : 1.0;
        publish_plant(plant_q, plant_opening);
      }
      driver->step(t);
    }
  }

  std::vector<double> servo_status() const {
    const auto s = status->latest();
    return s ? s->data : std::vector<double>{};
  }

  osprey::Time t = 0;
  NodeHarness emulator;
  osprey::OutputPort<osprey::msg::JointState>& plant_joints;
  osprey::OutputPort<osprey::msg::GripperState>& plant_gripper;
  osprey::InputPort<osprey::msg::JointCommand>& servo_goals;
  osprey::InputPort<osprey::msg::GripperCommand>& servo_gripper;
  std::optional<NodeHarness> driver;
  osprey::OutputPort<osprey::msg::JointCommand>* command = nullptr;
  osprey::OutputPort<osprey::msg::GripperCommand>* gripper_command = nullptr;
  osprey::InputPort<osprey::msg::JointState>* joints = nullptr;
  osprey::InputPort<osprey::msg::GripperState>* gripper = nullptr;
  osprey::InputPort<osprey::msg::Vector>* status = nullptr;
  Eigen::VectorXd plant_q = Eigen::Vector2d(2.0, 0.0);
  double plant_opening = 1.0;
};

constexpr double kTick = 2 * 3.141592653589793 / 4096;

}  // namespace

TEST(DynamixelDriver, SetsUpTheServosAndFollowsJointAndGripperCommands) {
  Bench b;
  b.run(0.3);
  ASSERT_EQ(b.servo_status(), (std::vector<double>{0, 0, 0}));
  auto js = b.joints->latest();
  ASSERT_TRUE(js);
  EXPECT_NEAR(js->position[0], 2.0, kTick);
  EXPECT_NEAR(js->position[1], 0.0, kTick);
  EXPECT_NEAR(js->torque[0], 0.1, 0.01);  // Present Current x torque constant, signs through direction
  EXPECT_NEAR(js->torque[1], -0.2, 0.01);
  ASSERT_TRUE(b.gripper->latest());
  EXPECT_NEAR(b.gripper->latest()->opening, 1.0, 0.01);

  osprey::msg::JointCommand c;
  c.position = Eigen::Vector2d(2.5, -1.0);
  b.command->publish(c);
  osprey::msg::GripperCommand close;
  close.close = true;
  b.gripper_command->publish(close);
  b.run(0.2);
  // The goals went out as SYNC_WRITE, the emulator moved its setpoints, the plant followed and the
  // SYNC_READ brought the new positions back.
  ASSERT_TRUE(b.servo_goals.latest());
  EXPECT_NEAR(b.servo_goals.latest()->position[0], 2.5, kTick);
  EXPECT_NEAR(b.servo_goals.latest()->position[1], -1.0, kTick);
  js = b.joints->latest();
  EXPECT_NEAR(js->position[0], 2.5, kTick);
  EXPECT_NEAR(js->position[1], -1.0, kTick);
  EXPECT_GT(js->stamp, osprey::from_seconds(0.45));
  ASSERT_TRUE(b.servo_gripper.latest());
  EXPECT_TRUE(b.servo_gripper.latest()->close);
  EXPECT_NEAR(b.gripper->latest()->opening, 0.0, 0.01);
  EXPECT_TRUE(b.gripper->latest()->closed);

  // A command beyond the servo's limits is clamped into them (joint_1's upper limit, 2.880).
  c.position = Eigen::Vector2d(3.5, 0.0);
  b.command->publish(c);
  b.run(0.1);
  EXPECT_NEAR(b.joints->latest()->position[0], 2.880, kTick);

  b.driver->deactivate();
  EXPECT_EQ(b.driver->report_int("servos_ready"), 3);
  EXPECT_GT(b.driver->report_int("cycles"), 100);
  EXPECT_EQ(b.driver->report_int("read_timeouts"), 0);
  EXPECT_EQ(b.driver->report_int("packets_refused"), 0);
  EXPECT_EQ(b.driver->reports().find("failed_servos")->as_string(), "none");
  EXPECT_TRUE(b.driver->warnings().empty()) << b.driver->warnings().front();
}

TEST(DynamixelDriver, FollowsAJointCommandOnTheMujocoPlantThroughTheEmulator) {
  // sim_mujoco hovering (its joint servos track the emulator's joint_command), the emulator between
  // its ports and the pty, the driver on the pty: a command to the driver moves the plant's arm.
  NodeHarness sim("sim_mujoco",
                  "{model: '" + kModel +
                      "', start_in_hover: true, object: false, initial_position: [0, 0, 2], mocap_position_noise: 0, "
                      "mocap_orientation_noise: 0, gyro_noise: 0, gyro_bias: 0, accel_noise: 0, accel_bias: 0}",
                  1000.0);
  NodeHarness emulator("dynamixel_emulator", emulator_params(), 1000.0);
  auto& sim_joints = sim.reader<osprey::msg::JointState>("joint_state", 4);
  auto& sim_gripper = sim.reader<osprey::msg::GripperState>("gripper_state", 4);
  auto& to_sim_joints = sim.writer<osprey::msg::JointCommand>("joint_command");
  auto& to_sim_gripper = sim.writer<osprey::msg::GripperCommand>("gripper_command");
  auto& to_emulator_joints = emulator.writer<osprey::msg::JointState>("joint_state");
  auto& to_emulator_gripper = emulator.writer<osprey::msg::GripperState>("gripper_state");
  auto& emulator_goals = emulator.reader<osprey::msg::JointCommand>("joint_command", 4);
  auto& emulator_gripper = emulator.reader<osprey::msg::GripperCommand>("gripper_command", 4);
  sim.activate();
  emulator.activate();
  NodeHarness driver("dynamixel", driver_params(emulator.reports().find("serial_device")->as_string()));
  auto& command = driver.writer<osprey::msg::JointCommand>("joint_command");
  auto& joints = driver.reader<osprey::msg::JointState>("joint_state", 4);
  auto& status = driver.reader<osprey::msg::Vector>("servo_status", 4);
  driver.activate();
  osprey::Time t = 0;
  const auto run = [&](double seconds) {
    const osprey::Time end = t + osprey::from_seconds(seconds);
    while (t < end) {
      for (int k = 0; k < 4; ++k) {
        t += 1'000'000;
        sim.step(t);
        if (auto m = sim_joints.take()) to_emulator_joints.publish(*m);
        if (auto m = sim_gripper.take()) to_emulator_gripper.publish(*m);
        emulator.step(t);
        if (auto m = emulator_goals.take()) to_sim_joints.publish(*m);
        if (auto m = emulator_gripper.take()) to_sim_gripper.publish(*m);
      }
      driver.step(t);
    }
  };
  run(0.3);
  ASSERT_TRUE(status.latest());
  EXPECT_EQ(status.latest()->data, (std::vector<double>{0, 0, 0}));
  ASSERT_TRUE(joints.latest());
  // The plant's neutral joints (clamped into the limits), as its servos hold them under gravity.
  EXPECT_NEAR(joints.latest()->position[0], 1.309, 0.05);
  EXPECT_NEAR(joints.latest()->position[1], 0.0, 0.05);
  osprey::msg::JointCommand c;
  c.position = Eigen::Vector2d(2.2, 0.6);
  command.publish(c);
  run(2.0);
  const auto js = joints.latest();
  EXPECT_NEAR(js->position[0], 2.2, 0.02);
  EXPECT_NEAR(js->position[1], 0.6, 0.02);
  EXPECT_NEAR(js->velocity.norm(), 0.0, 0.05);
  driver.deactivate();
  EXPECT_EQ(driver.report_int("read_timeouts"), 0);
}

TEST(DynamixelDriver, CurrentModeSendsTorqueCommandsAsGoalCurrents) {
  Bench b("", "joint_mode: current");
  b.run(0.3);
  ASSERT_EQ(b.servo_status(), (std::vector<double>{0, 0, 0}));
  osprey::msg::JointCommand c;
  c.mode = osprey::msg::JointControlMode::kTorque;
  c.torque = Eigen::Vector2d(0.5, -0.3);
  b.command->publish(c);
  b.run(0.05);
  const auto goals = b.servo_goals.latest();
  ASSERT_TRUE(goals);
  EXPECT_EQ(goals->mode, osprey::msg::JointControlMode::kTorque);
  const double unit = 2.69e-3 * 1.8;  // one Goal Current unit as a torque
  EXPECT_NEAR(goals->torque[0], 0.5, unit);
  EXPECT_NEAR(goals->torque[1], -0.3, unit);
  // At joint_1's upper limit (2.880) a torque pushing further out becomes zero.
  b.plant_q[0] = 2.9;
  b.run(0.05);
  EXPECT_NEAR(b.servo_goals.latest()->torque[0], 0.0, 1e-12);
  EXPECT_NEAR(b.servo_goals.latest()->torque[1], -0.3, unit);
  // A position command is refused in current mode, with one warning.
  osprey::msg::JointCommand p;
  p.position = Eigen::Vector2d(2.0, 0.0);
  b.command->publish(p);
  b.run(0.05);
  ASSERT_EQ(b.driver->warnings().size(), 1u);
  EXPECT_CONTAINS(b.driver->warnings().front(), "joint_command ignored: the servos take torque commands of 2");
}

TEST(DynamixelDriver, ServoThatNeverAnswersIsCountedAndReportedFailed) {
  Bench b("no_reply_ids: [2]", "setup_retries: 2");
  b.run(0.3);
  EXPECT_EQ(b.servo_status(), (std::vector<double>{0, -1, 0}));
  ASSERT_FALSE(b.driver->warnings().empty());
  EXPECT_CONTAINS(b.driver->warnings().front(), "servo 'elbow' (id 2)");
  EXPECT_CONTAINS(b.driver->warnings().front(), "no answer to PING");
  EXPECT_CONTAINS(b.driver->warnings().front(), "joint 'joint_2' reported failed");
  // The others still run.
  osprey::msg::JointCommand c;
  c.position = Eigen::Vector2d(2.2, 0.3);
  b.command->publish(c);
  b.run(0.1);
  EXPECT_NEAR(b.joints->latest()->position[0], 2.2, kTick);
  b.driver->deactivate();
  EXPECT_EQ(b.driver->report_int("servos_ready"), 2);
  EXPECT_EQ(b.driver->report_int("read_timeouts"), 3);  // the PING and its two resends
  EXPECT_EQ(b.driver->report_int("replies_missing"), 3);
  EXPECT_CONTAINS(b.driver->reports().find("failed_servos")->as_string(), "elbow (id 2): no answer to PING");
}

TEST(DynamixelDriver, ServoThatFallsSilentIsRetriedCountedAndReportedAfterMaxMissed) {
  Bench b("no_reply_ids: [1], no_reply_after: 0.5", "max_missed: 10");
  b.run(0.45);
  EXPECT_EQ(b.servo_status(), (std::vector<double>{0, 0, 0}));
  // From 0.5 s every read times out (8 ms) and is retried: 10 of them in a row, about 0.1 s.
  b.run(0.2);
  EXPECT_EQ(b.servo_status(), (std::vector<double>{-1, 0, 0}));
  ASSERT_EQ(b.driver->warnings().size(), 1u);
  EXPECT_CONTAINS(b.driver->warnings().front(), "servo 'shoulder' (id 1) on serial://");
  EXPECT_CONTAINS(b.driver->warnings().front(), "no reply to 10 reads in a row; joint 'joint_1' reported failed");
  // The others are still read (their replies come before the timeout).
  const osprey::Time before = b.joints->latest()->stamp;
  b.run(0.1);
  EXPECT_GT(b.joints->latest()->stamp, before);
  b.driver->deactivate();
  EXPECT_GE(b.driver->report_int("read_timeouts"), 10);
  EXPECT_EQ(b.driver->report_int("replies_missing"), b.driver->report_int("read_timeouts"));
}

TEST(DynamixelDriver, OverloadAlertIsReportedAsAFailedJointOnce) {
  Bench b("overload_id: 3, overload_after: 0.5", "error_check_period: 10");
  b.run(0.4);
  EXPECT_EQ(b.servo_status(), (std::vector<double>{0, 0, 0}));
  b.run(0.3);
  // The alert bit on the gripper's next status made the driver read Hardware Error Status.
  EXPECT_EQ(b.servo_status(), (std::vector<double>{0, 0, 32}));
  ASSERT_EQ(b.driver->warnings().size(), 1u);
  EXPECT_CONTAINS(b.driver->warnings().front(), "servo 'gripper' (id 3)");
  EXPECT_CONTAINS(b.driver->warnings().front(), "hardware error: overload (Hardware Error Status 0x20");
  EXPECT_CONTAINS(b.driver->warnings().front(), "the gripper reported failed");
  b.run(0.3);
  EXPECT_EQ(b.driver->warnings().size(), 1u);  // logged once
  b.driver->deactivate();
  EXPECT_GT(b.driver->report_int("alerts"), 0);
  EXPECT_CONTAINS(b.driver->reports().find("failed_servos")->as_string(), "gripper (id 3): hardware error: overload");
}

TEST(DynamixelDriver, CrcErrorsAreCountedAndTheCycleGoesOn) {
  Bench b("crc_error_rate: 0.1, seed: 7");
  b.run(1.0);
  EXPECT_EQ(b.servo_status(), (std::vector<double>{0, 0, 0}));
  b.driver->deactivate();
  const auto bad = b.driver->report_int("bad_crc");
  EXPECT_GT(bad, 10);
  // Each corrupted reply is a reply missing at its read's timeout, retried by the next read (the
  // last may still be waiting for its timeout).
  EXPECT_NEAR(b.driver->report_int("replies_missing"), bad, 1);
  EXPECT_GT(b.driver->report_int("cycles"), 150);
}

TEST(DynamixelDriver, AnotherModelOnTheIdIsASetupFailure) {
  // The independent Python peer's chain, all XM430-W210 (1030), where the config says W350.
  if (::access("/usr/bin/python3", X_OK) != 0) GTEST_SKIP() << "python3 is not installed";
  const std::string script = (osprey::test::source_dir() / "tests/peers/dynamixel/fake_servo.py").string();
  osprey::test::ChildProcess peer({"/usr/bin/python3", script, "--ids", "1,2,3", "--model", "1030"});
  const auto line = peer.read_line(std::chrono::seconds(10));
  ASSERT_TRUE(line && line->rfind("SLAVE ", 0) == 0);
  NodeHarness driver("dynamixel", driver_params(line->substr(6), "reply_timeout: 0.5"));
  auto& status = driver.reader<osprey::msg::Vector>("servo_status", 4);
  driver.activate();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  const auto start = std::chrono::steady_clock::now();
  while (!status.latest() && std::chrono::steady_clock::now() < deadline) {
    driver.step(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(4));  // the step rate, not a synchronisation
  }
  ASSERT_TRUE(status.latest());
  EXPECT_EQ(status.latest()->data, (std::vector<double>{-2, -2, -2}));
  ASSERT_FALSE(driver.warnings().empty());
  EXPECT_CONTAINS(driver.warnings().front(), "servo 'shoulder' (id 1) on serial://" + line->substr(6) +
                                                 ":1000000: answers PING as XM430-W210, the config says xm430-w350");
}

TEST(DynamixelDriver, MissingDeviceNamesIt) {
  NodeHarness node("dynamixel", driver_params("/dev/ttyUSB-osprey-missing"));
  try {
    node.activate();
    FAIL() << "activation with a missing device succeeded";
  } catch (const osprey::InputError& e) {
    EXPECT_CONTAINS(e.what(), "serial device '/dev/ttyUSB-osprey-missing' does not exist");
  }
}

TEST(DynamixelDriver, BadParameters) {
  const std::string base = "model: '" + kModel + "', ";
  EXPECT_CONTAINS(configure_error("dynamixel", "{url: 'usb0', " + base + kServos + "}"),
                  "parameter 'url': serial URL 'usb0': it does not start with serial://");
  EXPECT_CONTAINS(configure_error("dynamixel", "{url: 'serial:///dev/ttyUSB0:1234', " + base + kServos + "}"),
                  "baud rate 1234 is not one termios supports");
  const std::string url = "{url: 'serial:///dev/ttyUSB0:1000000', " + base;
  EXPECT_CONTAINS(configure_error("dynamixel", url + "servos: {a: {id: 1, model: xm430-w350, joint: joint_1}, "
                                                     "b: {id: 1, model: xm430-w350, joint: joint_2}}}"),
                  "servos.b.id: id 1 is servo 'a' too");
  EXPECT_CONTAINS(configure_error("dynamixel", url + "servos: {a: {id: 1, model: xm430-w350, joint: joint_1, limits: "
                                                     "[1.0, 2.0]}, b: {id: 2, model: xm430-w350, joint: joint_2}}}"),
                  "servos.a.limits: [1, 2] rad is outside the URDF's limits of joint 'joint_1', [1.309, 2.88] rad");
  EXPECT_CONTAINS(configure_error("dynamixel", url + "servos: {a: {id: 1, model: xm430-w350, joint: wrist}, "
                                                     "b: {id: 2, model: xm430-w350, joint: joint_2}}}"),
                  "servos.a.joint: the model");
  EXPECT_CONTAINS(configure_error("dynamixel", url + "servos: {a: {id: 1, model: xm430-w350, joint: joint_1}}}"),
                  "servos: joint 'joint_2' of the model");
  EXPECT_CONTAINS(configure_error("dynamixel", url + "servos: {a: {id: 1, model: ax12, joint: joint_1}, "
                                                     "b: {id: 2, model: xm430-w350, joint: joint_2}}}"),
                  "servos.a.model: expected xm430-w350 or xm430-w210");
  EXPECT_CONTAINS(
      configure_error("dynamixel", url + "servos: {a: {id: 1, model: xm430-w350, joint: joint_1}, "
                                         "b: {id: 2, model: xm430-w350, joint: joint_2, zero_offset: 0.5}, "
                                         "g: {id: 3, model: xm430-w350, joint: gripper, open: 1, closed: 0, "
                                         "grip_current: 9}}}"),
      "servos.g.grip_current: expected a current in (0, 3.21] A");
  // joint_2 reaches pi: a servo turning -pi..pi around its centre needs an offset.
  EXPECT_CONTAINS(configure_error("dynamixel", url + "servos: {a: {id: 1, model: xm430-w350, joint: joint_1}, "
                                                     "b: {id: 2, model: xm430-w350, joint: joint_2}}}"),
                  "servos.b: joint limits [-1.5708, 3.14159] rad are servo angles [-1.5708, 3.14159] rad with "
                  "zero_offset 0: beyond the servo's -pi..pi");
  EXPECT_CONTAINS(configure_error("dynamixel_emulator", "{" + base + kServos + ", overload_id: 9}"),
                  "parameter 'overload_id': no servo has id 9");
}
