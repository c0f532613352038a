// The shared message types: every one is a Message, and the recorder's CSV visitors cover all of
// their fields (header and row have the same number of columns, values read back exactly).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "osprey/message.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"

namespace osprey {
namespace {

template <Message T>
std::pair<std::string, std::string> csv(const T& m) {
  std::string header, row;
  message_type<T>().csv_header(&m, header);
  message_type<T>().csv_row(&m, row);
  return {header, row};
}

std::size_t columns(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), ',')); }

TEST(Messages, CsvHeaderAndRowAgree) {
  msg::Pose pose;
  pose.position = {1.0, 2.0, 3.5};
  auto [h, r] = csv(pose);
  EXPECT_EQ(h, ",position.0,position.1,position.2,orientation.0,orientation.1,orientation.2,orientation.3");
  EXPECT_EQ(r, ",1,2,3.5,1,0,0,0");

  msg::ReferenceTrajectory ref;
  ref.start = 5;
  ref.dt = 0.06;
  ref.nx = 2;
  ref.nu = 1;
  ref.states = Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  ref.controls = Eigen::VectorXd::Constant(1, 7.0);
  std::tie(h, r) = csv(ref);
  EXPECT_EQ(columns(h), columns(r));
  EXPECT_EQ(r, ",5,0.06,2,1,0,0.1,0.2,0.3,0.4,7");
  EXPECT_EQ(ref.horizon(), 1);
  ref.controls.resize(2);
  EXPECT_EQ(ref.horizon(), 0);

  msg::JointCommand jc;
  jc.position = Eigen::Vector2d(0.5, -0.5);
  jc.velocity = Eigen::Vector2d::Zero();
  std::tie(h, r) = csv(jc);
  EXPECT_EQ(h, ",mode,position.0,position.1,velocity.0,velocity.1");
  EXPECT_EQ(columns(h), columns(r));

  for (const auto& [hh, rr] : {csv(msg::Imu{}), csv(msg::JointState{}), csv(msg::RotorCommand{}),
                               csv(msg::GripperCommand{}), csv(msg::GripperState{}), csv(msg::MultibodyState{})})
    EXPECT_EQ(columns(hh), columns(rr)) << hh;
}

TEST(Messages, AttitudeSetpointRecordsNamedColumns) {
  msg::VehicleAttitudeSetpoint sp;
  sp.body_rates = {0.1, 0.2, 0.3};
  sp.thrust = 0.5;
  sp.thrust_n = 20.0;
  auto [h, r] = csv(sp);
  EXPECT_EQ(h,
            ",orientation.0,orientation.1,orientation.2,orientation.3,body_rates.0,body_rates.1,body_rates.2,thrust,"
            "thrust_n");
  EXPECT_EQ(r, ",1,0,0,0,0.1,0.2,0.3,0.5,20");
}

TEST(Messages, VehicleStatusAndBatteryRecordNamedColumns) {
  msg::VehicleStatus st;
  st.connected = true;
  st.custom_mode = 6 << 16;
  st.engage_state = msg::VehicleStatus::kEngaged;
  auto [h, r] = csv(st);
  EXPECT_EQ(h,
            ",connected,armed,offboard,custom_mode,system_status,landed_state,engage_state,last_command,last_result,"
            "commands_refused,link_losses,clock_synced,clock_offset_s,heartbeat_age_s");
  EXPECT_EQ(columns(h), columns(r));
  auto [bh, br] = csv(msg::VehicleBattery{});
  EXPECT_EQ(bh, ",voltage_v,current_a,remaining,consumed_mah");
  EXPECT_EQ(columns(bh), columns(br));
}

TEST(Messages, FailsafeStatusAndMissionCommandRecordNamedColumns) {
  // The failsafe's status and the mission's commands are typed: their CSV columns say what they are.
  msg::FailsafeStatus status;
  status.mode = msg::FailsafeStatus::kHold;
  status.heartbeat_age_s = 0.5;
  auto [h, r] = csv(status);
  EXPECT_EQ(h, ",mode,heartbeat_age_s,reference_age_s");
  EXPECT_EQ(r, ",2,0.5,-1");
  EXPECT_TRUE(status.holds());
  status.mode = msg::FailsafeStatus::kLand;
  EXPECT_TRUE(status.holds());
  status.mode = msg::FailsafeStatus::kPass;
  EXPECT_FALSE(status.holds());
  EXPECT_STREQ(msg::FailsafeStatus::mode_name(msg::FailsafeStatus::kStartup), "startup");
  EXPECT_STREQ(msg::FailsafeStatus::mode_name(msg::FailsafeStatus::kLand), "land");
  EXPECT_STREQ(msg::FailsafeStatus::mode_name(7), "?");

  msg::MissionCommand command;
  command.command = msg::MissionCommand::kFinished;
  std::tie(h, r) = csv(command);
  EXPECT_EQ(h, ",command");
  EXPECT_EQ(r, ",2");
}

}  // namespace
}  // namespace osprey
