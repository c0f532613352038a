// sim_mujoco: the simulated hardware of an aerial manipulator (issue 5). MuJoCo physics of the
// robot described by the same URDF + rotor YAML as the dynamics models (an independent
// implementation of the same physics), with rotor lag, servo loops, a gripper that really holds
// the object, model mismatch, wind, and the vehicle's sensors. See README.md.
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "commands.hpp"
#include "noise.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/format.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/plugin.hpp"
#include "plant.hpp"
#include "plant_messages.hpp"
#include "sensors.hpp"
#include "sim_params.hpp"

namespace {

namespace mb = osprey::multibody;
namespace sim = osprey::sim_mujoco;
using osprey::InputError;
using osprey::Time;

using sim::join_names;
using sim::reject;
using sim::vector3;

class SimMujoco final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "sim_mujoco";
    d.version = "1.0.0";
    d.description =
        "MuJoCo plant of a multirotor with an arm from the model's URDF + rotor YAML: rotor lag, servo PID, a "
        "gripper that holds the object by a weld, model mismatch, wind; mocap, IMU, joint, gripper, object and truth "
        "outputs";
    d.default_rate_hz = 500.0;
    d.params = {
        ParamSpec::path("model").describe(
            "model YAML (URDF, base and tip links, rotors, joint torque limits), as the dynamics models take it"),
        ParamSpec::real("timestep", 1e-3)
            .range(1e-5, 1e-2)
            .describe("physics step [s]; the node's period must be a whole number of steps"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("gravity along -z [m/s^2]"),
        // initial state
        ParamSpec::reals("initial_position", std::vector<double>{-1.5, 0.0, 1.0})
            .length(3)
            .describe("base link origin in the world at t = 0 [m]"),
        ParamSpec::reals("initial_orientation", std::vector<double>{1, 0, 0, 0})
            .length(4)
            .describe("base link orientation at t = 0, quaternion (w, x, y, z); normalized"),
        ParamSpec::reals("initial_joint_positions", std::vector<double>{})
            .describe("r at t = 0, one per joint [rad]; empty: 0 clamped into each joint's limits"),
        ParamSpec::reals("initial_rotor_speeds", std::vector<double>{})
            .at_least(0)
            .describe("rotor speeds at t = 0 [rad/s]: one for all or one per rotor; empty: each rotor's min_speed"),
        ParamSpec::boolean("start_in_hover", false)
            .describe("start the rotors at the speeds that hold the initial state still, solved on the simulated plant "
                      "itself; until the first joint command the servos add the holding torques as feedforward"),
        // rotors
        ParamSpec::real("motor_time_constant", 0.02)
            .range(0, 10)
            .describe("first-order lag of the rotor speeds [s]; 0: none"),
        ParamSpec::real("rotor_noise", 0.0)
            .range(0, 1)
            .describe("relative standard deviation of each rotor's thrust and drag, white, redrawn every physics step"),
        ParamSpec::real("propeller_radius", 0.127)
            .range(0, 2)
            .describe("radius of the rotor discs (contact with the ground and pads only) [m]"),
        // servos
        ParamSpec::reals("servo_kp", std::vector<double>{20.0})
            .at_least(0)
            .describe("servo PID proportional gain [N m/rad]: one for all or one per joint"),
        ParamSpec::reals("servo_ki", std::vector<double>{10.0})
            .at_least(0)
            .describe("servo PID integral gain [N m/(rad s)]: one for all or one per joint"),
        ParamSpec::reals("servo_kd", std::vector<double>{0.5})
            .at_least(0)
            .describe("servo PID derivative gain [N m s/rad]: one for all or one per joint"),
        ParamSpec::real("joint_damping", 0.0)
            .range(0, 100)
            .describe("viscous damping of every arm joint [N m s/rad] (mismatch: the models have none)"),
        ParamSpec::real("joint_armature", 0.0)
            .range(0, 10)
            .describe("reflected rotor inertia of every servo [kg m^2] (mismatch: the models have none)"),
        // model mismatch
        ParamSpec::real("mass_scale", 1.0)
            .range(0.1, 10)
            .describe("scales every robot body's mass (and inertia tensor)"),
        ParamSpec::real("inertia_scale", 1.0)
            .range(0.1, 10)
            .describe("scales every robot body's rotational inertia on top of mass_scale"),
        ParamSpec::reals("base_com_offset", std::vector<double>{0, 0, 0})
            .length(3)
            .range(-0.5, 0.5)
            .describe("added to the base body's centre of mass, base link frame [m]"),
        ParamSpec::real("thrust_scale", 1.0).range(0.1, 10).describe("scales every rotor's thrust constant k_t"),
        ParamSpec::real("moment_scale", 1.0).range(0, 10).describe("scales every rotor's moment constant k_m"),
        // wind
        ParamSpec::reals("wind_mean", std::vector<double>{0, 0, 0})
            .length(3)
            .range(-100, 100)
            .describe("steady wind force on the base, world frame [N]"),
        ParamSpec::real("wind_gust_std", 0.0)
            .range(0, 100)
            .describe("standard deviation of the gust force per axis [N] (Ornstein-Uhlenbeck, seeded)"),
        ParamSpec::real("wind_gust_time_constant", 1.0).range(1e-3, 1e4).describe("correlation time of the gusts [s]"),
        // scene
        ParamSpec::boolean("ground", true).describe("a ground plane at z = 0"),
        ParamSpec::boolean("object", true).describe("the object, its stand and the drop-off pad"),
        ParamSpec::real("object_mass", 0.1).range(1e-3, 10).describe("[kg]"),
        ParamSpec::reals("object_size", std::vector<double>{0.05, 0.05, 0.06})
            .length(3)
            .range(5e-3, 2)
            .describe("box side lengths (x, y, z) [m]"),
        ParamSpec::reals("grasp_offset", std::vector<double>{0, 0, 0})
            .length(3)
            .range(-1, 1)
            .describe("grasp point from the object's centre, object axes [m]"),
        ParamSpec::reals("stand_position", std::vector<double>{0.0, 0.0, 0.87})
            .length(3)
            .range(-1e3, 1e3)
            .describe("centre of the stand's top face [m]; the object starts on it; z = 0: on the ground"),
        ParamSpec::reals("place_position", std::vector<double>{1.5, 0.0, 0.87})
            .length(3)
            .range(-1e3, 1e3)
            .describe("centre of the drop-off pad's top face [m]; z = 0: on the ground"),
        ParamSpec::reals("stand_size", std::vector<double>{0.2, 0.2})
            .length(2)
            .range(1e-3, 10)
            .describe("top-face side lengths of the stand and the pad [m]"),
        ParamSpec::real("grasp_tolerance", 0.02)
            .range(1e-3, 0.5)
            .describe("closing grasps when the tip is this close to the grasp point [m]"),
        ParamSpec::real("gripper_travel_time", 0.2)
            .range(0, 10)
            .describe("time of a full open/close stroke [s]; 0: instantaneous"),
        // sensors
        ParamSpec::real("mocap_rate", 120.0).range(1, 1e5).describe("motion capture rate [Hz], at most 1 / timestep"),
        ParamSpec::real("mocap_latency", 0.005)
            .range(0, 1)
            .describe("delay from a mocap sample to its publication [s]"),
        ParamSpec::real("mocap_position_noise", 5e-4)
            .range(0, 1)
            .describe("standard deviation of the mocap position per axis [m]"),
        ParamSpec::real("mocap_orientation_noise", 2e-3)
            .range(0, 1)
            .describe("standard deviation of the mocap attitude per body axis [rad]"),
        ParamSpec::real("imu_rate", 500.0).range(1, 1e5).describe("IMU rate [Hz], at most 1 / timestep"),
        ParamSpec::real("imu_latency", 0.0).range(0, 1).describe("delay from an IMU sample to its publication [s]"),
        ParamSpec::real("gyro_noise", 5e-3).range(0, 10).describe("gyroscope white noise per axis [rad/s]"),
        ParamSpec::real("gyro_bias", 2e-3)
            .range(0, 10)
            .describe("standard deviation of the gyroscope's constant bias per axis, drawn once from the seed [rad/s]"),
        ParamSpec::real("accel_noise", 5e-2).range(0, 100).describe("accelerometer white noise per axis [m/s^2]"),
        ParamSpec::real("accel_bias", 5e-2)
            .range(0, 100)
            .describe(
                "standard deviation of the accelerometer's constant bias per axis, drawn once from the seed [m/s^2]"),
        ParamSpec::real("joint_position_noise", 0.0)
            .range(0, 1)
            .describe("encoder noise on joint_state positions [rad]"),
        ParamSpec::real("joint_velocity_noise", 0.0).range(0, 10).describe("noise on joint_state velocities [rad/s]"),
        ParamSpec::real("max_velocity", 1e3)
            .range(1, 1e9)
            .describe("any generalized velocity above this is divergence: the node reports an error and stops the run "
                      "[m/s, rad/s]"),
    };
    d.reports = {
        {"physics_steps", "physics steps taken"},
        {"sim_time_s", "simulated time [s]"},
        {"final_position", "base position at the end [m]"},
        {"hover_rotor_speeds", "rotor speeds of the hover equilibrium"},
        {"hover_joint_torques", "joint torques of the hover equilibrium [N m]"},
        {"grasps", "grasps the gripper made"},
        {"object_position", "object position at the end [m]"},
        {"object_held", "the gripper holds the object at the end"},
        {"object_distance_to_place", "object distance to its drop-off at the end [m]"},
        {"error", "why the simulation failed (only after a failure)"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    const mb::RobotDescription robot = mb::load_model_param(p);
    model_.emplace(mb::model_from_param(p, robot, Eigen::Vector3d(0, 0, -p.get_double("gravity"))));
    const int n = model_->num_joints();
    const int nr = model_->num_rotors();
    for (std::size_t i = 1; i < robot.bodies.size(); ++i) joint_names_.push_back(robot.bodies[i].joint_name);
    for (const auto& r : robot.rotors) rotor_names_.push_back(r.name);
    for (const auto& r : robot.rotors) {
      if (!(r.thrust_constant > 0))
        reject(p, "model",
               "rotor '" + r.name + "' has thrust_constant " + osprey::format_significant(r.thrust_constant) +
                   "; the simulator needs k_t > 0");
      rotor_min_.push_back(r.min_speed);
      rotor_max_.push_back(r.max_speed);
    }

    const sim::StepTiming timing = sim::step_timing(p, context().rate_hz());
    dt_ns_ = timing.dt_ns;
    period_ = timing.period;

    sim::PlantConfig config = sim::plant_config(p, robot, *model_, joint_names_);

    const sim::MjcfOptions mjcf_options = config.mjcf;
    try {
      plant_ = std::make_unique<sim::Plant>(std::move(config));
    } catch (const sim::PlantError& e) {
      // Keep the MJCF MuJoCo refused, so that the line numbers in its message can be looked up.
      std::string xml;
      try {
        xml = sim::generate_mjcf(robot, mjcf_options).xml;
      } catch (const std::invalid_argument&) {}
      const std::string file = xml.empty() ? std::string() : write_mjcf(xml);
      std::string hint;
      if (!file.empty())
        hint = "; the generated MJCF is " + file;
      else if (!xml.empty())
        hint = "; run with an output folder (--out) to keep the generated MJCF";
      reject(p, "model", e.what() + hint);
    }
    write_mjcf(plant_->mjcf());
    for (const auto& b : plant_->mjcf_info().massless_bodies)
      log().warn("link '" + b + "' has no mass; MuJoCo needs some: simulated with " +
                 osprey::format_significant(sim::kMinimumBodyMass) + " kg");

    configure_initial_state(p, n, nr);
    sensors_.configure(p, context().seed());
    rotor_rng_.emplace(context().seed(), sim::kRotorNoise);
    object_place_ = vector3(p, "place_position") + Eigen::Vector3d(0, 0, 0.5 * vector3(p, "object_size").z());

    // Until the first commands: hold the initial rotor speeds and joint positions (in hover with
    // the holding torques as feedforward), gripper open.
    inputs_.rotor_speed_command = plant_->rotor_speeds();
    inputs_.rotor_gain = Eigen::VectorXd::Ones(nr);
    inputs_.joint_mode = osprey::msg::JointControlMode::kPosition;
    inputs_.joint_position.resize(n);
    plant_->joint_positions(inputs_.joint_position);
    inputs_.joint_velocity = Eigen::VectorXd::Zero(n);
    inputs_.joint_torque = start_in_hover_ && hover_ ? hover_->joint_torques : Eigen::VectorXd::Zero(n);
    inputs_.gripper_close = false;

    wind_.emplace(context().seed(), sim::kWind, vector3(p, "wind_mean"), p.get_double("wind_gust_std"),
                  p.get_double("wind_gust_time_constant"), p.get_double("timestep"));
    rotor_noise_std_ = p.get_double("rotor_noise");

    log().info("plant from " + robot.source + ": " + std::to_string(n) + " joints, " + std::to_string(nr) +
               " rotors, timestep " + osprey::format_significant(p.get_double("timestep")) + " s, " +
               std::to_string(period_ / dt_ns_) + " physics steps per node step");
  }

  void DoStep(Time t) override {
    if (failed_) return;
    advance_to(t - t % dt_ns_);  // real time: catch up to the executor's clock
    if (failed_) return;
    read_commands();
    publish_node_rate_outputs();
    if (!context().real_time()) advance_to(t + period_);  // sim time: the plant is exact at every release
    if (failed_) return;
    sensors_.publish_due(t, mocap_pose_, imu_);
  }

  void DoDeactivate() override {
    if (!plant_) return;
    auto& c = context();
    c.report("physics_steps", osprey::Value::from_int(physics_steps_));
    c.report("sim_time_s", osprey::Value::from_double(osprey::to_seconds(sim_ns_)));
    const osprey::geometry::Pose base = plant_->base_pose();
    c.report("final_position", osprey::Value::from_doubles({base.p.x(), base.p.y(), base.p.z()}));
    if (hover_) {
      c.report("hover_rotor_speeds", from_vector(hover_->rotor_speeds));
      c.report("hover_joint_torques", from_vector(hover_->joint_torques));
    }
    c.report("grasps", osprey::Value::from_int(plant_->grasps()));
    if (plant_->has_object()) {
      const Eigen::Vector3d object = plant_->object_pose().p;
      c.report("object_position", osprey::Value::from_doubles({object.x(), object.y(), object.z()}));
      c.report("object_held", osprey::Value::from_bool(plant_->object_held()));
      c.report("object_distance_to_place", osprey::Value::from_double((object - object_place_).norm()));
    }
  }

 private:
  static osprey::Value from_vector(const Eigen::VectorXd& v) {
    return osprey::Value::from_doubles(std::vector<double>(v.data(), v.data() + v.size()));
  }

  void configure_initial_state(const osprey::Params& p, int n, int nr) {
    osprey::geometry::Pose base;
    base.p = vector3(p, "initial_position");
    const std::vector<double> q = p.get_doubles("initial_orientation");
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(norm > 1e-9)) reject(p, "initial_orientation", "expected a non-zero quaternion (w, x, y, z)");
    base.R = osprey::geometry::rotation_from_wxyz(q[0], q[1], q[2], q[3]);

    Eigen::VectorXd r = model_->neutral_state().r;
    const std::vector<double> r_param = p.get_doubles("initial_joint_positions");
    if (!r_param.empty()) {
      if (static_cast<int>(r_param.size()) != n)
        reject(p, "initial_joint_positions",
               "expected " + std::to_string(n) + " values (" + join_names(joint_names_) + "), got " +
                   std::to_string(r_param.size()));
      for (int j = 0; j < n; ++j) {
        const double lo = model_->joint_lower_limit()[j], hi = model_->joint_upper_limit()[j];
        if (r_param[static_cast<std::size_t>(j)] < lo || r_param[static_cast<std::size_t>(j)] > hi)
          reject(p, "initial_joint_positions",
                 "joint '" + joint_names_[static_cast<std::size_t>(j)] + "' at " +
                     osprey::format_significant(r_param[static_cast<std::size_t>(j)]) + " is outside its limits [" +
                     osprey::format_significant(lo) + ", " + osprey::format_significant(hi) + "]");
        r[j] = r_param[static_cast<std::size_t>(j)];
      }
    }

    Eigen::VectorXd speeds = Eigen::Map<const Eigen::VectorXd>(rotor_min_.data(), nr);
    const std::vector<double> w = p.get_doubles("initial_rotor_speeds");
    const bool hover = p.get_bool("start_in_hover");
    if (hover && !w.empty())
      reject(p, "initial_rotor_speeds", "set either initial_rotor_speeds or start_in_hover, not both");
    if (!w.empty()) {
      if (w.size() != 1 && static_cast<int>(w.size()) != nr)
        reject(p, "initial_rotor_speeds",
               "expected 1 value (for every rotor) or " + std::to_string(nr) +
                   " (one per rotor: " + join_names(rotor_names_) + "), got " + std::to_string(w.size()));
      for (int k = 0; k < nr; ++k) {
        const double v = w.size() == 1 ? w[0] : w[static_cast<std::size_t>(k)];
        const std::size_t ku = static_cast<std::size_t>(k);
        if (v < rotor_min_[ku] || v > rotor_max_[ku])
          reject(p, "initial_rotor_speeds",
                 "rotor '" + rotor_names_[ku] + "' at " + osprey::format_significant(v) +
                     " rad/s is outside its speed range [" + osprey::format_significant(rotor_min_[ku]) + ", " +
                     osprey::format_significant(rotor_max_[ku]) + "]");
        speeds[k] = v;
      }
    }
    plant_->set_state(base, r, speeds);
    try {
      hover_ = plant_->hover();
    } catch (const sim::PlantError& e) {
      if (hover) reject(p, "start_in_hover", e.what());
    }
    if (hover && hover_) plant_->set_state(base, r, hover_->rotor_speeds);
    start_in_hover_ = hover;
  }

  /// Writes the generated MJCF into the run's output folder (for MuJoCo's viewer and for
  /// MuJoCo's error messages); returns the file, or empty when the run writes no outputs.
  std::string write_mjcf(const std::string& xml) {
    const std::string& dir = context().output_dir();
    if (dir.empty()) return {};
    const std::filesystem::path file = std::filesystem::path(dir) / (context().name() + ".mjcf.xml");
    std::ofstream out(file);
    out << xml;
    if (!out) {
      log().warn("could not write the generated MJCF to " + file.string());
      return {};
    }
    return file.string();
  }

  // ---- commands -------------------------------------------------------------------------------

  void read_commands() {
    const int n = plant_->num_joints();
    if (rotor_command_.received() != rotor_seen_) {
      rotor_seen_ = rotor_command_.received();
      if (const auto c = rotor_command_.latest())
        sim::apply_rotor_command(*c, rotor_min_, rotor_max_, rotor_names_, inputs_);
    }
    if (joint_command_.received() != joint_seen_) {
      joint_seen_ = joint_command_.received();
      if (const auto c = joint_command_.latest()) sim::apply_joint_command(*c, joint_names_, n, inputs_);
    }
    if (gripper_command_.received() != gripper_seen_) {
      gripper_seen_ = gripper_command_.received();
      if (const auto c = gripper_command_.latest()) inputs_.gripper_close = c->close;
    }
  }

  // ---- physics and sensors --------------------------------------------------------------------

  /// Steps the physics until its clock reaches `t_end`, sampling the sensors that fall due.
  void advance_to(Time t_end) {
    const int nr = plant_->num_rotors();
    while (sim_ns_ < t_end) {
      const Time t = sim_ns_;
      if (sensors_.mocap_due(t)) sensors_.sample_mocap(*plant_, t);
      const bool imu_due = sensors_.imu_due(t);
      inputs_.base_force = wind_->next();
      for (int k = 0; k < nr; ++k) inputs_.rotor_gain[k] = 1.0 + (*rotor_rng_)(rotor_noise_std_);
      const bool ok = plant_->step(inputs_);
      sim_ns_ += dt_ns_;
      ++physics_steps_;
      if (!ok) {
        fail(plant_->error());
        return;
      }
      if (imu_due) sensors_.sample_imu(*plant_, t, gravity_magnitude());
    }
  }

  double gravity_magnitude() const { return -model_->gravity().z(); }

  void publish_node_rate_outputs() {
    const Time t = sim_ns_;
    truth_state_.publish(std::make_shared<const osprey::msg::MultibodyState>(sim::truth_state(*plant_, t)));
    auto joints = std::make_shared<osprey::msg::JointState>(sim::joint_state(*plant_, t));
    sensors_.add_joint_noise(*joints);
    joint_state_.publish(std::shared_ptr<const osprey::msg::JointState>(std::move(joints)));
    gripper_state_.publish(sim::gripper_state(*plant_, t));
    if (plant_->has_object()) object_pose_.publish(sim::object_pose(*plant_, t));
    rotor_state_.publish(sim::rotor_state(*plant_, t));
  }

  void fail(const std::string& message) {
    failed_ = true;
    log().error(message);
    context().report("error", osprey::Value::from_string(message));
    context().request_stop(false, context().name() + ": " + message);
  }

  osprey::InputPort<osprey::msg::RotorCommand> rotor_command_{
      *this, "rotor_command",
      "rotor speeds squared, model order; held until the next command (before the first: the initial speeds)"};
  osprey::InputPort<osprey::msg::JointCommand> joint_command_{
      *this, "joint_command",
      "servo references (position mode) or torques (torque mode); before the first: hold the initial joint positions"};
  osprey::InputPort<osprey::msg::GripperCommand> gripper_command_{*this, "gripper_command",
                                                                  "close / open; before the first: open"};
  osprey::OutputPort<osprey::msg::Pose> mocap_pose_{
      *this, "mocap_pose", "base link pose from motion capture: mocap_rate, noise, latency; stamp = sample time"};
  osprey::OutputPort<osprey::msg::Imu> imu_{
      *this, "imu", "gyro and accelerometer in the base link frame, with noise and bias; stamp = sample time"};
  osprey::OutputPort<osprey::msg::JointState> joint_state_{
      *this, "joint_state", "joint positions, velocities (with encoder noise) and applied torques, at the node rate"};
  osprey::OutputPort<osprey::msg::GripperState> gripper_state_{
      *this, "gripper_state", "opening, closed, held (weld active and object at the tip), at the node rate"};
  osprey::OutputPort<osprey::msg::Pose> object_pose_{
      *this, "object_pose", "ground-truth pose of the object's body frame (its centre), at the node rate"};
  osprey::OutputPort<osprey::msg::MultibodyState> truth_state_{
      *this, "truth_state",
      "ground-truth flat state x = (p, quat wxyz, r, omega, nu, r_dot) of the base link, at the node rate"};
  osprey::OutputPort<osprey::msg::RotorState> rotor_state_{*this, "rotor_state",
                                                           "actual rotor speeds [rad/s], at the node rate"};

  std::optional<mb::Model> model_;  // validates the description; limits, neutral joints, gravity
  std::unique_ptr<sim::Plant> plant_;
  std::vector<std::string> joint_names_, rotor_names_;
  std::vector<double> rotor_min_, rotor_max_;
  std::optional<sim::HoverSolution> hover_;
  bool start_in_hover_ = false;
  Eigen::Vector3d object_place_ = Eigen::Vector3d::Zero();

  Time dt_ns_ = 1'000'000, period_ = 2'000'000, sim_ns_ = 0;
  std::int64_t physics_steps_ = 0;
  bool failed_ = false;
  sim::PlantInputs inputs_;
  std::uint64_t rotor_seen_ = 0, joint_seen_ = 0, gripper_seen_ = 0;

  std::optional<sim::WindProcess> wind_;
  std::optional<sim::GaussianStream> rotor_rng_;
  double rotor_noise_std_ = 0;
  sim::Sensors sensors_;
};

}  // namespace

OSPREY_PLUGIN(SimMujoco)
