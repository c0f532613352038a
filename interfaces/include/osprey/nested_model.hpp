// The dynamics model a component computes with (the gripper tip's kinematics, hover controls),
// loaded the one way every plugin takes its model (docs/plugins.md, "The model parameter"):
//
//   model: ../models/quadrotor_arm.yaml     # the model YAML (URDF + rotors), in every plugin
//   dynamics_model: quadrotor_arm           # a component that computes with a DynamicsModel: which
//                                           # plugin serves that file (default quadrotor_arm)
//
// The plugin is created as {plugin: <dynamics_model>, params: {model: <model>}}, so one file
// describes the vehicle to the simulator, the estimator, the controllers and the mission alike.
#pragma once

#include <Eigen/Core>
#include <exception>
#include <memory>
#include <string>

#include "osprey/context.hpp"
#include "osprey/descriptor.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/params.hpp"
#include "osprey/plugin_ptr.hpp"
#include "osprey/value.hpp"

namespace osprey {

struct NestedModel {
  std::unique_ptr<Context> context;  ///< declared before the model, so it outlives the model
  PluginPtr<DynamicsModel> model;
  std::unique_ptr<DynamicsData> data;
  int frame = -1;  ///< the frame named by create's frame_key (-1 without one)

  /// The schema entries of the convention: `model` (the model YAML) and `dynamics_model`.
  static ParamSpec model_param(std::string doc) { return ParamSpec::path("model").describe(std::move(doc)); }
  static ParamSpec dynamics_model_param() {
    return ParamSpec::string("dynamics_model", "quadrotor_arm")
        .describe("the dynamics_model plugin that serves the model file (its own parameter 'model' is set to it)");
  }

  /// The dynamics model of params `model` and `dynamics_model`, its workspace and, when frame_key is
  /// not empty, the index of the frame that params[frame_key] names. Every error is an InputError at
  /// the parameter's file:line: a model the plugin refuses at `model`, an unknown frame at frame_key.
  static NestedModel create(Context& owner, const Params& p, const std::string& frame_key = {}) {
    NestedModel m;
    const Value& file = p.at("model");
    const std::string& plugin = p.get_string("dynamics_model");
    Value params = Value::make_map();
    params.set_where(file.where());
    params.set("model", file);
    Value spec = Value::make_map();
    spec.set_where(file.where());
    spec.set("plugin", Value::from_string(plugin));
    spec.set("params", std::move(params));
    m.context = owner.child("model");
    try {
      m.model = owner.plugins().create<DynamicsModel>(spec, *m.context);
      m.data = m.model->create_data();
    } catch (const std::exception& e) {
      throw located(file.where(), plugin, e.what());
    }
    if (frame_key.empty()) return m;
    m.frame = m.model->frame_index(p.get_string(frame_key));
    if (m.frame < 0) throw InputError(p.where(frame_key), "the model has no frame '" + p.get_string(frame_key) + "'");
    return m;
  }

 private:
  /// An error of the model as an InputError at `where` (the model parameter); a message that
  /// already starts with that location (the plugin located it itself) stays as it is.
  static InputError located(const SourceLocation& where, const std::string& plugin, const std::string& what) {
    const std::string at = where.str() + ": ";
    if (what.compare(0, at.size(), at) == 0) return InputError(what);
    return InputError(where, "parameter 'model' (dynamics model '" + plugin + "'): " + what);
  }
};

}  // namespace osprey
