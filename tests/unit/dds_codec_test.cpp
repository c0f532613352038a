// Every message type that may cross a process: C++ -> IDL C type -> C++ is exact, and so is a
// trip through Cyclone's serialization (a writer and a reader on the loopback domain).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "../dds/dds_test_support.hpp"
#include "osprey/dds/codec.hpp"
#include "osprey/dds/heartbeat.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/value.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;

Eigen::VectorXd ramp(int n, double scale) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = scale * (i + 1) + 1.0 / 3.0;
  return v;
}

// One instance of each type with every field away from its default (awkward doubles included).
msg::Pose pose() {
  msg::Pose m;
  m.stamp = 123456789012;
  m.position = {1.5, -2.25, 1e-300};
  m.orientation = {0.5, -0.5, 0.5, 0.5};
  return m;
}
msg::VehicleAttitudeSetpoint attitude_setpoint() {
  msg::VehicleAttitudeSetpoint m;
  m.stamp = 14;
  m.orientation = {0.5, 0.5, -0.5, 0.5};
  m.body_rates = {0.1, -0.2, 3.5};
  m.thrust = 0.4142;
  m.thrust_n = 17.25;
  return m;
}
msg::VehicleStatus vehicle_status() {
  msg::VehicleStatus m;
  m.stamp = 21;
  m.connected = true;
  m.armed = true;
  m.offboard = true;
  m.custom_mode = 6 << 16;
  m.system_status = 4;
  m.landed_state = 2;
  m.engage_state = msg::VehicleStatus::kEngaged;
  m.last_command = 400;
  m.last_result = msg::VehicleStatus::kResultTimeout;
  m.commands_refused = 3;
  m.link_losses = 2;
  m.clock_synced = true;
  m.clock_offset_s = -12.5;
  m.heartbeat_age_s = 0.25;
  return m;
}
msg::VehicleCommand vehicle_command() {
  msg::VehicleCommand m;
  m.stamp = 22;
  m.command = msg::VehicleCommand::kLand;
  return m;
}
msg::VehicleBattery vehicle_battery() {
  msg::VehicleBattery m;
  m.stamp = 23;
  m.voltage_v = 16.2;
  m.current_a = 3.1;
  m.remaining = 0.87;
  return m;  // consumed_mah unknown: NaN
}
msg::Imu imu() {
  msg::Imu m;
  m.stamp = -5;
  m.angular_velocity = {0.1, 0.2, 0.3};
  m.linear_acceleration = {0.0, -0.0, 9.80665};
  return m;
}
msg::RotorCommand rotor_command() {
  msg::RotorCommand m;
  m.stamp = 1;
  m.speeds_squared = ramp(6, 1e5);
  return m;
}
msg::RotorState rotor_state() {
  msg::RotorState m;
  m.stamp = 2;
  m.speeds = ramp(4, 300.0);
  return m;
}
msg::JointCommand joint_command() {
  msg::JointCommand m;
  m.stamp = 3;
  m.mode = msg::JointControlMode::kTorque;
  m.position = ramp(3, 0.1);
  m.velocity = Eigen::VectorXd();  // empty: zero velocity
  m.torque = ramp(3, -0.7);
  return m;
}
msg::JointState joint_state() {
  msg::JointState m;
  m.stamp = 4;
  m.position = ramp(2, 0.5);
  m.velocity = ramp(2, -0.25);
  m.torque = ramp(2, std::numeric_limits<double>::denorm_min());
  return m;
}
msg::GripperCommand gripper_command() {
  msg::GripperCommand m;
  m.stamp = 5;
  m.close = true;
  return m;
}
msg::GripperState gripper_state() {
  msg::GripperState m;
  m.stamp = 6;
  m.closed = true;
  m.held = true;
  m.opening = 0.125;
  return m;
}
msg::MultibodyState multibody_state() {
  msg::MultibodyState m;
  m.stamp = 7;
  m.x = ramp(17, 0.01);
  m.valid = false;
  return m;
}
msg::ReferenceTrajectory reference_trajectory() {
  msg::ReferenceTrajectory m;
  m.stamp = 8;
  m.start = 9'000'000'000;
  m.dt = 0.02;
  m.nx = 17;
  m.nu = 6;
  m.sequence = 42;
  m.states = ramp(17 * 101, 1e-3);
  m.controls = ramp(6 * 100, 2.0);
  return m;
}
msg::ManipulationGoal manipulation_goal() {
  msg::ManipulationGoal m;
  m.stamp = 10;
  m.sequence = 3;
  m.kind = msg::ManipulationGoal::kBase;
  m.target = {0.3, 0.4, 1.2};
  m.duration_s = 2.5;
  m.holding = true;
  return m;
}
msg::PlannerStatus planner_status() {
  msg::PlannerStatus m;
  m.stamp = 11;
  m.goal_sequence = 3;
  m.state = msg::PlannerStatus::kTracking;
  m.time_to_go_s = 1.75;
  m.solves = 20;
  m.iterations = 4;
  m.solver_status = 1;
  m.cost = 12.5e-3;
  m.planned_tip = {0.1, 0.2, 0.3};
  return m;
}
msg::MissionStatus mission_status() {
  msg::MissionStatus m;
  m.stamp = 12;
  m.phase = 4;
  m.phase_time_s = 0.5;
  m.tip_error_m = 0.01;
  m.tilt_deg = 3.0;
  m.tip = {1, 2, 3};
  m.object = {4, 5, 6};
  m.holding = true;
  m.aborted = true;
  return m;
}
msg::MissionCommand mission_command() {
  msg::MissionCommand m;
  m.stamp = 16;
  m.command = msg::MissionCommand::kFinished;
  return m;
}
msg::FailsafeStatus failsafe_status() {
  msg::FailsafeStatus m;
  m.stamp = 17;
  m.mode = msg::FailsafeStatus::kLand;
  m.heartbeat_age_s = 0.75;
  m.reference_age_s = -1.0;
  return m;
}
msg::Vector vector() {
  msg::Vector m;
  m.stamp = 13;
  m.data = {1.0, 2.0, std::nextafter(1.0, 2.0)};
  return m;
}
msg::Scalar scalar() {
  msg::Scalar m;
  m.stamp = 14;
  m.value = -0.1;
  return m;
}
dds::Heartbeat heartbeat() {
  dds::Heartbeat m;
  m.stamp = 15;
  m.process = "air \"1\"";
  m.count = 99;
  m.mode = dds::Heartbeat::kHold;
  m.epoch = 1765000000123456789;
  return m;
}

template <Message T>
void expect_conversion_round_trip(const T& original) {
  SCOPED_TRACE(std::string(T::kTypeName));
  const dds::MessageCodec* codec = dds::find_codec(T::kTypeName);
  ASSERT_NE(codec, nullptr);
  EXPECT_EQ(codec->type_name(), T::kTypeName);
  EXPECT_EQ(std::string(codec->descriptor().m_typename), dds::dds_type_name(T::kTypeName));
  std::shared_ptr<const void> back;
  codec->with_sample(&original, [&](const void* sample) { back = codec->from_sample(sample); });
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(test::fields_text(*static_cast<const T*>(back.get())), test::fields_text(original));
}

TEST(DdsCodec, EveryTypeConvertsToItsIdlTypeAndBackExactly) {
  expect_conversion_round_trip(pose());
  expect_conversion_round_trip(imu());
  expect_conversion_round_trip(rotor_command());
  expect_conversion_round_trip(rotor_state());
  expect_conversion_round_trip(joint_command());
  expect_conversion_round_trip(joint_state());
  expect_conversion_round_trip(gripper_command());
  expect_conversion_round_trip(gripper_state());
  expect_conversion_round_trip(multibody_state());
  expect_conversion_round_trip(reference_trajectory());
  expect_conversion_round_trip(manipulation_goal());
  expect_conversion_round_trip(planner_status());
  expect_conversion_round_trip(mission_status());
  expect_conversion_round_trip(mission_command());
  expect_conversion_round_trip(failsafe_status());
  expect_conversion_round_trip(vector());
  expect_conversion_round_trip(scalar());
  expect_conversion_round_trip(heartbeat());
  expect_conversion_round_trip(attitude_setpoint());
  expect_conversion_round_trip(vehicle_status());
  expect_conversion_round_trip(vehicle_command());
  expect_conversion_round_trip(vehicle_battery());
  EXPECT_EQ(dds::codec_type_names().size(), 22u);
  // The fuzz corpus selects a type by its index in this (sorted) list: a new type sorts last, so
  // the existing seeds and regression inputs keep their types (fuzz/targets/dds_sample.cpp).
  EXPECT_EQ(dds::codec_type_names()[18], "osprey.msg.VehicleAttitudeSetpoint");
  EXPECT_EQ(dds::codec_type_names().back(), "osprey.msg.VehicleStatus");
  EXPECT_EQ(dds::codec_type_names()[4], "osprey.msg.Imu");
}

TEST(DdsCodec, EmptySequencesRoundTrip) {
  expect_conversion_round_trip(msg::ReferenceTrajectory{});
  expect_conversion_round_trip(msg::MultibodyState{});
  expect_conversion_round_trip(msg::Vector{});
}

TEST(DdsCodec, TypesWithoutIdlHaveNoCodec) {
  EXPECT_EQ(dds::find_codec("osprey.msg.Image"), nullptr);
  EXPECT_EQ(dds::find_codec("osprey::msg::Pose"), nullptr);  // the C++ name is the key
  EXPECT_EQ(dds::dds_type_name("osprey.msg.Pose"), "osprey::msg::Pose");
}

/// `message` through its codec's C sample and back must be refused with an error containing `fragment`.
template <Message T>
void expect_rejected(const T& message, const std::string& fragment) {
  SCOPED_TRACE(std::string(T::kTypeName));
  const dds::MessageCodec& codec = *dds::find_codec(T::kTypeName);
  codec.with_sample(&message, [&](const void* sample) {
    try {
      codec.from_sample(sample);
      ADD_FAILURE() << "accepted, expected an error with '" << fragment << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  });
}

TEST(DdsCodec, InvalidEnumValuesFromTheNetworkAreRejected) {
  msg::JointCommand bad = joint_command();
  bad.mode = static_cast<msg::JointControlMode>(7);
  expect_rejected(bad, "JointCommand.mode = 7");
  msg::ManipulationGoal goal = manipulation_goal();
  goal.kind = -1;
  expect_rejected(goal, "ManipulationGoal.kind = -1");
  // The typed commands and failsafe modes: a number outside their constants is not a command.
  msg::MissionCommand command = mission_command();
  command.command = 0;
  expect_rejected(command, "MissionCommand.command = 0 is not in [1, 2]");
  msg::FailsafeStatus status = failsafe_status();
  status.mode = 4;
  expect_rejected(status, "FailsafeStatus.mode = 4 is not in [0, 3]");
  msg::VehicleCommand vc = vehicle_command();
  vc.command = 5;
  expect_rejected(vc, "VehicleCommand.command = 5 is not in [1, 4]");
}

TEST(DdsCodec, JsonListsStampAndEveryField) {
  const msg::Pose p = pose();
  EXPECT_EQ(dds::find_codec(msg::Pose::kTypeName)->to_json(&p),
            R"({"stamp":123456789012,"position":[1.5,-2.25,1e-300],"orientation":[0.5,-0.5,0.5,0.5]})");
  const dds::Heartbeat h = heartbeat();
  EXPECT_EQ(dds::find_codec(dds::Heartbeat::kTypeName)->to_json(&h),
            R"({"stamp":15,"process":"air \"1\"","count":99,"mode":1,"epoch":1765000000123456789})");
  msg::Scalar s;
  s.value = std::nan("");
  EXPECT_EQ(dds::find_codec(msg::Scalar::kTypeName)->to_json(&s), R"({"stamp":0,"value":null})");
}

// Through Cyclone's CDR serialization: a writer and a reader on the loopback domain.
template <Message T>
void expect_dds_round_trip(const dds::Participant& participant, const T& original) {
  SCOPED_TRACE(std::string(T::kTypeName));
  dds::QosSpec qos;
  qos.history_depth = 0;
  const std::string topic = test::unique_topic(std::string(T::kTypeName));
  dds::MessageWriter writer(participant, topic, T::kTypeName, qos);
  dds::MessageReader reader(participant, topic, T::kTypeName, qos);
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 5s));
  writer.write(&original);
  ASSERT_TRUE(reader.wait(5s));
  std::vector<std::shared_ptr<const void>> got;
  reader.take([&](std::shared_ptr<const void> m) { got.push_back(std::move(m)); });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(test::fields_text(*static_cast<const T*>(got[0].get())), test::fields_text(original));
  EXPECT_EQ(reader.rejected(), 0u);
}

TEST(DdsCodec, EveryTypeSurvivesSerialization) {
  const dds::Participant participant(test::kDomainCodec);
  expect_dds_round_trip(participant, pose());
  expect_dds_round_trip(participant, imu());
  expect_dds_round_trip(participant, rotor_command());
  expect_dds_round_trip(participant, rotor_state());
  expect_dds_round_trip(participant, joint_command());
  expect_dds_round_trip(participant, joint_state());
  expect_dds_round_trip(participant, gripper_command());
  expect_dds_round_trip(participant, gripper_state());
  expect_dds_round_trip(participant, multibody_state());
  expect_dds_round_trip(participant, reference_trajectory());
  expect_dds_round_trip(participant, manipulation_goal());
  expect_dds_round_trip(participant, planner_status());
  expect_dds_round_trip(participant, mission_status());
  expect_dds_round_trip(participant, mission_command());
  expect_dds_round_trip(participant, failsafe_status());
  expect_dds_round_trip(participant, vector());
  expect_dds_round_trip(participant, scalar());
  expect_dds_round_trip(participant, heartbeat());
  expect_dds_round_trip(participant, attitude_setpoint());
  expect_dds_round_trip(participant, vehicle_status());
  expect_dds_round_trip(participant, vehicle_command());
  expect_dds_round_trip(participant, vehicle_battery());
}

TEST(DdsCodec, ReaderCountsAndSkipsInvalidSamples) {
  const dds::Participant participant(test::kDomainCodec);
  const std::string topic = test::unique_topic("bad_mode");
  dds::QosSpec qos;
  qos.history_depth = 0;
  dds::MessageWriter writer(participant, topic, msg::JointCommand::kTypeName, qos);
  dds::MessageReader reader(participant, topic, msg::JointCommand::kTypeName, qos);
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 5s));
  msg::JointCommand bad = joint_command();
  bad.mode = static_cast<msg::JointControlMode>(2);
  const msg::JointCommand good = joint_command();
  writer.write(&bad);
  writer.write(&good);
  std::size_t delivered = 0;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (delivered + reader.rejected() < 2 && std::chrono::steady_clock::now() < until) {
    reader.wait(100ms);
    delivered += reader.take([](std::shared_ptr<const void>) {});
  }
  EXPECT_EQ(delivered, 1u);
  EXPECT_EQ(reader.rejected(), 1u);
  EXPECT_NE(reader.last_rejection().find("JointCommand.mode = 2"), std::string::npos) << reader.last_rejection();
}

TEST(DdsCodec, UnknownTypeIsAnInputErrorNamingTheTopic) {
  const dds::Participant participant(test::kDomainCodec);
  try {
    dds::MessageWriter writer(participant, "t", "osprey.msg.Pse", dds::QosSpec{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'osprey.msg.Pose'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace osprey
