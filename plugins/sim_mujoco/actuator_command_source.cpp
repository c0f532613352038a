// actuator_command_source: constant actuator commands for a vehicle driver (simulated or real
// bench): rotor speeds squared (explicit, or the model's hover controls), joint references or
// torques, and a gripper command. Drives sim_mujoco open loop in tests and demo graphs.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "osprey/component.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/plugin.hpp"

namespace {

namespace mb = osprey::multibody;
using osprey::InputError;

[[noreturn]] void reject(const osprey::Params& p, const std::string& name, const std::string& what) {
  throw InputError(p.where(name), "parameter '" + name + "': " + what);
}

class ActuatorCommandSource final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "actuator_command_source";
    d.version = "1.0.0";
    d.description = "Publishes constant rotor, joint and gripper commands; 'hover' takes the model's hover controls";
    d.default_rate_hz = 100.0;
    d.params = {
        ParamSpec::path("model").describe("model YAML (sizes, and the hover controls of the 'hover' modes)"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("gravity of the hover computation [m/s^2]"),
        ParamSpec::string("rotors", "hover")
            .one_of({"hover", "explicit"})
            .describe("hover: the model's minimum-norm hover rotor inputs at joint_positions; explicit: "
                      "rotor_speeds_squared"),
        ParamSpec::reals("rotor_speeds_squared", std::vector<double>{})
            .at_least(0)
            .describe("explicit rotor inputs [(rad/s)^2]: one for every rotor or one per rotor"),
        ParamSpec::real("thrust_scale", 1.0).range(0, 10).describe("multiplies the rotor speeds squared (the thrust)"),
        ParamSpec::string("joint_mode", "position")
            .one_of({"position", "torque"})
            .describe(
                "position: servo references joint_positions with joint_torques as feedforward; torque: joint_torques"),
        ParamSpec::reals("joint_positions", std::vector<double>{})
            .describe("[rad], one per joint; empty: the model's neutral joints"),
        ParamSpec::reals("joint_torques", std::vector<double>{})
            .describe("[N m], one per joint; empty: the model's holding torques at joint_positions"),
        ParamSpec::boolean("gripper_close", false).describe("the gripper command"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    std::optional<mb::Model> model;
    model.emplace(mb::model_from_param(p, Eigen::Vector3d(0, 0, -p.get_double("gravity"))));
    const int n = model->num_joints();
    const int nr = model->num_rotors();
    Eigen::VectorXd r = model->neutral_state().r;
    if (const auto v = p.get_doubles("joint_positions"); !v.empty()) {
      if (static_cast<int>(v.size()) != n)
        reject(p, "joint_positions",
               "expected " + std::to_string(n) + " values (one per joint), got " + std::to_string(v.size()));
      r = Eigen::Map<const Eigen::VectorXd>(v.data(), n);
    }
    const bool hover_rotors = p.get_string("rotors") == "hover";
    const bool holding_torques = p.get_doubles("joint_torques").empty();
    Eigen::VectorXd hover = Eigen::VectorXd::Zero(nr + n);
    if (hover_rotors || holding_torques) {
      try {
        mb::Data data = model->create_data();
        hover = model->hover_controls(data, r);
      } catch (const mb::ModelError& e) {
        reject(p, hover_rotors ? "rotors" : "joint_torques",
               std::string("the model has no hover controls at these joints: ") + e.what());
      }
    }

    rotors_.stamp = 0;
    if (hover_rotors) {
      rotors_.speeds_squared = hover.head(nr);
    } else {
      const auto v = p.get_doubles("rotor_speeds_squared");
      if (v.size() == 1)
        rotors_.speeds_squared = Eigen::VectorXd::Constant(nr, v[0]);
      else if (static_cast<int>(v.size()) == nr)
        rotors_.speeds_squared = Eigen::Map<const Eigen::VectorXd>(v.data(), nr);
      else
        reject(p, "rotor_speeds_squared",
               "rotors: explicit needs 1 value or " + std::to_string(nr) + " (one per rotor), got " +
                   std::to_string(v.size()));
    }
    rotors_.speeds_squared *= p.get_double("thrust_scale");

    Eigen::VectorXd torque = hover.tail(n);
    if (const auto v = p.get_doubles("joint_torques"); !v.empty()) {
      if (static_cast<int>(v.size()) != n)
        reject(p, "joint_torques",
               "expected " + std::to_string(n) + " values (one per joint), got " + std::to_string(v.size()));
      torque = Eigen::Map<const Eigen::VectorXd>(v.data(), n);
    }
    joints_.mode = p.get_string("joint_mode") == "torque" ? osprey::msg::JointControlMode::kTorque
                                                          : osprey::msg::JointControlMode::kPosition;
    joints_.position = r;
    joints_.velocity = Eigen::VectorXd::Zero(n);
    joints_.torque = torque;
    gripper_.close = p.get_bool("gripper_close");
  }

  void DoStep(osprey::Time t) override {
    osprey::msg::RotorCommand rotors = rotors_;
    rotors.stamp = t;
    rotor_command_.publish(std::move(rotors));
    osprey::msg::JointCommand joints = joints_;
    joints.stamp = t;
    joint_command_.publish(std::move(joints));
    osprey::msg::GripperCommand gripper = gripper_;
    gripper.stamp = t;
    gripper_command_.publish(gripper);
  }

 private:
  osprey::OutputPort<osprey::msg::RotorCommand> rotor_command_{*this, "rotor_command", "rotor speeds squared"};
  osprey::OutputPort<osprey::msg::JointCommand> joint_command_{*this, "joint_command", "joint command"};
  osprey::OutputPort<osprey::msg::GripperCommand> gripper_command_{*this, "gripper_command", "gripper command"};
  osprey::msg::RotorCommand rotors_;
  osprey::msg::JointCommand joints_;
  osprey::msg::GripperCommand gripper_;
};

}  // namespace

OSPREY_PLUGIN(ActuatorCommandSource)
