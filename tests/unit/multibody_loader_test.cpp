// Loading the shipped models and rejecting bad model files (osprey::multibody::load_model).
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../support/paths.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"

namespace osprey::multibody {
namespace {

using osprey::test::source_dir;
std::filesystem::path shipped(const std::string& file) { return source_dir() / "configs/models" / file; }
std::filesystem::path test_data(const std::string& file) { return source_dir() / "tests/data/models" / file; }
std::filesystem::path invalid_model(const std::string& file) { return source_dir() / "tests/invalid/models" / file; }

/// Runs `load`, expects a ModelError and returns its message.
template <class F>
std::string error_of(F&& load) {
  try {
    load();
  } catch (const ModelError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ModelError";
  return {};
}

TEST(MultibodyLoader, QuadrotorArmMatchesThePaperPrototype) {
  const Model model(load_model(shipped("quadrotor_arm.yaml")));
  EXPECT_EQ(model.description().name, "quadrotor_arm");
  EXPECT_EQ(model.num_bodies(), 3);  // gripper and tip merged into link_2
  EXPECT_EQ(model.num_joints(), 2);
  EXPECT_EQ(model.num_velocities(), 8);
  EXPECT_EQ(model.num_tangent(), 16);
  EXPECT_EQ(model.num_rotors(), 4);
  EXPECT_EQ(model.num_controls(), 6);
  EXPECT_NEAR(model.total_mass(), 1.63, 1e-12);
  EXPECT_EQ(model.joint_index("joint_2"), 1);
  EXPECT_EQ(model.frame_id("gripper_tip"), model.tip_frame_id());
  EXPECT_DOUBLE_EQ(model.joint_lower_limit()[0], 1.309);
  EXPECT_DOUBLE_EQ(model.joint_upper_limit()[0], 2.880);
  EXPECT_DOUBLE_EQ(model.control_upper_bound()[4], 2.5);
  EXPECT_DOUBLE_EQ(model.control_lower_bound()[5], -1.5);
  EXPECT_DOUBLE_EQ(model.control_upper_bound()[0], 1070.0 * 1070.0);
  const auto& base = model.description().bodies[0];
  EXPECT_DOUBLE_EQ(base.inertia.mass, 1.4);
  EXPECT_DOUBLE_EQ(base.inertia.rotational(2, 2), 0.04517);
  const auto& link2 = model.description().bodies[2];
  EXPECT_NEAR(link2.inertia.mass, 0.13, 1e-15);  // link_2 + gripper
  EXPECT_NEAR(link2.inertia.com.z(), (0.1 * 0.11 + 0.03 * 0.24) / 0.13, 1e-12);
  EXPECT_TRUE(link2.joint_origin.p.isApprox(Eigen::Vector3d(0.025, 0, 0.175)));
  EXPECT_TRUE(link2.joint_axis.isApprox(Eigen::Vector3d::UnitY()));

  // Tip pose at r = (pi/2, 0): arm straight forward, 0.528 m from the centre (> 2 l = 0.5 m).
  Data data = model.create_data();
  Eigen::Vector2d r(M_PI / 2, 0.0);
  model.forward_kinematics(data, geometry::Pose::Identity(), r);
  const geometry::Pose tip = model.frame_pose(data, model.tip_frame_id());
  EXPECT_TRUE(tip.p.isApprox(Eigen::Vector3d(0.0732 + 0.175 + 0.28, 0, -0.1 - 0.025), 1e-12)) << tip.p.transpose();
}

TEST(MultibodyLoader, OtherShippedModels) {
  const Model quad(load_model(shipped("quadrotor.yaml")));
  EXPECT_EQ(quad.num_joints(), 0);
  EXPECT_EQ(quad.num_rotors(), 4);
  EXPECT_EQ(quad.num_tangent(), 12);
  const Model hexa(load_model(shipped("hexarotor_arm.yaml")));
  EXPECT_EQ(hexa.num_joints(), 3);
  EXPECT_EQ(hexa.num_rotors(), 6);
  EXPECT_EQ(hexa.num_controls(), 9);
  EXPECT_NEAR(hexa.total_mass(), 2.6, 1e-12);
  const Model branching(load_model(test_data("branching.yaml")));
  EXPECT_EQ(branching.num_joints(), 3);
  EXPECT_EQ(branching.description().bodies[3].joint_type, JointType::kPrismatic);
  EXPECT_EQ(branching.description().bodies[2].parent, 1);  // through the fixed bracket
  EXPECT_EQ(branching.description().bodies[3].parent, 0);
}

TEST(MultibodyLoader, MissingFiles) {
  std::string m = error_of([] { load_model(test_data("does_not_exist.yaml")); });
  EXPECT_NE(m.find("model file '" + test_data("does_not_exist.yaml").string() + "' does not exist"), std::string::npos)
      << m;
  m = error_of([] { load_model(invalid_model("missing_urdf.yaml")); });
  EXPECT_NE(m.find("missing_urdf.yaml:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("no_such_robot.urdf: cannot open URDF file"), std::string::npos) << m;
  m = error_of([] { load_urdf(test_data("nope.urdf"), "base_link"); });
  EXPECT_NE(m.find("nope.urdf: cannot open URDF file"), std::string::npos) << m;
}

TEST(MultibodyLoader, MalformedFiles) {
  std::string m = error_of([] { load_urdf(test_data("malformed.urdf"), "base_link"); });
  EXPECT_NE(m.find("malformed.urdf: malformed URDF"), std::string::npos) << m;
  m = error_of([] { load_model(invalid_model("malformed.yaml")); });
  EXPECT_NE(m.find("malformed.yaml:"), std::string::npos) << m;
  EXPECT_NE(m.find("YAML syntax error"), std::string::npos) << m;
}

TEST(MultibodyLoader, NonPositiveDefiniteInertia) {
  const std::string m = error_of([] { load_urdf(test_data("non_pd_inertia.urdf"), "base_link"); });
  EXPECT_NE(m.find("non_pd_inertia.urdf:15: link 'bad_link'"), std::string::npos) << m;
  EXPECT_NE(m.find("positive definite"), std::string::npos) << m;
}

TEST(MultibodyLoader, UnsupportedJointTypes) {
  std::string m = error_of([] { load_urdf(test_data("floating_joint.urdf"), "base_link"); });
  EXPECT_NE(m.find("floating_joint.urdf: joint 'loose'"), std::string::npos) << m;
  EXPECT_NE(m.find("unsupported type 'floating'"), std::string::npos) << m;
  EXPECT_NE(m.find("expected revolute, continuous, prismatic or fixed"), std::string::npos) << m;
  m = error_of([] { load_urdf(test_data("planar_joint.urdf"), "base_link"); });
  EXPECT_NE(m.find("unsupported type 'planar'"), std::string::npos) << m;
}

TEST(MultibodyLoader, WrongNamesSuggestTheNearestOne) {
  std::string m = error_of([] { load_model(invalid_model("bad_tip.yaml")); });
  EXPECT_NE(m.find("bad_tip.yaml:4:11: tip link 'gripper_tpi' is not a link"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'gripper_tip'?"), std::string::npos) << m;
  m = error_of([] { load_model(invalid_model("bad_key.yaml")); });
  EXPECT_NE(m.find("bad_key.yaml:5:1: unknown key 'rotor_default'"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'rotor_defaults'?"), std::string::npos) << m;
  m = error_of([] { load_model(invalid_model("bad_joint_limit.yaml")); });
  EXPECT_NE(m.find("'joint_3' is not an actuated joint"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'joint_"), std::string::npos) << m;
  m = error_of([] { load_urdf(shipped("quadrotor_arm.urdf"), "base_lnk"); });
  EXPECT_NE(m.find("did you mean 'base_link'?"), std::string::npos) << m;
  m = error_of([] { load_urdf(shipped("quadrotor_arm.urdf"), "link_1"); });
  EXPECT_NE(m.find("must be the root"), std::string::npos) << m;
  const Model model(load_model(shipped("quadrotor_arm.yaml")));
  m = error_of([&] { model.frame_id("link2"); });
  EXPECT_NE(m.find("did you mean 'link_2'?"), std::string::npos) << m;
}

TEST(MultibodyLoader, ModelRejectsInconsistentDescriptions) {
  RobotDescription d = load_model(shipped("quadrotor_arm.yaml"));
  d.tip_frame = "grippr_tip";
  std::string m = error_of([&] { Model{d}; });
  EXPECT_NE(m.find("did you mean 'gripper_tip'?"), std::string::npos) << m;
  d = load_model(shipped("quadrotor_arm.yaml"));
  d.bodies[1].inertia.rotational(0, 0) = -1.0;
  m = error_of([&] { Model{d}; });
  EXPECT_NE(m.find("body 'link_1'"), std::string::npos) << m;
  d = load_model(shipped("quadrotor_arm.yaml"));
  d.rotors[0].spin = 0;
  m = error_of([&] { Model{d}; });
  EXPECT_NE(m.find("spin must be +1 or -1"), std::string::npos) << m;
  d = load_model(shipped("quadrotor_arm.yaml"));
  d.bodies[2].inertia = InertiaDescription{};  // link_2 and gripper massless: joint 2 moves nothing
  m = error_of([&] { Model{d}; });
  EXPECT_NE(m.find("joint 'joint_2' moves no mass"), std::string::npos) << m;
}

TEST(MultibodyLoader, UrdfSizeAndDepthAreBounded) {
  // A chain deeper than the limit: refused at the link, before the walk could exhaust the stack.
  std::string m = error_of([] { load_urdf(test_data("long_chain.urdf"), "base_link"); });
  EXPECT_NE(m.find("long_chain.urdf:"), std::string::npos) << m;
  EXPECT_NE(m.find("link 'l256': lies more than 256 joints below the root link"), std::string::npos) << m;
  // More links than the limit, however shallow.
  osprey::test::TempDir dir;
  std::string urdf = "<robot name='wide'><link name='base_link'/>";
  for (std::size_t i = 0; i < limits::kMaxUrdfLinks; ++i) {
    const std::string n = std::to_string(i);
    urdf += "<link name='l" + n + "'/><joint name='j" + n + "' type='fixed'><parent link='base_link'/><child link='l" +
            n + "'/></joint>";
  }
  const auto file = dir.write("wide.urdf", urdf + "</robot>");
  m = error_of([&] { load_urdf(file, "base_link"); });
  EXPECT_NE(m.find("wide.urdf: the URDF has 1025 links, more than the limit of 1024"), std::string::npos) << m;
}

TEST(MultibodyLoader, EveryUrdfNumberIsFiniteAndNamedByItsLine) {
  std::string m = error_of([] { load_urdf(test_data("nan_mass.urdf"), "base_link"); });
  EXPECT_NE(m.find("nan_mass.urdf:12: link 'tip': <mass value> must be finite numbers, got 'nan'"), std::string::npos)
      << m;
  m = error_of([] { load_urdf(test_data("inf_origin.urdf"), "base_link"); });
  EXPECT_NE(m.find("joint 'tip_joint': <origin xyz> must be finite numbers, got '0 inf 0'"), std::string::npos) << m;
}

TEST(MultibodyLoader, ModelWhoseRotorsCannotHoverIsRefused) {
  RobotDescription d = load_model(shipped("quadrotor_arm.yaml"));
  for (RotorDescription& r : d.rotors) r.max_speed = 100.0;  // 4 * 1.4e-5 * 100^2 = 0.56 N < 16 N
  const std::string m = error_of([&] { Model{d}; });
  EXPECT_NE(m.find("the rotors cannot hover the robot"), std::string::npos) << m;
  EXPECT_NE(m.find("is 0.56 N, below its weight 15.9903 N (1.63 kg at 9.81 m/s^2)"), std::string::npos) << m;
  EXPECT_NO_THROW(Model(d, Eigen::Vector3d(0, 0, -0.3)));  // on a small moon it hovers
}

TEST(MultibodyLoader, NearestName) {
  EXPECT_EQ(nearest_name("gripper_tpi", {"base_link", "gripper_tip", "gripper"}), "gripper_tip");
  EXPECT_EQ(nearest_name("x", {}), "");
}

}  // namespace
}  // namespace osprey::multibody
