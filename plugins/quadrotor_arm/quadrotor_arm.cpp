// quadrotor_arm: the paper's multibody dynamics (§II, (4)-(7), (15)) as a DynamicsModel plugin.
// Serves any multirotor + arm by configuration alone: the model YAML names the URDF, base and tip
// links, rotors and joint torque limits.
#include <optional>

#include "osprey/families/dynamics_model.hpp"
#include "osprey/multibody/flat_state.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/plugin.hpp"

namespace {

namespace mb = osprey::multibody;

class QuadrotorArmData final : public osprey::DynamicsData {
 public:
  QuadrotorArmData(const mb::Model& m) : data(m.create_data()), x(m.neutral_state()), x_next(m.neutral_state()) {}
  mb::Data data;
  mb::State x, x_next;  // unpacked state buffers
};

class QuadrotorArm final : public osprey::DynamicsModel {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "quadrotor_arm";
    d.version = "1.0.0";
    d.description = "Floating-base multirotor with an arm from URDF + rotor YAML; Cayley-map discrete dynamics, exact Jacobians";
    d.params = {
        ParamSpec::path("model").describe("model YAML (URDF, base and tip links, rotors, joint torque limits)"),
        ParamSpec::string("linearization", "exact").one_of({"exact", "finite_difference"})
            .describe("exact (analytic + forward-mode AD) or the paper's central finite differences"),
        ParamSpec::real("fd_epsilon", 1e-6).range(1e-10, 1e-2).describe("finite-difference step"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("gravity magnitude along -z [m/s^2]"),
    };
    return d;
  }

  const mb::Model& model() const { return *model_; }

 protected:
  void DoConfigure(const osprey::Params& p, osprey::Context&) override {
    try {
      model_.emplace(mb::load_model(p.get_string("model")), Eigen::Vector3d(0, 0, -p.get_double("gravity")));
    } catch (const mb::ModelError& e) {
      throw osprey::InputError(p.where("model"), e.what());
    }
    exact_ = p.get_string("linearization") == "exact";
    eps_ = p.get_double("fd_epsilon");
    const int n = model_->num_joints();
    set_sizes(mb::flat_state_size(n), model_->num_tangent(), model_->num_velocities(), model_->num_controls(), true);
    set_control_bounds(model_->control_lower_bound(), model_->control_upper_bound());
    std::vector<std::string> frames;
    for (const auto& f : model_->description().frames) frames.push_back(f.name);
    set_frames(std::move(frames));
    set_total_mass(model_->total_mass());
  }
  std::unique_ptr<osprey::DynamicsData> DoCreateData() const override { return std::make_unique<QuadrotorArmData>(*model_); }
  void DoNeutral(VectorRef x) const override { mb::flat_from_state(model_->neutral_state(), x); }
  void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const override {
    // Not a hot path of the solvers' inner loops; a local state keeps the interface simple.
    mb::State s = model_->neutral_state();
    mb::state_from_flat(x, s);
    model_->integrate(s, dx, s);
    mb::flat_from_state(s, out);
  }
  void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const override {
    mb::State a = model_->neutral_state(), b = model_->neutral_state();
    mb::state_from_flat(x0, a);
    mb::state_from_flat(x1, b);
    model_->difference(a, b, out);
  }
  void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef x_next, osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    mb::state_from_flat(x, d.x);
    model_->step(d.data, d.x, u, dt, d.x_next);
    mb::flat_from_state(d.x_next, x_next);
  }
  void DoLinearize(ConstVectorRef x, ConstVectorRef u, double dt, MatrixRef A, MatrixRef B,
                   osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    mb::state_from_flat(x, d.x);
    if (exact_) model_->linearize(d.data, d.x, u, dt, A, B);
    else model_->linearize_finite_differences(d.data, d.x, u, dt, A, B, eps_);
  }
  void DoFramePose(ConstVectorRef x, int frame, Eigen::Ref<Eigen::Vector3d> position,
                   Eigen::Ref<Eigen::Matrix3d> rotation, osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    mb::state_from_flat(x, d.x);
    model_->forward_kinematics(d.data, d.x.g, d.x.r);
    const osprey::geometry::Pose pose = model_->frame_pose(d.data, frame);
    position = pose.p;
    rotation = pose.R;
  }
  Eigen::Vector3d DoCenterOfMass(ConstVectorRef x, osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    mb::state_from_flat(x, d.x);
    return model_->center_of_mass(d.data, d.x.g, d.x.r);
  }

 private:
  std::optional<mb::Model> model_;
  bool exact_ = true;
  double eps_ = 1e-6;
};

}  // namespace

OSPREY_PLUGIN(QuadrotorArm)
