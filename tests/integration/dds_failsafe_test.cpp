// link_failsafe (plugins/failsafe) stepped by hand in sim time: references pass while heartbeats
// are fresh; one period after the timeout it publishes a hold at the estimated state (level, at
// rest, hover controls) or a descent; it stays there when heartbeats return until a resume.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "node_harness.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"

namespace osprey::test {
namespace {

constexpr Time kPeriod = 4'000'000;  // 250 Hz

std::string params(const std::string& extra = "") {
  return "{model: " + std::string(OSPREY_SOURCE_DIR) + "/configs/models/quadrotor_arm.yaml, timeout_s: 0.5" + extra +
         "}";
}

msg::MultibodyState tilted_moving_state() {
  msg::MultibodyState s;
  s.x = Eigen::VectorXd::Zero(17);
  s.x.head<3>() << 0.1, -0.2, 1.1;
  const double roll = 0.1, yaw = 0.4;  // q = yaw about z, then roll about x
  const Eigen::Quaterniond q =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  s.x.segment<4>(3) << q.w(), q.x(), q.y(), q.z();
  s.x.segment<2>(7) << 0.3, -0.2;
  s.x.tail<8>().setConstant(0.25);  // moving
  return s;
}

msg::ReferenceTrajectory planner_reference(Time t, std::int64_t sequence) {
  msg::ReferenceTrajectory r;
  r.stamp = t;
  r.start = t;
  r.dt = 0.1;
  r.nx = 17;
  r.nu = 6;
  r.sequence = sequence;
  r.states = Eigen::VectorXd::Constant(17 * 3, 0.5);
  r.controls = Eigen::VectorXd::Constant(6 * 2, 100.0);
  return r;
}

/// link_failsafe configured through a StandaloneContext (its model is a nested plugin), with
/// writers into its inputs and readers of its outputs.
struct Failsafe {
  PluginLoader loader{{built_plugins()}};
  StandaloneContext context{loader, "failsafe"};
  Value validated;
  PluginPtr<Component> node;
  PortOwner owner;
  OutputPort<msg::ReferenceTrajectory> ground{owner, "ground"};
  OutputPort<msg::MultibodyState> state{owner, "state"};
  OutputPort<msg::Scalar> link{owner, "link"};
  OutputPort<msg::MissionCommand> command{owner, "command"};
  InputPort<msg::ReferenceTrajectory> out{owner, "out"};
  InputPort<msg::FailsafeStatus> status{owner, "status"};

  explicit Failsafe(const std::string& p) {
    const LoadedPlugin& loaded = loader.load("link_failsafe");
    const Value given = load_yaml_string(p, "params");
    std::vector<std::string> errors;
    validated = validate_params(given, loaded.descriptor->params, "failsafe", given.where(), loader, errors);
    if (!errors.empty()) throw InputError(errors.front());
    RawPluginObject raw = loader.create("link_failsafe", Component::kInterfaceName, Component::kInterfaceVersion);
    node = PluginPtr<Component>(static_cast<Component*>(raw.object), PluginDeleter<Component>{raw.library});
    try {
      node->configure(Params(validated), context);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()));
    }
    const auto input = [&](const char* name) -> InputBase& { return dynamic_cast<InputBase&>(*node->find_port(name)); };
    const auto output = [&](const char* name) -> OutputBase& {
      return dynamic_cast<OutputBase&>(*node->find_port(name));
    };
    input("ground_reference").set_depth(16);
    ground.connect(input("ground_reference"));
    state.connect(input("state"));
    link.connect(input("link"));
    command.connect(input("command"));
    out.set_depth(64);
    output("reference").connect(out);
    output("status").connect(status);
    node->activate();
  }
  ~Failsafe() {
    for (PortBase* p : node->ports())
      if (auto* in = dynamic_cast<InputBase*>(p)) in->clear();
    out.clear();
    status.clear();
  }
  void step(Time t) { node->step(t); }
  void heartbeat(Time t) {
    msg::Scalar h;
    h.stamp = t;
    link.publish(h);
  }
  void send(int value, Time t) {
    msg::MissionCommand c;
    c.stamp = t;
    c.command = value;
    command.publish(c);
  }
  int status_now() const { return status.latest()->mode; }
};

std::string configure_failsafe_error(const std::string& p) {
  try {
    Failsafe f(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST(DdsFailsafe, HoldsLevelAtRestOnePeriodAfterTheTimeoutAndResumesOnlyOnCommand) {
  Failsafe f(params());
  f.state.publish(tilted_moving_state());
  Time t = 0;
  std::int64_t passed = 0;
  // Heartbeats every 0.1 s and a reference every 40 ms until t = 1 s: all pass through.
  for (; t <= 1'000'000'000; t += kPeriod) {
    if (t % 100'000'000 == 0) f.heartbeat(t);
    if (t % 40'000'000 == 0) f.ground.publish(planner_reference(t, t / 40'000'000));
    f.step(t);
    while (auto r = f.out.take()) {
      EXPECT_LT(r->sequence, 1000000);
      ++passed;
    }
  }
  EXPECT_EQ(passed, 26);
  EXPECT_EQ(f.status_now(), msg::FailsafeStatus::kPass);
  // No heartbeat after t = 1 s: the hold is published at the first step more than 0.5 s later.
  Time hold_at = -1;
  for (; t <= 2'000'000'000 && hold_at < 0; t += kPeriod) {
    f.step(t);
    if (f.status_now() == msg::FailsafeStatus::kHold) hold_at = t;
  }
  EXPECT_EQ(hold_at, 1'000'000'000 + 500'000'000 + kPeriod);
  const auto hold = f.out.take();
  ASSERT_TRUE(hold);
  EXPECT_GE(hold->sequence, 1000000);
  EXPECT_EQ(hold->start, hold_at);
  ASSERT_GT(hold->horizon(), 0);
  const Eigen::VectorXd x0 = hold->states.head(17), xN = hold->states.tail(17);
  const msg::MultibodyState s = tilted_moving_state();
  EXPECT_TRUE(x0.head<3>().isApprox(s.x.head<3>()));
  EXPECT_NEAR(x0[3], std::cos(0.2), 1e-9);  // level, heading kept: (cos(yaw/2), 0, 0, sin(yaw/2))
  EXPECT_NEAR(x0[4], 0.0, 1e-12);
  EXPECT_NEAR(x0[5], 0.0, 1e-12);
  EXPECT_NEAR(x0[6], std::sin(0.2), 1e-9);
  EXPECT_TRUE(x0.segment<2>(7).isApprox(s.x.segment<2>(7)));
  EXPECT_TRUE(x0.tail<8>().isZero());
  EXPECT_TRUE(xN.isApprox(x0));
  const Eigen::VectorXd u = hold->controls.head(6);
  EXPECT_TRUE((u.head<4>().array() > 0).all()) << u.transpose();  // rotor speeds squared carrying the weight
  EXPECT_NE(u[0], 100.0);                                         // not the planner's controls
  // Heartbeats and references return: still holding, nothing passes.
  for (int k = 0; k < 200; ++k, t += kPeriod) {
    if (k % 25 == 0) f.heartbeat(t);
    if (k % 10 == 0) f.ground.publish(planner_reference(t, 500 + k));
    f.step(t);
  }
  EXPECT_EQ(f.status_now(), msg::FailsafeStatus::kHold);
  EXPECT_FALSE(f.out.take());
  // The resume command: the next reference passes.
  f.send(msg::MissionCommand::kResume, t);
  f.heartbeat(t);
  f.step(t);
  EXPECT_EQ(f.status_now(), msg::FailsafeStatus::kPass);
  t += kPeriod;
  f.ground.publish(planner_reference(t, 900));
  f.step(t);
  const auto resumed = f.out.take();
  ASSERT_TRUE(resumed);
  EXPECT_EQ(resumed->sequence, 900);
}

TEST(DdsFailsafe, LandDescendsAtTheLandingSpeed) {
  Failsafe f(params(", action: land, land_speed_mps: 0.5, land_height_m: 0.3"));
  f.state.publish(tilted_moving_state());
  f.heartbeat(0);
  f.step(0);
  EXPECT_EQ(f.status_now(), msg::FailsafeStatus::kPass);
  Time t = kPeriod;
  for (; f.status_now() == msg::FailsafeStatus::kPass; t += kPeriod) f.step(t);
  EXPECT_EQ(f.status_now(), msg::FailsafeStatus::kLand);
  const auto land = f.out.take();
  ASSERT_TRUE(land);
  const std::int64_t N = land->horizon();
  ASSERT_GT(N, 0);
  // 0.8 m down at 0.5 m/s: 1.6 s, then it stays at 0.3 m.
  for (std::int64_t k = 0; k <= N; ++k) {
    const double z = land->states[k * 17 + 2];
    EXPECT_NEAR(z, std::max(0.3, 1.1 - 0.5 * 0.1 * static_cast<double>(k)), 1e-9) << k;
  }
  EXPECT_NEAR(land->states[N * 17 + 2], 0.3, 1e-9);
}

TEST(DdsFailsafe, RejectsAnUnknownAction) {
  EXPECT_NE(configure_failsafe_error(params(", action: hover")).find("action must be hold or land, got 'hover'"),
            std::string::npos);
}

}  // namespace
}  // namespace osprey::test
