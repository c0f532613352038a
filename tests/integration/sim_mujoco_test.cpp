// The simulated hardware (plugin sim_mujoco, issue 5): physics checked against independent
// expectations (F = m a, the framework's multibody model), rotor lag, servos, the gripper and
// the object, model mismatch, sensors, determinism and the rejection of bad input.
//
// Most tests drive one sim_mujoco node in process (loaded through the real loader, parameters
// validated against its schema) and step it by hand, so that they can change commands at chosen
// times; the determinism and CLI tests run whole graphs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "../support/graph_run.hpp"
#include "../support/same_logs.hpp"
#include "osprey/component.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/recorder.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/format.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/multibody/flat_state.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace mb = osprey::multibody;

constexpr double kG = 9.81;

std::string quadrotor_yaml() { return source_path("configs/models/quadrotor.yaml").string(); }
std::string quadrotor_arm_yaml() { return source_path("configs/models/quadrotor_arm.yaml").string(); }

/// The host services a node gets, for a node stepped by hand.
class TestContext final : public Context {
 public:
  TestContext(double rate_hz, std::uint64_t seed) : rate_(rate_hz), seed_(seed) {}
  const std::string& name() const override { return name_; }
  Logger& logger() override { return logger_; }
  Time now() const override { return now_; }
  std::uint64_t seed() const override { return seed_; }
  bool real_time() const override { return false; }
  double rate_hz() const override { return rate_; }
  const std::string& output_dir() const override { return output_dir_; }
  PluginFactory& plugins() override { return factory_; }
  std::unique_ptr<Context> child(std::string_view) override { throw std::logic_error("no nested plugins here"); }
  void request_stop(bool success, std::string_view reason) override {
    stop_requested = true;
    stop_success = success;
    stop_reason = std::string(reason);
  }
  void report(std::string_view key, Value value) override { reports.set(key, std::move(value)); }

  Time now_ = 0;
  bool stop_requested = false, stop_success = true;
  std::string stop_reason;
  Value reports = Value::make_map();

 private:
  class QuietLogger final : public Logger {
   public:
    void log(LogLevel, std::string_view) override {}
    bool enabled(LogLevel) const override { return false; }
  };
  class NoFactory final : public PluginFactory {
   protected:
    RawPluginObject create_raw(const Value&, std::string_view, std::uint32_t) override {
      throw std::logic_error("no nested plugins here");
    }
  };
  std::string name_ = "plant";
  double rate_;
  std::uint64_t seed_;
  std::string output_dir_;
  QuietLogger logger_;
  NoFactory factory_;
};

/// Shared by every test: the plugin libraries stay loaded for the whole process, so that an
/// exception a plugin threw can still be read after the node that threw it is gone.
PluginLoader& loader() { return built_plugin_loader(); }

/// One sim_mujoco node, its inputs driven and its outputs read by the test.
class Sim : public PortOwner {
 public:
  /// `params`: the node's parameters as a YAML flow map body ("model: ..., timestep: ...").
  explicit Sim(const std::string& params, double rate_hz = 500, std::uint64_t seed = 1) : context_(rate_hz, seed) {
    const auto file =
        dir_.write("g.yaml", "nodes:\n  - name: plant\n    plugin: sim_mujoco\n    rate: " + std::to_string(rate_hz) +
                                 "\n    params: {" + params + "}\n");
    graph_ = std::make_unique<ValidatedGraph>(validate_graph(parse_graph(file), loader()));
    RawPluginObject raw = loader().create("sim_mujoco", Component::kInterfaceName, Component::kInterfaceVersion);
    node_ = PluginPtr<Component>(static_cast<Component*>(raw.object), PluginDeleter<Component>{raw.library});
    period_ = graph_->nodes.at(0).period;
    node_->configure(Params(graph_->nodes.at(0).params), context_);
    for (PortBase* mine : ports()) {
      PortBase* theirs = node_->find_port(mine->name());
      if (!theirs) throw std::logic_error("sim_mujoco has no port " + mine->name());
      if (auto* out = dynamic_cast<OutputBase*>(mine))
        out->connect(dynamic_cast<InputBase&>(*theirs));
      else
        dynamic_cast<OutputBase&>(*theirs).connect(dynamic_cast<InputBase&>(*mine));
    }
    mocap_pose.set_depth(100);
    imu.set_depth(100);
    node_->activate();
  }
  ~Sim() override { release(); }
  Sim(const Sim&) = delete;
  Sim& operator=(const Sim&) = delete;

  /// Deactivates the node (its reports are then in context().reports).
  void finish() {
    if (node_) node_->deactivate();
  }

  void step() {
    context_.now_ = t_;
    node_->step(t_);
    t_ += period_;
  }
  /// Steps until the node's clock reaches `seconds`; `each` runs after every step.
  template <class F>
  void run_until(double seconds, F&& each) {
    while (t_ < from_seconds(seconds)) {
      step();
      each();
    }
  }
  void run_until(double seconds) {
    run_until(seconds, [] {});
  }
  double time() const { return to_seconds(t_); }  ///< of the next step

  void rotors(const Eigen::VectorXd& speeds_squared) {
    msg::RotorCommand m;
    m.stamp = t_;
    m.speeds_squared = speeds_squared;
    rotor_command.publish(std::move(m));
  }
  void joints(msg::JointControlMode mode, const Eigen::VectorXd& position, const Eigen::VectorXd& torque = {}) {
    msg::JointCommand m;
    m.stamp = t_;
    m.mode = mode;
    m.position = position;
    m.torque = torque;
    joint_command.publish(std::move(m));
  }
  void gripper(bool close) {
    msg::GripperCommand m;
    m.stamp = t_;
    m.close = close;
    gripper_command.publish(m);
  }

  const msg::MultibodyState& truth() const { return *must(truth_state.latest(), "truth_state"); }
  const msg::GripperState& grip() const { return *must(gripper_state.latest(), "gripper_state"); }
  const msg::Pose& object() const { return *must(object_pose.latest(), "object_pose"); }
  const msg::JointState& joint() const { return *must(joint_state.latest(), "joint_state"); }
  const msg::RotorState& rotor() const { return *must(rotor_state.latest(), "rotor_state"); }
  Eigen::Vector3d position() const { return truth().x.head<3>(); }
  TestContext& context() { return context_; }
  const Value& report(const std::string& key) const {
    const Value* v = context_.reports.find(key);
    if (!v) throw std::runtime_error("no report '" + key + "'");
    return *v;
  }

  OutputPort<msg::RotorCommand> rotor_command{*this, "rotor_command"};
  OutputPort<msg::JointCommand> joint_command{*this, "joint_command"};
  OutputPort<msg::GripperCommand> gripper_command{*this, "gripper_command"};
  InputPort<msg::Pose> mocap_pose{*this, "mocap_pose"};
  InputPort<msg::Imu> imu{*this, "imu"};
  InputPort<msg::JointState> joint_state{*this, "joint_state"};
  InputPort<msg::GripperState> gripper_state{*this, "gripper_state"};
  InputPort<msg::Pose> object_pose{*this, "object_pose"};
  InputPort<msg::MultibodyState> truth_state{*this, "truth_state"};
  InputPort<msg::RotorState> rotor_state{*this, "rotor_state"};

 private:
  template <class T>
  static const std::shared_ptr<const T>& must(const std::shared_ptr<const T>& p, const char* what) {
    if (!p) throw std::runtime_error(std::string("nothing received on ") + what);
    return p;
  }
  void release() {
    // Messages the node published were allocated by its library: drop them before it goes.
    for (PortBase* p : ports())
      if (auto* in = dynamic_cast<InputBase*>(p)) in->clear();
    if (node_) node_->deactivate();
    node_.reset();
  }

  TempDir dir_;
  std::unique_ptr<ValidatedGraph> graph_;
  TestContext context_;
  PluginPtr<Component> node_;
  Time period_ = 0;
  Time t_ = 0;
};

/// Sensors without noise, so that physics can be compared exactly.
const std::string kQuiet =
    "mocap_position_noise: 0, mocap_orientation_noise: 0, gyro_noise: 0, gyro_bias: 0, accel_noise: 0, accel_bias: 0";
/// kQuiet, and no object in the way.
const std::string kBare = kQuiet + ", object: false";

double total_mass(const std::string& yaml) {
  double m = 0;
  for (const auto& b : mb::load_model(yaml).bodies) m += b.inertia.mass;
  return m;
}

/// The uniform hover speed of a model whose centre of mass is under the rotors' centre:
/// total mass * g = n k_t Omega^2.
double uniform_hover_speed(const std::string& yaml) {
  const mb::RobotDescription d = mb::load_model(yaml);
  return std::sqrt(total_mass(yaml) * kG / (static_cast<double>(d.rotors.size()) * d.rotors[0].thrust_constant));
}

double tilt(const Eigen::VectorXd& x) {
  const Eigen::Matrix3d R = geometry::rotation_from_wxyz(x[3], x[4], x[5], x[6]);
  return std::acos(std::clamp(R(2, 2), -1.0, 1.0));
}

// ---- physics --------------------------------------------------------------------------------

TEST(SimMujoco, ExactHoverSpeedsHoldAltitude) {
  // Bare quadrotor: Omega_h = sqrt(m g / (4 k_t)) from the model alone.
  const double w = uniform_hover_speed(quadrotor_yaml());
  EXPECT_NEAR(w, 495.0, 1.0);  // the model YAML's own derivation
  Sim sim("model: " + quadrotor_yaml() + ", initial_position: [0, 0, 1], initial_rotor_speeds: [" + std::to_string(w) +
          "], " + kBare);
  sim.rotors(Eigen::VectorXd::Constant(4, w * w));
  double worst = 0;
  sim.run_until(2.0, [&] { worst = std::max(worst, (sim.position() - Eigen::Vector3d(0, 0, 1)).norm()); });
  EXPECT_LT(worst, 1e-3) << "drifted from the hover point";
  EXPECT_LT(tilt(sim.truth().x), 1e-6);
  // The accelerometer of a hovering vehicle reads +g up, the gyro nothing.
  const auto imu = sim.imu.latest();
  ASSERT_TRUE(imu);
  EXPECT_NEAR(imu->linear_acceleration.z(), kG, 1e-6);
  EXPECT_NEAR(imu->angular_velocity.norm(), 0.0, 1e-9);
}

TEST(SimMujoco, FrameworkHoverControlsHoldTheArmVehicle) {
  // With the arm the centre of mass is off the rotor centre: the framework's multibody model
  // (an independent implementation) gives per-rotor hover inputs and joint holding torques, and
  // the MuJoCo plant must agree with them.
  const mb::Model model(mb::load_model(quadrotor_arm_yaml()));
  mb::Data data = model.create_data();
  const Eigen::VectorXd r = model.neutral_state().r;
  const Eigen::VectorXd u = model.hover_controls(data, r);
  const Eigen::VectorXd speeds = u.head(4).cwiseSqrt();
  Sim sim("model: " + quadrotor_arm_yaml() +
          ", initial_position: [0, 0, 1], initial_rotor_speeds: " + format_exact_list(speeds) + ", " + kBare);
  sim.rotors(u.head(4));
  sim.joints(msg::JointControlMode::kPosition, r, u.tail(2));
  double worst = 0;
  sim.run_until(2.0, [&] { worst = std::max(worst, (sim.position() - Eigen::Vector3d(0, 0, 1)).norm()); });
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(tilt(sim.truth().x), 1e-4);
  EXPECT_NEAR((sim.joint().position - r).norm(), 0.0, 1e-4);
  // The plant's own hover solution (MuJoCo inverse dynamics) matches the framework's.
  sim.finish();
  const auto& hover = sim.report("hover_rotor_speeds").as_list();
  ASSERT_EQ(hover.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(hover[static_cast<std::size_t>(k)].as_double(), speeds[k], 1e-6 * speeds[k]);
}

TEST(SimMujoco, ThrustStepGivesTheExpectedAcceleration) {
  const double w = uniform_hover_speed(quadrotor_yaml());
  const double m = total_mass(quadrotor_yaml());
  Sim sim("model: " + quadrotor_yaml() + ", initial_position: [0, 0, 1], initial_rotor_speeds: [" + std::to_string(w) +
          "], motor_time_constant: 0, " + kBare);
  // 20 % more thrust: F = 1.2 m g up against m g, so a = 0.2 g (F = m a).
  sim.rotors(Eigen::VectorXd::Constant(4, 1.2 * w * w));
  sim.run_until(0.5);
  const double t = 0.5 - 0.002;  // the last published state
  const Eigen::VectorXd& x = sim.truth().x;
  const double a = (1.2 * m * kG - m * kG) / m;
  EXPECT_NEAR(x[12] / t, a, 1e-3 * a) << "vertical velocity (body nu_z, level vehicle)";
  EXPECT_NEAR(x[2] - 1.0, 0.5 * a * t * t, 5e-3 * 0.5 * a * t * t);
  // The accelerometer reads the specific force, thrust / m = 1.2 g.
  EXPECT_NEAR(sim.imu.latest()->linear_acceleration.z(), 1.2 * kG, 1e-6);
}

TEST(SimMujoco, RotorDragMomentsYawTheVehicleAsThePapersB) {
  // Spin +1 rotors (front, back) 10 % above hover in Omega^2, spin -1 rotors 10 % below: same
  // thrust, a net drag moment 0.4 k_m Omega_h^2 about +z (paper §II, B's rotor columns).
  const double w = uniform_hover_speed(quadrotor_yaml());
  const mb::RobotDescription d = mb::load_model(quadrotor_yaml());
  const double izz = d.bodies[0].inertia.rotational(2, 2);
  Sim sim("model: " + quadrotor_yaml() + ", initial_position: [0, 0, 1], initial_rotor_speeds: [" + std::to_string(w) +
          "], motor_time_constant: 0, " + kBare);
  Eigen::VectorXd u(4);
  u << 1.1 * w * w, 0.9 * w * w, 1.1 * w * w, 0.9 * w * w;
  sim.rotors(u);
  sim.run_until(0.5);
  const double yaw_acceleration = 0.4 * d.rotors[0].moment_constant * w * w / izz;
  EXPECT_NEAR(sim.truth().x[9], yaw_acceleration * 0.498, 1e-6 * yaw_acceleration);  // omega_z
  EXPECT_NEAR(sim.truth().x.segment<2>(7).norm(), 0.0, 1e-9);
  EXPECT_NEAR(sim.position().z(), 1.0, 1e-9);
}

TEST(SimMujoco, MotorLagReaches63PercentAfterOneTimeConstantAndSaturates) {
  Sim sim("model: " + quadrotor_yaml() + ", initial_position: [0, 0, 5], motor_time_constant: 0.05, " + kBare, 1000);
  EXPECT_EQ(sim.rotor_state.received(), 0u);
  sim.rotors(Eigen::VectorXd::Constant(4, 800.0 * 800.0));
  sim.run_until(0.051);  // the state published at t = 0.05 s
  EXPECT_NEAR(sim.rotor().speeds[0], 800.0 * (1 - std::exp(-1.0)), 0.5);
  sim.run_until(0.151);
  EXPECT_NEAR(sim.rotor().speeds[0], 800.0 * (1 - std::exp(-3.0)), 0.5);
  // Commands beyond the speed range saturate at max_speed (1070 rad/s) and min_speed (0).
  Eigen::VectorXd u(4);
  u << 2000.0 * 2000.0, -1.0e5, 800.0 * 800.0, 0.0;
  sim.rotors(u);
  sim.run_until(1.2);
  EXPECT_NEAR(sim.rotor().speeds[0], 1070.0, 1e-6);
  EXPECT_NEAR(sim.rotor().speeds[1], 0.0, 1e-6);
  EXPECT_NEAR(sim.rotor().speeds[2], 800.0, 1e-6);
}

TEST(SimMujoco, ServoReachesACommandedAngleWithinItsTorqueLimit) {
  // Zero gravity, rotors off: the base floats free and counter-rotates, the servos track the
  // joint angles (relative to the base) through their own PID loops.
  Sim sim("model: " + quadrotor_arm_yaml() + ", gravity: 0, initial_position: [0, 0, 5], " + kBare);
  Eigen::VectorXd target(2);
  target << 2.2, 0.8;
  sim.joints(msg::JointControlMode::kPosition, target);
  double peak1 = 0, peak2 = 0;
  sim.run_until(2.0, [&] {
    peak1 = std::max(peak1, std::abs(sim.joint().torque[0]));
    peak2 = std::max(peak2, std::abs(sim.joint().torque[1]));
  });
  EXPECT_NEAR(sim.joint().position[0], target[0], 5e-3);
  EXPECT_NEAR(sim.joint().position[1], target[1], 5e-3);
  EXPECT_NEAR(sim.joint().velocity.norm(), 0.0, 0.05);
  // A 0.9 rad step saturates the servos at the YAML's joint torque limits and never exceeds them.
  EXPECT_NEAR(peak1, 2.5, 1e-9);
  EXPECT_LE(peak2, 1.5 + 1e-9);
  EXPECT_GT(tilt(sim.truth().x), 0.05) << "the base should counter-rotate";

  // Torque mode applies the torque directly (limited).
  Eigen::VectorXd torque(2);
  torque << 0.0, 9.0;
  sim.joints(msg::JointControlMode::kTorque, {}, torque);
  sim.run_until(2.01);
  EXPECT_DOUBLE_EQ(sim.joint().torque[1], 1.5);
  EXPECT_DOUBLE_EQ(sim.joint().torque[0], 0.0);
}

// ---- gripper and object ----------------------------------------------------------------------

/// The arm folded under the vehicle, tip straight below the base origin (so that the object's
/// weight adds no moment), and the tip's world position there, from the framework's model.
struct GraspSetup {
  Eigen::VectorXd r = Eigen::VectorXd(2);
  Eigen::Vector3d base = Eigen::Vector3d(0, 0, 1.5);
  Eigen::Vector3d tip;
  Eigen::VectorXd hover;  // framework hover controls at r
  mb::Model model{mb::load_model(quadrotor_arm_yaml())};

  GraspSetup() {
    mb::Data data = model.create_data();
    const auto tip_x = [&](double r2) {
      r << 2.85, r2;
      geometry::Pose g;
      g.p = base;
      model.forward_kinematics(data, g, r);
      return model.frame_pose(data, model.tip_frame_id()).p;
    };
    double lo = 0.0, hi = 1.2;  // tip x decreases with r2 here
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (tip_x(mid).x() > base.x() ? lo : hi) = mid;
    }
    tip = tip_x(0.5 * (lo + hi));
    hover = model.hover_controls(data, r);
  }
  /// sim_mujoco params with the object's centre (its grasp point) `offset` from the tip.
  std::string params(const Eigen::Vector3d& offset) const {
    const Eigen::Vector3d stand = tip + offset - Eigen::Vector3d(0, 0, 0.03);
    return "model: " + quadrotor_arm_yaml() + ", initial_position: " + format_exact_list(base) +
           ", initial_joint_positions: " + format_exact_list(r) +
           ", start_in_hover: true, object_size: [0.05, 0.05, 0.06], object_mass: 0.1, stand_position: " +
           format_exact_list(stand) + ", gripper_travel_time: 0.1, grasp_tolerance: 0.02, " + kQuiet;
  }
};

TEST(SimMujoco, ClosingFarFromTheObjectDoesNotHold) {
  const GraspSetup s;
  EXPECT_NEAR(s.tip.head<2>().norm(), 0.0, 1e-9);
  Sim sim(s.params(Eigen::Vector3d(0.06, 0, 0)));  // 6 cm beside the tip
  sim.step();
  const Eigen::Vector3d object0 = sim.object().position;
  sim.gripper(true);
  sim.run_until(0.3);
  EXPECT_NEAR((sim.object().position - object0).norm(), 0.0, 1e-3) << "the object stays on its stand";
  EXPECT_TRUE(sim.grip().closed);
  EXPECT_DOUBLE_EQ(sim.grip().opening, 0.0);
  EXPECT_FALSE(sim.grip().held);
  sim.finish();
  EXPECT_EQ(sim.report("grasps").as_int(), 0);
  EXPECT_FALSE(sim.report("object_held").as_bool());
}

TEST(SimMujoco, GraspLiftCarryAndDrop) {
  const GraspSetup s;
  Sim sim(s.params(Eigen::Vector3d(0.005, 0, 0)));  // 5 mm off: within the 2 cm tolerance
  sim.step();
  const Eigen::Vector3d object0 = sim.object().position;
  EXPECT_NEAR((object0 - s.tip).norm(), 0.005, 1e-3);
  EXPECT_FALSE(sim.grip().held);
  EXPECT_FALSE(sim.grip().closed);

  // Closing takes the travel time (0.1 s): not held before, held once closed.
  sim.gripper(true);
  sim.run_until(0.05);
  EXPECT_FALSE(sim.grip().held);
  EXPECT_GT(sim.grip().opening, 0.0);
  sim.run_until(0.15);
  EXPECT_TRUE(sim.grip().closed);
  EXPECT_TRUE(sim.grip().held);

  // Lift with the object: 15 % more thrust than vehicle + object weigh.
  const double m_vehicle = total_mass(quadrotor_arm_yaml());
  const double scale = 1.15 * (m_vehicle + 0.1) / m_vehicle;
  sim.rotors(scale * s.hover.head(4));
  sim.joints(msg::JointControlMode::kPosition, s.r, scale * s.hover.tail(2));
  mb::Data data = s.model.create_data();
  mb::State state = s.model.neutral_state();
  double worst_tip_to_object = 0;
  const double z0 = sim.position().z();
  sim.run_until(1.0, [&] {
    mb::state_from_flat(sim.truth().x, state);
    s.model.forward_kinematics(data, state.g, state.r);
    const Eigen::Vector3d tip = s.model.frame_pose(data, s.model.tip_frame_id()).p;
    const double gap = (sim.object().position - tip).norm();
    worst_tip_to_object = std::max(worst_tip_to_object, gap);
    // Never held unless the object is at the gripper.
    if (sim.grip().held) {
      EXPECT_LT(gap, 0.02) << "held at t = " << sim.time();
    }
  });
  const double climbed = sim.position().z() - z0;
  EXPECT_GT(climbed, 0.4) << "the vehicle should climb (0.15 g for 0.85 s is 0.53 m)";
  EXPECT_NEAR(sim.object().position.z() - object0.z(), climbed, 0.02) << "the object moves with the vehicle";
  EXPECT_LT(worst_tip_to_object, 0.01) << "the object stays at the tip";
  EXPECT_TRUE(sim.grip().held);

  // Opening releases at once; the object falls freely from the climbing vehicle's velocity.
  sim.gripper(false);
  const double z_release = sim.object().position.z();
  const Eigen::VectorXd& x = sim.truth().x;  // n = 2: nu = x[12..14]
  const double vz_release = (geometry::rotation_from_wxyz(x[3], x[4], x[5], x[6]) * x.segment<3>(12)).z();
  EXPECT_LT(tilt(x), 0.1);
  sim.run_until(1.01);
  EXPECT_FALSE(sim.grip().held);
  sim.run_until(1.3);
  const double dt = 0.3, t_free = 0.298;
  EXPECT_NEAR(sim.object().position.z() - z_release, vz_release * dt - 0.5 * kG * t_free * t_free, 0.02);
  EXPECT_GT(sim.position().z() - sim.object().position.z(), 0.54 + 0.3) << "the vehicle climbs on without it";
  EXPECT_FALSE(sim.grip().held);
  EXPECT_DOUBLE_EQ(sim.grip().opening, 1.0);
  sim.finish();
  EXPECT_EQ(sim.report("grasps").as_int(), 1);
}

TEST(SimMujoco, ObjectRestsOnItsStandAndTheVehicleOnTheGround) {
  // Without the vehicle near it, the object stays on its stand.
  Sim sim("model: " + quadrotor_yaml() + ", initial_position: [-1, 0, 0], stand_position: [0, 0, 0.8], " + kQuiet);
  sim.run_until(1.0);
  EXPECT_NEAR(sim.object().position.z(), 0.8 + 0.03, 1e-3);
  EXPECT_NEAR(sim.object().position.head<2>().norm(), 0.0, 1e-6);
  // The vehicle rests on the ground (contact), it does not fall through.
  EXPECT_GT(sim.position().z(), -0.01);
  EXPECT_LT(sim.position().z(), 0.05);
}

TEST(SimMujoco, MassScalingChangesTheHoverThrustNeeded) {
  const double w = uniform_hover_speed(quadrotor_yaml());
  const std::string base = "model: " + quadrotor_yaml() + ", initial_position: [0, 0, 2], initial_rotor_speeds: [" +
                           std::to_string(w) + "], motor_time_constant: 0, mass_scale: 1.2, " + kBare;
  {
    // The nominal hover input no longer holds a 20 % heavier vehicle: it sinks at g / 6.
    Sim sim(base);
    sim.rotors(Eigen::VectorXd::Constant(4, w * w));
    sim.run_until(1.0);
    EXPECT_NEAR(sim.position().z() - 2.0, -0.5 * kG * (1 - 1 / 1.2) * 0.998 * 0.998, 0.01);
  }
  {
    // 20 % more thrust holds it.
    Sim sim(base);
    sim.rotors(Eigen::VectorXd::Constant(4, 1.2 * w * w));
    sim.run_until(1.0);
    EXPECT_NEAR(sim.position().z() - 2.0, 0.0, 5e-3);
    sim.finish();
    const double hover = sim.report("hover_rotor_speeds").as_list()[0].as_double();
    EXPECT_NEAR(hover * hover, 1.2 * w * w, 1e-6 * w * w);
  }
}

// ---- sensors and conventions ------------------------------------------------------------------

TEST(SimMujoco, TruthStateFollowsTheFlatConventionAndSensorsTheirRates) {
  // Rolled 90 deg about x, rotors off: free fall. nu = R^T v_world, the accelerometer reads 0.
  const double s = std::sqrt(0.5);
  Sim sim("model: " + quadrotor_yaml() +
          ", ground: false, object: false, initial_position: [0, 0, 10], "
          "initial_orientation: [" +
          std::to_string(s) + ", " + std::to_string(s) + ", 0, 0], " + kQuiet +
          ", mocap_rate: 120, mocap_latency: 0.01, imu_rate: 250");
  std::size_t mocap = 0, imu = 0;
  const Time period = from_seconds(0.002), latency = from_seconds(0.01);
  sim.run_until(0.5, [&] {
    const Time stepped = from_seconds(sim.time()) - period;
    while (auto m = sim.mocap_pose.take()) {
      // Sample k at the first physics step at or after k / 120 s; published at the first node
      // step at or after stamp + latency.
      const Time due = static_cast<Time>(static_cast<double>(mocap) * (1e9 / 120) + 0.5);
      EXPECT_EQ(m->stamp, (due + 999'999) / 1'000'000 * 1'000'000) << "sample " << mocap;
      EXPECT_LE(m->stamp + latency, stepped);
      EXPECT_GT(m->stamp + latency, stepped - period);
      ++mocap;
    }
    while (sim.imu.take()) ++imu;
  });
  EXPECT_EQ(mocap, 59u);  // stamps up to 0.488 s (+ 10 ms latency <= 0.498 s, the last step)
  EXPECT_EQ(imu, 125u);   // 250 Hz over [0, 0.5)
  const Eigen::VectorXd& x = sim.truth().x;
  const double t = 0.498;
  EXPECT_NEAR(x[3], s, 1e-9);
  EXPECT_NEAR(x[4], s, 1e-9);
  // World velocity (0, 0, -g t); in body axes (roll +90 deg: body y = world z) that is (0, -g t, 0).
  EXPECT_NEAR(x[10], 0.0, 1e-9);
  EXPECT_NEAR(x[11], -kG * t, 1e-9);
  EXPECT_NEAR(x[12], 0.0, 1e-9);
  EXPECT_NEAR(sim.imu.latest()->linear_acceleration.norm(), 0.0, 1e-9);
}

TEST(SimMujoco, SensorNoiseAndBiasHaveTheirStatistics) {
  // Default sensor noise on a hovering vehicle: white noise of the given deviation around the
  // truth plus a constant bias drawn once from the seed.
  const double w = uniform_hover_speed(quadrotor_yaml());
  const auto stats = [&](std::uint64_t seed) {
    Sim sim("model: " + quadrotor_yaml() + ", initial_position: [0, 0, 1], initial_rotor_speeds: [" +
                std::to_string(w) + "], object: false",
            500, seed);
    std::vector<double> az, gx, px;
    sim.run_until(2.0, [&] {
      while (auto m = sim.imu.take()) {
        az.push_back(m->linear_acceleration.z());
        gx.push_back(m->angular_velocity.x());
      }
      while (auto m = sim.mocap_pose.take()) px.push_back(m->position.x());
    });
    const auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return s / static_cast<double>(v.size());
    };
    const auto stddev = [&](const std::vector<double>& v) {
      const double m = mean(v);
      double s = 0;
      for (double x : v) s += (x - m) * (x - m);
      return std::sqrt(s / static_cast<double>(v.size() - 1));
    };
    EXPECT_EQ(az.size(), 1000u);
    EXPECT_NEAR(stddev(az), 0.05, 0.006);  // accel_noise
    EXPECT_NEAR(stddev(gx), 0.005, 6e-4);  // gyro_noise
    EXPECT_NEAR(stddev(px), 5e-4, 8e-5);   // mocap_position_noise
    EXPECT_NEAR(mean(px), 0.0, 1e-4);
    EXPECT_LT(std::abs(mean(az) - kG), 4 * 0.05);  // within a few accel_bias deviations
    return std::array<double, 2>{mean(az) - kG, mean(gx)};
  };
  const auto a = stats(1), b = stats(2);
  // The biases are the seed's: another seed draws others (far apart compared with the means' noise).
  EXPECT_GT(std::abs(a[0] - b[0]) + 10 * std::abs(a[1] - b[1]), 0.01);
}

TEST(SimMujoco, WindPushesTheVehicle) {
  const double w = uniform_hover_speed(quadrotor_yaml());
  const double m = total_mass(quadrotor_yaml());
  Sim sim("model: " + quadrotor_yaml() + ", initial_position: [0, 0, 2], initial_rotor_speeds: [" + std::to_string(w) +
          "], wind_mean: [0.7, 0, 0], " + kBare);
  sim.run_until(1.0);
  // A steady 0.7 N push on the level vehicle: x = F / (2 m) t^2.
  EXPECT_NEAR(sim.position().x(), 0.7 / (2 * m) * 0.998 * 0.998, 2e-3);
}

// ---- determinism and failures ------------------------------------------------------------------

TEST(SimMujoco, SameSeedGivesByteIdenticalRecordings) {
  const auto graph = source_path("configs/graphs/sim_plant_hover.yaml");
  const std::vector<std::string> noisy = {"duration=1", "plant.wind_gust_std=0.3", "plant.rotor_noise=0.02",
                                          "plant.joint_position_noise=0.001"};
  TempDir a, b, c;
  ASSERT_TRUE(run_graph(graph, noisy, a.path()).success);
  ASSERT_TRUE(run_graph(graph, noisy, b.path()).success);
  std::vector<std::string> other = noisy;
  other.push_back("seed=6");
  ASSERT_TRUE(run_graph(graph, other, c.path()).success);
  const std::size_t compared = expect_same_logs(a.path(), b.path());
  EXPECT_GE(compared, 10u);
  for (const char* topic : {"plant.truth_state.csv", "plant.mocap_pose.csv", "plant.imu.csv"})
    EXPECT_NE(read_file(a.path() / "log" / topic), read_file(c.path() / "log" / topic)) << topic;
  // The generated MJCF is written beside the logs, for MuJoCo's viewer.
  EXPECT_NE(read_file(a.path() / "plant.mjcf.xml").find("<freejoint name=\"osprey_base_free\"/>"), std::string::npos);
}

TEST(SimMujoco, HoverGraphHoldsItsPose) {
  TempDir out;
  const RunResult r = run_graph(source_path("configs/graphs/sim_plant_hover.yaml"), {"duration=2"}, out.path());
  ASSERT_TRUE(r.success) << r.stop_reason;
  const TopicLog log = read_topic_log(out.path() / "log" / "plant.truth_state.csv");
  ASSERT_EQ(log.rows.size(), 1000u);
  const auto& last = log.rows.back();
  EXPECT_NEAR(last[log.column("x.0")], -1.5, 1e-3);
  EXPECT_NEAR(last[log.column("x.2")], 1.0, 1e-3);
  EXPECT_EQ(log.column("valid"), log.columns.size() - 1);
}

TEST(SimMujoco, DivergingPhysicsStopsTheRunWithAnError) {
  // A link with a vanishing inertia driven at its torque limit: no timestep can follow it.
  TempDir dir;
  dir.write("tiny.urdf", R"(<?xml version="1.0"?>
<robot name="tiny">
  <link name="base_link"><inertial><mass value="1.4"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>
  <joint name="spin" type="continuous"><parent link="base_link"/><child link="flywheel"/><axis xyz="0 0 1"/><limit effort="2" velocity="5"/></joint>
  <link name="flywheel"><inertial><mass value="1e-5"/><inertia ixx="1e-11" ixy="0" ixz="0" iyy="1e-11" iyz="0" izz="1e-11"/></inertial></link>
</robot>)");
  const auto yaml = dir.write("tiny.yaml", R"(urdf: tiny.urdf
base_link: base_link
tip_link: flywheel
rotor_defaults: {axis: [0, 0, 1], thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1000}
rotors:
  - {name: a, position: [0.2, 0, 0], spin: 1}
  - {name: b, position: [-0.2, 0, 0], spin: 1}
)");
  Sim sim("model: " + yaml.string() + ", initial_position: [0, 0, 1], object: false");
  sim.joints(msg::JointControlMode::kTorque, {}, Eigen::VectorXd::Constant(1, 2.0));
  for (int i = 0; i < 10 && !sim.context().stop_requested; ++i) sim.step();
  ASSERT_TRUE(sim.context().stop_requested);
  EXPECT_FALSE(sim.context().stop_success);
  EXPECT_NE(sim.context().stop_reason.find("physics diverged"), std::string::npos) << sim.context().stop_reason;
  EXPECT_NE(sim.context().stop_reason.find("spin"), std::string::npos) << sim.context().stop_reason;
  EXPECT_TRUE(sim.context().reports.find("error"));
  // Nothing is published after the failure, and what was published is finite.
  const std::uint64_t published = sim.truth_state.received();
  EXPECT_TRUE(sim.truth().x.allFinite());
  sim.step();
  EXPECT_EQ(sim.truth_state.received(), published);
}

// ---- bad input ----------------------------------------------------------------------------------

std::string configure_error(const std::string& params, double rate = 500) {
  try {
    Sim sim(params, rate);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SimMujoco, BadParametersAreRejectedWithTheFieldNamed) {
  const std::string model = "model: " + quadrotor_arm_yaml();
  struct Case {
    std::string params;
    double rate;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {model + ", servo_kp: [1, 2, 3]", 500, {"servo_kp", "expected 1 value", "joint_1, joint_2", "got 3"}},
      {model, 300, {"timestep", "300 Hz", "whole number of physics steps"}},
      {model + ", mocap_rate: 5000", 500, {"mocap_rate", "at most 1 / timestep"}},
      {model + ", initial_joint_positions: [0.2, 0]",
       500,
       {"initial_joint_positions", "joint_1", "outside its limits"}},
      {model + ", initial_joint_positions: [1.5]", 500, {"initial_joint_positions", "expected 2 values"}},
      {model + ", initial_rotor_speeds: [100, 100]",
       500,
       {"initial_rotor_speeds", "one per rotor: front, right, back, left"}},
      {model + ", initial_rotor_speeds: [2000]", 500, {"initial_rotor_speeds", "rotor 'front'", "speed range"}},
      {model + ", initial_rotor_speeds: [500], start_in_hover: true", 500, {"initial_rotor_speeds", "not both"}},
      {model + ", initial_orientation: [0, 0, 0, 0]", 500, {"initial_orientation", "non-zero quaternion"}},
      {model + ", place_position: [1, 0, -0.5]", 500, {"place_position", "z >= 0"}},
      {model + ", initial_orientation: [0.9, 0.3, 0, 0], start_in_hover: true", 500, {"start_in_hover", "cannot hold"}},
  };
  for (const Case& c : cases) {
    const std::string error = configure_error(c.params, c.rate);
    for (const std::string& fragment : c.expect)
      EXPECT_NE(error.find(fragment), std::string::npos) << fragment << " in: " << error;
  }
  // Schema violations are caught before the plugin runs, with the field and the range.
  const std::string range = configure_error(model + ", mass_scale: 50");
  EXPECT_NE(range.find("mass_scale"), std::string::npos) << range;
  EXPECT_NE(range.find("out of range"), std::string::npos) << range;
}

TEST(SimMujoco, BadModelFilesAreRejectedWithTheirLocation) {
  TempDir dir;
  const auto yaml =
      dir.write("bad.yaml", "urdf: " + source_path("configs/models/quadrotor_arm.urdf").string() +
                                "\nbase_link: base_lnk\ntip_link: gripper_tip\n"
                                "rotors: [{name: a, position: [0.2, 0, 0], spin: 1, thrust_constant: 1e-5, "
                                "moment_constant: 1e-7, min_speed: 0, max_speed: 1000}]\n");
  const std::string error = configure_error("model: " + yaml.string());
  EXPECT_NE(error.find("parameter 'model'"), std::string::npos) << error;
  EXPECT_NE(error.find("bad.yaml:"), std::string::npos) << error;
  EXPECT_NE(error.find("did you mean 'base_link'"), std::string::npos) << error;
  // A moving link with a name the simulator reserves for its scene.
  dir.write("reserved.urdf", R"(<?xml version="1.0"?>
<robot name="reserved">
  <link name="base_link"><inertial><mass value="1.4"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>
  <joint name="hook" type="revolute"><parent link="base_link"/><child link="osprey_object"/><origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="osprey_object"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
</robot>)");
  const auto reserved = dir.write("reserved.yaml", R"(urdf: reserved.urdf
base_link: base_link
tip_link: osprey_object
rotors: [{name: a, position: [0.2, 0, 0], spin: 1, thrust_constant: 1e-5, moment_constant: 1e-7, min_speed: 0, max_speed: 2000}]
)");
  const std::string reserved_error = configure_error("model: " + reserved.string());
  EXPECT_NE(reserved_error.find("parameter 'model'"), std::string::npos) << reserved_error;
  EXPECT_NE(reserved_error.find("'osprey_object'"), std::string::npos) << reserved_error;
  EXPECT_NE(reserved_error.find("reserves"), std::string::npos) << reserved_error;
}

TEST(SimMujoco, MujocoCompileErrorsAreSurfacedWithTheirContext) {
  // The framework accepts a joint whose limits coincide; MuJoCo does not.
  TempDir dir;
  dir.write("locked.urdf", R"(<?xml version="1.0"?>
<robot name="locked">
  <link name="base_link"><inertial><mass value="1.4"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>
  <joint name="stuck" type="revolute"><parent link="base_link"/><child link="arm"/><origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/><limit lower="0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <link name="arm"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
</robot>)");
  const auto yaml = dir.write("locked.yaml", R"(urdf: locked.urdf
base_link: base_link
tip_link: arm
rotors: [{name: a, position: [0.2, 0, 0], spin: 1, thrust_constant: 1e-5, moment_constant: 1e-7, min_speed: 0, max_speed: 2000}]
)");
  const std::string error = configure_error("model: " + yaml.string());
  for (const char* fragment : {"parameter 'model'", "MuJoCo could not compile the plant generated from", "locked.yaml",
                               "range[0] should be smaller than range[1] in joint 'stuck'", "generated MJCF"})
    EXPECT_NE(error.find(fragment), std::string::npos) << fragment << " in: " << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

TEST(SimMujoco, MasslessLinksAreSimulatedWithMujocosMinimumMass) {
  // A 2-DoF wrist built from two joints with a massless link between them (common in URDFs):
  // MuJoCo needs mass on every moving body; the plant still hovers on its own hover solution.
  TempDir dir;
  dir.write("wrist.urdf", R"(<?xml version="1.0"?>
<robot name="wrist">
  <link name="base_link"><inertial><mass value="1.4"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>
  <joint name="pitch" type="revolute"><parent link="base_link"/><child link="between"/><origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="between"/>
  <joint name="roll" type="revolute"><parent link="between"/><child link="hand"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="hand"><inertial><origin xyz="0 0 -0.05"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
</robot>)");
  const auto yaml = dir.write("wrist.yaml", R"(urdf: wrist.urdf
base_link: base_link
tip_link: hand
rotor_defaults: {axis: [0, 0, 1], thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {name: front, position: [0.25, 0, 0], spin: 1}
  - {name: right, position: [0, -0.25, 0], spin: -1}
  - {name: back, position: [-0.25, 0, 0], spin: 1}
  - {name: left, position: [0, 0.25, 0], spin: -1}
)");
  Sim sim("model: " + yaml.string() + ", initial_position: [0, 0, 1], start_in_hover: true, " + kBare);
  sim.run_until(1.0);
  EXPECT_LT((sim.position() - Eigen::Vector3d(0, 0, 1)).norm(), 1e-6);
  EXPECT_LT(sim.joint().position.norm(), 1e-6);
}

TEST(SimMujoco, MalformedCommandsFailTheRunNamingThePort) {
  Sim sim("model: " + quadrotor_arm_yaml());
  sim.rotors(Eigen::VectorXd::Constant(3, 1e5));
  try {
    sim.step();
    FAIL() << "a 3-rotor command for a 4-rotor model was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rotor_command: speeds_squared has 3 entries"), std::string::npos) << e.what();
  }
}

TEST(SimMujoco, CliRunsTheHoverGraphAndRejectsABadParameter) {
  TempDir out;
  const std::string graph = source_path("configs/graphs/sim_plant_hover.yaml").string();
  const auto ok = run_cli("run " + graph + " --duration 0.5 --out " + out.path().string() + " --log-level warn");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const auto bad = run_cli("run " + graph + " --duration 0.5 --set plant.servo_kd=[1,2,3] --log-level off");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("servo_kd"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("got 3"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace osprey::test
