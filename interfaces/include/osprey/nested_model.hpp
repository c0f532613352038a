// A dynamics-model plugin that a component owns through a nested parameter, for the kinematics of
// one of its frames (the gripper tip) and anything else the model computes (hover controls).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "osprey/context.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/params.hpp"
#include "osprey/plugin_ptr.hpp"
#include "osprey/value.hpp"

namespace osprey {

struct NestedModel {
  std::unique_ptr<Context> context;  ///< declared before the model, so it outlives the model
  PluginPtr<DynamicsModel> model;
  std::unique_ptr<DynamicsData> data;
  int frame = -1;

  /// The model from params[model_key] (a {plugin, params} spec), its workspace, and the index of
  /// the frame named by params[frame_key]; an unknown frame is an InputError naming that parameter.
  static NestedModel create(Context& owner, const Params& p, const std::string& model_key,
                            const std::string& frame_key) {
    NestedModel m;
    m.context = owner.child(model_key);
    m.model = owner.plugins().create<DynamicsModel>(p.at(model_key), *m.context);
    m.data = m.model->create_data();
    m.frame = m.model->frame_index(p.get_string(frame_key));
    if (m.frame < 0) throw InputError(p.where(frame_key), "the model has no frame '" + p.get_string(frame_key) + "'");
    return m;
  }
};

}  // namespace osprey
