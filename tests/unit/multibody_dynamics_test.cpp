// Mass matrix, bias, forward dynamics and control matrix checked against independent computations:
// paper (4) from forward kinematics, kinetic energy per body, momentum conservation, Newton-Euler
// for a single body, hover, and the paper's B.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "../support/momentum.hpp"
#include "../support/paths.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/testing/central_difference.hpp"

namespace osprey::multibody {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using geometry::Pose;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

using osprey::test::source_dir;

std::vector<std::filesystem::path> all_models() {
  const auto dir = source_dir();
  return {dir / "configs/models/quadrotor_arm.yaml", dir / "configs/models/quadrotor.yaml",
          dir / "configs/models/hexarotor_arm.yaml", dir / "tests/data/models/branching.yaml"};
}

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

State random_state(const Model& model, std::mt19937& rng) {
  State x = model.neutral_state();
  Vector3d w(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
  x.g.R = geometry::so3_exp(2.0 * w);
  x.g.p = Vector3d(uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, 0, 3));
  for (int j = 0; j < model.num_joints(); ++j) {
    const double lo = std::max(model.joint_lower_limit()[j], -3.0);
    const double hi = std::min(model.joint_upper_limit()[j], 3.0);
    x.r[j] = uniform(rng, lo, hi);
  }
  for (int k = 0; k < model.num_velocities(); ++k) x.v[k] = uniform(rng, -2, 2);
  return x;
}

VectorXd random_controls(const Model& model, std::mt19937& rng) {
  VectorXd u(model.num_controls());
  for (int i = 0; i < model.num_controls(); ++i) {
    u[i] = uniform(rng, 0.0, 0.5) * model.control_upper_bound()[i];
    if (i >= model.num_rotors()) u[i] = uniform(rng, -0.5, 0.5) * model.control_upper_bound()[i];
  }
  return u;
}

/// Pose of body i's centre-of-mass frame (link axes) relative to the base link: g_0i(r) of (4).
Pose com_pose_in_base(const Model& model, Data& data, const VectorXd& r, int body) {
  model.forward_kinematics(data, Pose::Identity(), r);
  Pose c = data.body_pose_in_base(body);
  c.p += c.R * model.description().bodies[static_cast<std::size_t>(body)].inertia.com;
  return c;
}

Matrix6 body_inertia(const Model& model, int body) {
  const auto& in = model.description().bodies[static_cast<std::size_t>(body)].inertia;
  Matrix6 I = Matrix6::Zero();
  I.topLeftCorner<3, 3>() = in.rotational;
  I.bottomRightCorner<3, 3>() = in.mass * Eigen::Matrix3d::Identity();
  return I;
}

TEST(MultibodyDynamics, MassMatrixEqualsPaperEquation4) {
  std::mt19937 rng(4);
  for (const auto& file : all_models()) {
    const Model model(load_model(file));
    Data data = model.create_data();
    const int n = model.num_joints(), nv = model.num_velocities();
    for (int trial = 0; trial < 5; ++trial) {
      const State x = random_state(model, rng);
      // (4): M = sum_i [A_i J_i]^T I_i [A_i J_i], A_i = Ad_{g_0i^-1}, J_i = [g_0i^-1 d_rj g_0i]^vee
      // (J_i by central differences of forward kinematics).
      MatrixXd M = MatrixXd::Zero(nv, nv);
      for (int i = 0; i < model.num_bodies(); ++i) {
        const Pose g0i = com_pose_in_base(model, data, x.r, i);
        MatrixXd AJ(6, nv);
        AJ.leftCols<6>() = geometry::Ad(g0i.inverse());
        const MatrixXd dg = osprey::testing::central_difference(  // column j: d g_0i / d r_j, flattened
            x.r, [&](const VectorXd& r) { return com_pose_in_base(model, data, r, i).matrix(); });
        for (int j = 0; j < n; ++j)
          AJ.col(6 + j) = geometry::vee6(g0i.inverse().matrix() * Eigen::Map<const Eigen::Matrix4d>(dg.col(j).data()));
        M += AJ.transpose() * body_inertia(model, i) * AJ;
      }
      model.compute_mass_matrix(data, x.r);
      const MatrixXd& M_crba = data.mass_matrix();
      EXPECT_LE((M_crba - M).cwiseAbs().maxCoeff(), 1e-8 * M.cwiseAbs().maxCoeff()) << file << "\n"
                                                                                    << M_crba << "\n\n"
                                                                                    << M;
      EXPECT_LE((M_crba - M_crba.transpose()).cwiseAbs().maxCoeff(), 0.0);
    }
  }
}

TEST(MultibodyDynamics, KineticEnergyEqualsSumOverBodies) {
  std::mt19937 rng(7);
  for (const auto& file : all_models()) {
    const Model model(load_model(file));
    Data data = model.create_data();
    for (int trial = 0; trial < 5; ++trial) {
      const State x = random_state(model, rng);
      model.compute_mass_matrix(data, x.r);
      const double T_model = 0.5 * x.v.dot(data.mass_matrix() * x.v);
      // Independent: body velocities V_i = (g_i^-1 gdot_i)^vee of each COM frame by central
      // differences of world forward kinematics along (g cay(t V), r + t rdot).
      const double h = 1e-6;
      double T = 0.0;
      for (int i = 0; i < model.num_bodies(); ++i) {
        auto com_world = [&](double t) {
          Vector6 V = t * x.v.head<6>();
          const Pose g = x.g * geometry::cay(V);
          const VectorXd r = x.r + t * x.v.tail(model.num_joints());
          model.forward_kinematics(data, g, r);
          Pose c = data.body_pose(i);
          c.p += c.R * model.description().bodies[static_cast<std::size_t>(i)].inertia.com;
          return c;
        };
        const Vector6 Vi = geometry::lift(com_world(h), com_world(-h)) / (2 * h);
        const auto& in = model.description().bodies[static_cast<std::size_t>(i)].inertia;
        const Vector3d w = Vi.head<3>(), nu = Vi.tail<3>();
        T += 0.5 * (in.mass * nu.squaredNorm() + w.dot(in.rotational * w));
      }
      EXPECT_NEAR(T_model, T, 1e-7 * T) << file;
    }
  }
}

using osprey::test::world_momentum;

TEST(MultibodyDynamics, MomentumIsConservedWithoutGravityAndInputs) {
  std::mt19937 rng(11);
  for (const auto& file : all_models()) {
    const Model model(load_model(file), Vector3d::Zero());
    Data data = model.create_data();
    const VectorXd u = VectorXd::Zero(model.num_controls());
    for (int trial = 0; trial < 5; ++trial) {
      const State x = random_state(model, rng);
      model.forward_dynamics(data, x.g.R, x.r, x.v, u);
      const VectorXd vdot = data.acceleration();
      const Vector6 h0 = world_momentum(model, data, x);
      // d/dt h along the flow (gdot = g hat(V), rdot, vdot from M and b): central differences
      // with Richardson extrapolation.
      auto along = [&](double t) {
        State y = x;
        y.g = x.g * geometry::cay(Vector6(t * x.v.head<6>()));
        y.r = x.r + t * x.v.tail(model.num_joints());
        y.v = x.v + t * vdot;
        return world_momentum(model, data, y);
      };
      const double h = 1e-3;
      const Vector6 d1 = (along(h) - along(-h)) / (2 * h);
      const Vector6 d2 = (along(h / 2) - along(-h / 2)) / h;
      const Vector6 dh = (4 * d2 - d1) / 3;
      // Scale: the momentum rate of a single term, |M vdot|.
      model.compute_mass_matrix(data, x.r);
      const double scale = (data.mass_matrix() * vdot).norm() + h0.norm();
      EXPECT_LE(dh.norm(), 1e-9 * scale) << file << " dh/dt = " << dh.transpose();
    }
  }
}

TEST(MultibodyDynamics, SingleRigidBodyIsNewtonEuler) {
  const Model model(load_model(source_dir() / "configs/models/quadrotor.yaml"));
  Data data = model.create_data();
  const auto& in = model.description().bodies[0].inertia;
  ASSERT_TRUE(in.com.isZero());
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const State x = random_state(model, rng);
    const VectorXd u = random_controls(model, rng);
    model.forward_dynamics(data, x.g.R, x.r, x.v, u);
    const Vector6 wrench = model.control_matrix() * u;
    const Vector3d w = x.v.head<3>(), nu = x.v.tail<3>();
    const Vector3d wdot = in.rotational.inverse() * (wrench.head<3>() - w.cross(in.rotational * w));
    const Vector3d nudot = wrench.tail<3>() / in.mass - w.cross(nu) + x.g.R.transpose() * model.gravity();
    EXPECT_LE((data.acceleration().head<3>() - wdot).norm(), 1e-12 * (1 + wdot.norm()));
    EXPECT_LE((data.acceleration().tail<3>() - nudot).norm(), 1e-12 * (1 + nudot.norm()));
  }
}

TEST(MultibodyDynamics, InverseDynamicsInvertsForwardDynamics) {
  std::mt19937 rng(5);
  for (const auto& file : all_models()) {
    const Model model(load_model(file));
    Data data = model.create_data();
    for (int trial = 0; trial < 5; ++trial) {
      const State x = random_state(model, rng);
      const VectorXd u = random_controls(model, rng);
      model.forward_dynamics(data, x.g.R, x.r, x.v, u);
      const VectorXd a = data.acceleration();
      model.inverse_dynamics(data, x.g.R, x.r, x.v, a);
      const VectorXd Bu = model.control_matrix() * u;
      EXPECT_LE((data.generalized_forces() - Bu).norm(), 1e-10 * Bu.norm()) << file;
    }
  }
}

TEST(MultibodyDynamics, HoverInputGivesZeroAcceleration) {
  for (const auto& file : all_models()) {
    if (file.filename() == "branching.yaml") continue;  // 4 tilted rotors: no exact hover, below
    const Model model(load_model(file));
    Data data = model.create_data();
    std::mt19937 rng(9);
    for (int trial = 0; trial < 5; ++trial) {
      State x = random_state(model, rng);
      x.g.R.setIdentity();
      x.v.setZero();
      const VectorXd u = model.hover_controls(data, x.r);
      model.forward_dynamics(data, x.g.R, x.r, x.v, u);
      EXPECT_LE(data.acceleration().norm(), 1e-9) << file << ": " << data.acceleration().transpose();
    }
  }
}

TEST(MultibodyDynamics, HoverIsRejectedWhenTheRotorsCannotHoldTheBase) {
  const Model model(load_model(source_dir() / "tests/data/models/branching.yaml"));
  Data data = model.create_data();
  EXPECT_THROW(model.hover_controls(data, model.neutral_state().r), ModelError);
}

TEST(MultibodyDynamics, ShippedModelsHoverAtAboutHalfTheMaximumRotorSpeed) {
  for (const char* name : {"quadrotor_arm.yaml", "hexarotor_arm.yaml"}) {
    const Model model(load_model(source_dir() / "configs/models" / name));
    Data data = model.create_data();
    VectorXd r = VectorXd::Zero(model.num_joints());
    r[0] = M_PI / 2;  // arm straight out: the hardest case
    const VectorXd u = model.hover_controls(data, r);
    for (int i = 0; i < model.num_rotors(); ++i) {
      const double fraction = std::sqrt(u[i]) / model.description().rotors[static_cast<std::size_t>(i)].max_speed;
      EXPECT_GT(fraction, 0.4) << name << " rotor " << i;
      EXPECT_LT(fraction, 0.6) << name << " rotor " << i;
    }
    for (int j = 0; j < model.num_joints(); ++j) {
      EXPECT_LT(std::abs(u[model.num_rotors() + j]), 0.5 * model.control_upper_bound()[model.num_rotors() + j]);
    }
  }
}

TEST(MultibodyDynamics, ControlMatrixEqualsThePapersB) {
  const Model model(load_model(source_dir() / "configs/models/quadrotor_arm.yaml"));
  const double l = 0.25, kt = 1.4e-5, km = 2.3e-7;
  MatrixXd B = MatrixXd::Zero(8, 6);
  B.topLeftCorner(6, 4) << 0, -l * kt, 0, l * kt,  //
      -l * kt, 0, l * kt, 0,                       //
      km, -km, km, -km,                            //
      0, 0, 0, 0,                                  //
      0, 0, 0, 0,                                  //
      kt, kt, kt, kt;
  B.bottomRightCorner(2, 2).setIdentity();
  EXPECT_TRUE(model.control_matrix() == B) << model.control_matrix() << "\n\n" << B;
}

TEST(MultibodyDynamics, CenterOfMassAndFrames) {
  const Model model(load_model(source_dir() / "configs/models/quadrotor_arm.yaml"));
  Data data = model.create_data();
  std::mt19937 rng(2);
  const State x = random_state(model, rng);
  const Vector3d com = model.center_of_mass(data, x.g, x.r);
  Vector3d sum = Vector3d::Zero();
  for (int i = 0; i < model.num_bodies(); ++i) {
    const auto& in = model.description().bodies[static_cast<std::size_t>(i)].inertia;
    sum += in.mass * (data.body_pose(i) * in.com);
  }
  EXPECT_TRUE(com.isApprox(sum / 1.63, 1e-12));
  // Frame of a link merged through fixed joints: gripper_tip is 0.28 m along link_2's z.
  const Pose tip = model.frame_pose(data, model.tip_frame_id());
  EXPECT_TRUE(tip.p.isApprox(data.body_pose(2) * Vector3d(0, 0, 0.28), 1e-12));
  EXPECT_TRUE(
      (data.body_pose(2).inverse() * data.body_pose(0)).p.isApprox(data.body_pose_in_base(2).inverse().p, 1e-12));
}

}  // namespace
}  // namespace osprey::multibody
