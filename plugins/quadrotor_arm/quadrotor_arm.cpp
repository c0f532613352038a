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

/// The workspace of a QuadrotorArm: the Do* hooks downcast their DynamicsData to it, which is safe
/// because the base's public methods only pass a workspace made by this model's create_data().
class QuadrotorArmData final : public osprey::DynamicsData {
 public:
  explicit QuadrotorArmData(const mb::Model& m)
      : data(m.create_data()),
        x(m.neutral_state()),
        x_next(m.neutral_state()),
        fk_q(Eigen::VectorXd::Zero(7 + m.num_joints())) {}
  mb::Data data;
  mb::State x, x_next;  // unpacked state buffers
  /// The configuration (p, quaternion, r) = x[0 .. 7 + n) whose forward kinematics `data` holds:
  /// cost terms ask for several frames (and their Jacobians) at the same state, one after the
  /// other. Only forward_kinematics writes the body poses (step and linearize do not).
  Eigen::VectorXd fk_q;
  bool fk_valid = false;
};

class QuadrotorArm final : public osprey::DynamicsModel {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "quadrotor_arm";
    d.version = "1.0.0";
    d.description =
        "Floating-base multirotor with an arm from URDF + rotor YAML; Cayley-map discrete dynamics, exact Jacobians";
    d.params = {
        ParamSpec::path("model").describe("model YAML (URDF, base and tip links, rotors, joint torque limits)"),
        ParamSpec::string("linearization", "exact")
            .one_of({"exact", "finite_difference"})
            .describe("exact (analytic + forward-mode AD) or the paper's central finite differences"),
        ParamSpec::real("fd_epsilon", 1e-6).range(1e-10, 1e-2).describe("finite-difference step"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("gravity magnitude along -z [m/s^2]"),
        ParamSpec::real("payload_mass", 0.0)
            .range(0, 100)
            .describe("a held object: point mass at the tip frame [kg] (the NMPC sets it while the gripper holds one)"),
    };
    return d;
  }

  const mb::Model& model() const { return *model_; }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    try {
      mb::RobotDescription description = mb::load_model(p.get_string("model"));
      mb::add_point_mass(description, description.tip_frame, p.get_double("payload_mass"));
      model_.emplace(std::move(description), Eigen::Vector3d(0, 0, -p.get_double("gravity")));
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
  std::unique_ptr<osprey::DynamicsData> DoCreateData() const override {
    return std::make_unique<QuadrotorArmData>(*model_);
  }
  void DoNeutral(VectorRef x) const override { mb::flat_from_state(model_->neutral_state(), x); }
  // integrate / difference / difference_jacobian work on the flat vector with fixed-size types:
  // they run inside solver line searches and costs, where nothing may allocate.
  static osprey::geometry::Pose pose_of(ConstVectorRef x) {
    osprey::geometry::Pose g;
    g.p = x.head<3>();
    g.R = osprey::geometry::rotation_from_wxyz(x[3], x[4], x[5], x[6]);
    return g;
  }
  static void set_pose(const osprey::geometry::Pose& g, VectorRef x) {
    x.head<3>() = g.p;
    x.segment<4>(3) = osprey::geometry::wxyz_from_rotation(g.R);
  }
  void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const override {
    // Paper (14): (g cay(dg), r + dr, v + dv).
    const int n = model_->num_joints();
    const osprey::geometry::Pose g = osprey::geometry::retract(pose_of(x), dx.head<6>());
    out.segment(7, n) = x.segment(7, n) + dx.segment(6, n);
    out.tail(6 + n) = x.tail(6 + n) + dx.tail(6 + n);
    set_pose(g, out);
  }
  void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const override {
    // Paper (13): (cay^-1(g0^-1 g1), r1 - r0, v1 - v0).
    const int n = model_->num_joints();
    out.head<6>() = osprey::geometry::lift(pose_of(x1), pose_of(x0));
    out.segment(6, n) = x1.segment(7, n) - x0.segment(7, n);
    out.tail(6 + n) = x1.tail(6 + n) - x0.tail(6 + n);
  }
  void DoDifferenceJacobian(ConstVectorRef x0, ConstVectorRef x1, Eigen::Ref<Eigen::MatrixXd> J,
                            osprey::DynamicsData&) const override {
    // d/d dg of cay^-1(g0^-1 g1 cay(dg)) at 0 is dcay^-1(-Delta), Delta = g1 - g0 (paper (17)).
    J.setIdentity();
    const osprey::geometry::Vector6 delta = osprey::geometry::lift(pose_of(x1), pose_of(x0));
    J.topLeftCorner<6, 6>() = osprey::geometry::dcay_inv(-delta);
  }
  void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef x_next,
              osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    mb::state_from_flat(x, d.x);
    model_->step(d.data, d.x, u, dt, d.x_next);
    mb::flat_from_state(d.x_next, x_next);
  }
  void DoLinearize(ConstVectorRef x, ConstVectorRef u, double dt, MatrixRef A, MatrixRef B,
                   osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    mb::state_from_flat(x, d.x);
    if (exact_)
      model_->linearize(d.data, d.x, u, dt, A, B);
    else
      model_->linearize_finite_differences(d.data, d.x, u, dt, A, B, eps_);
  }
  /// Forward kinematics at x into d.data, unless d.data already holds them for x's configuration
  /// (bit-for-bit the same numbers: forward kinematics depends on nothing else).
  void kinematics(ConstVectorRef x, QuadrotorArmData& d) const {
    const Eigen::Index nq = d.fk_q.size();
    if (d.fk_valid && x.head(nq) == d.fk_q) return;
    d.fk_valid = false;
    mb::state_from_flat(x, d.x);
    model_->forward_kinematics(d.data, d.x.g, d.x.r);
    d.fk_q = x.head(nq);
    d.fk_valid = true;
  }
  void DoFramePose(ConstVectorRef x, int frame, Eigen::Ref<Eigen::Vector3d> position,
                   Eigen::Ref<Eigen::Matrix3d> rotation, osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    kinematics(x, d);
    const osprey::geometry::Pose pose = model_->frame_pose(d.data, frame);
    position = pose.p;
    rotation = pose.R;
  }
  void DoFramePositionJacobian(ConstVectorRef x, int frame, Eigen::Ref<Eigen::MatrixXd> J,
                               osprey::DynamicsData& data) const override {
    // Analytic positional Jacobian of a frame in trivialized coordinates (delta p_f = J dx).
    // p_f = p + R p_f^b(r), with p_f^b the frame's position in the base link frame. The retraction
    // x (+) dx = (g cay(dg), r + dr, v + dv) with cay(dg) = I + hat6(dg) + O(|dg|^2) gives, to first
    // order, R' = R (I + [d_omega]x) and p' = p + R d_nu, so
    //   delta p_f = R d_nu + R [d_omega]x p_f^b + sum_j (d p_f / d r_j) dr_j
    //             = R d_nu - R [p_f^b]x d_omega + ...
    // Joint j moves body i = j + 1 (its joint frame is the child link frame, axis a_i in it): for
    // every body i on the chain from the frame's body to the base, with world pose g_i,
    //   revolute:  d p_f / d r_j = (R_i a_i) x (p_f - p_i);   prismatic: d p_f / d r_j = R_i a_i;
    // joints off the chain do not move the frame, and neither do the velocities.
    auto& d = static_cast<QuadrotorArmData&>(data);
    kinematics(x, d);
    const mb::RobotDescription& desc = model_->description();
    const mb::FrameDescription& f = desc.frames[static_cast<std::size_t>(frame)];
    const osprey::geometry::Pose pf = model_->frame_pose(d.data, frame);
    const osprey::geometry::Pose& g = d.data.body_pose(0);  // the base: g itself
    const Eigen::Matrix3d& R = g.R;
    const Eigen::Vector3d pb = R.transpose() * (pf.p - g.p);
    J.setZero();
    J.block<3, 3>(0, 0) = -R * osprey::geometry::hat(pb);
    J.block<3, 3>(0, 3) = R;
    for (int b = f.body; b > 0; b = desc.bodies[static_cast<std::size_t>(b)].parent) {
      const mb::BodyDescription& body = desc.bodies[static_cast<std::size_t>(b)];
      const osprey::geometry::Pose& gi = d.data.body_pose(b);
      const Eigen::Vector3d a = gi.R * body.joint_axis;
      J.col(6 + b - 1) = body.joint_type == mb::JointType::kRevolute ? Eigen::Vector3d(a.cross(pf.p - gi.p)) : a;
    }
  }
  Eigen::Vector3d DoCenterOfMass(ConstVectorRef x, osprey::DynamicsData& data) const override {
    auto& d = static_cast<QuadrotorArmData&>(data);
    d.fk_valid = false;  // center_of_mass runs forward kinematics itself
    mb::state_from_flat(x, d.x);
    Eigen::Vector3d c = model_->center_of_mass(d.data, d.x.g, d.x.r);
    d.fk_q = x.head(d.fk_q.size());
    d.fk_valid = true;
    return c;
  }

 private:
  std::optional<mb::Model> model_;
  bool exact_ = true;
  double eps_ = 1e-6;
};

}  // namespace

OSPREY_PLUGIN(QuadrotorArm)
