// The residuals of osprey/ocp/residuals.hpp and the ProblemEvaluator on two small models defined
// here (no plugins): a Euclidean one with a nonlinear frame, and a floating-base one with one joint
// on the real state manifold (geometry::retract / lift). Jacobians are checked against central
// differences through integrate; the plugin models (quadrotor_arm, mock_dynamics) are covered in
// tests/integration/ocp_test.cpp.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "osprey/check.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/residuals.hpp"
#include "osprey/testing/central_difference.hpp"
#include "osprey/value.hpp"

namespace osprey::ocp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// x = (a, b, c), u = (u1, u2): x' = x + dt (b, u1 - 0.1 c, u2 + sin a); frame "point" at
/// (sin a, b c, a + c^2).
class EuclidModel final : public DynamicsModel {
 public:
  void init() {
    set_sizes(3, 3, 0, 2, false);
    set_control_bounds(VectorXd::Constant(2, -5.0), VectorXd::Constant(2, 5.0));
    set_frames({"point"});
  }

 protected:
  void DoConfigure(const Params&) override { init(); }
  void DoNeutral(VectorRef x) const override { x.setZero(); }
  void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const override { out = x + dx; }
  void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const override { out = x1 - x0; }
  void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef xn, DynamicsData&) const override {
    xn[0] = x[0] + dt * x[1];
    xn[1] = x[1] + dt * (u[0] - 0.1 * x[2]);
    xn[2] = x[2] + dt * (u[1] + std::sin(x[0]));
  }
  void DoFramePose(ConstVectorRef x, int, Eigen::Ref<Eigen::Vector3d> p, Eigen::Ref<Eigen::Matrix3d> R,
                   DynamicsData&) const override {
    p = Eigen::Vector3d(std::sin(x[0]), x[1] * x[2], x[0] + x[2] * x[2]);
    R.setIdentity();
  }
};

/// A floating base with one revolute joint: x = (p, quat wxyz, r, omega, nu, rdot) (nx 15, ndx 14),
/// tangent (dg_omega, dg_nu, dr, domega, dnu, drdot). Frames: "base" and "tip" at
/// p + R (0.1, 0, -0.05) + R (0.4 cos r, 0, -0.4 sin r).
class FloatingModel final : public DynamicsModel {
 public:
  void init() {
    set_sizes(15, 14, 7, 2, true);
    set_control_bounds(VectorXd::Constant(2, -1.0), VectorXd::Constant(2, 1.0));
    set_frames({"base", "tip"});
  }

 protected:
  void DoConfigure(const Params&) override { init(); }
  void DoNeutral(VectorRef x) const override {
    x.setZero();
    x[3] = 1.0;
  }
  static geometry::Pose pose(ConstVectorRef x) {
    geometry::Pose g;
    g.p = x.head<3>();
    g.R = geometry::rotation_from_wxyz(x[3], x[4], x[5], x[6]);
    return g;
  }
  void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const override {
    const geometry::Pose g = geometry::retract(pose(x), dx.head<6>());
    out.segment<8>(7) = x.segment<8>(7) + dx.segment<8>(6);
    out.head<3>() = g.p;
    out.segment<4>(3) = geometry::wxyz_from_rotation(g.R);
  }
  void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const override {
    out.head<6>() = geometry::lift(pose(x1), pose(x0));
    out.segment<8>(6) = x1.segment<8>(7) - x0.segment<8>(7);
  }
  void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef xn, DynamicsData&) const override {
    Eigen::Matrix<double, 14, 1> dx = Eigen::Matrix<double, 14, 1>::Zero();
    Eigen::Matrix<double, 7, 1> v = x.tail<7>();
    v[5] += dt * (u[0] - 9.81);
    v[6] += dt * u[1];
    dx.head<6>() = dt * v.head<6>();
    dx[6] = dt * v[6];
    DoIntegrate(x, dx, xn);
    xn.tail<7>() = v;
  }
  void DoFramePose(ConstVectorRef x, int frame, Eigen::Ref<Eigen::Vector3d> p, Eigen::Ref<Eigen::Matrix3d> R,
                   DynamicsData&) const override {
    const geometry::Pose g = pose(x);
    R = g.R;
    p = g.p;
    if (frame == 1)
      p += g.R * (Eigen::Vector3d(0.1, 0, -0.05) + 0.4 * Eigen::Vector3d(std::cos(x[7]), 0, -std::sin(x[7])));
  }
};

template <class M>
std::unique_ptr<M> make_model() {
  auto m = std::make_unique<M>();
  m->init();  // what configure() would do; these models take no parameters
  return m;
}

VectorXd random_state(const DynamicsModel& m, std::mt19937& rng, double scale = 0.8) {
  std::uniform_real_distribution<double> uni(-1, 1);
  VectorXd x(m.nx()), dx(m.ndx());
  m.neutral(x);
  for (int i = 0; i < m.ndx(); ++i) dx[i] = scale * uni(rng);
  VectorXd out(m.nx());
  m.integrate(x, dx, out);
  return out;
}

/// Central differences of a residual through integrate (x) and plain addition (u).
void check_jacobians(const DynamicsModel& m, const Residual& res, const VectorXd& x, const VectorXd& u,
                     const std::string& what, double tol = 1e-6) {
  auto md = m.create_data();
  auto d = res.create_data(m);
  res.calc_diff(m, *md, x, u, *d);
  const VectorXd r0 = d->r;
  const MatrixXd Rx = d->Rx, Ru = d->Ru;
  auto e = res.create_data(m);
  res.calc(m, *md, x, u, *e);
  EXPECT_LT((e->r - r0).norm(), 1e-14 * (1 + r0.norm())) << what << ": calc and calc_diff disagree";
  const auto residual_at = [&](const VectorXd& xx, const VectorXd& uu) {
    res.calc(m, *md, xx, uu, *e);
    return VectorXd(e->r);
  };
  const MatrixXd Fx =
      osprey::testing::central_difference_in_state(m, x, [&](const VectorXd& xp) { return residual_at(xp, u); });
  EXPECT_LT((Fx - Rx).norm(), tol * (1 + Rx.norm())) << what << " Rx\n" << Rx << "\nFD\n" << Fx;
  if (u.size() == m.nu()) {
    const MatrixXd Fu = osprey::testing::central_difference(u, [&](const VectorXd& up) { return residual_at(x, up); });
    EXPECT_LT((Fu - Ru).norm(), tol * (1 + Ru.norm())) << what << " Ru";
  }
}

/// True if `call` throws an InvariantError that names a workspace of another model.
template <class F>
bool refuses_foreign_workspace(F&& call) {
  try {
    call();
  } catch (const InvariantError& e) {
    return std::string(e.what()).find("created by another model") != std::string::npos;
  }
  return false;
}

TEST(DynamicsData, AWorkspaceKnowsItsModelAndOtherModelsRefuseIt) {
  const auto a = make_model<FloatingModel>(), b = make_model<FloatingModel>();
  const std::unique_ptr<DynamicsData> da = a->create_data();
  EXPECT_EQ(da->model(), a.get());
  DynamicsData loose;  // not made by any model's create_data()
  EXPECT_EQ(loose.model(), nullptr);
  VectorXd x(a->nx()), xn(a->nx());
  a->neutral(x);
  const VectorXd u = VectorXd::Constant(a->nu(), 0.1);
  MatrixXd A(a->ndx(), a->ndx()), B(a->ndx(), a->nu()), J(3, a->ndx()), D(a->ndx(), a->ndx());
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  a->step(x, u, 0.01, xn, *da);  // its own workspace: accepted
  a->linearize(x, u, 0.01, A, B, *da);
  for (DynamicsData* foreign : {da.get(), &loose}) {
    const DynamicsModel& m = foreign == da.get() ? *b : *a;
    DynamicsData& d = *foreign;
    EXPECT_TRUE(refuses_foreign_workspace([&] { m.step(x, u, 0.01, xn, d); }));
    EXPECT_TRUE(refuses_foreign_workspace([&] { m.linearize(x, u, 0.01, A, B, d); }));
    EXPECT_TRUE(refuses_foreign_workspace([&] { m.linearize_finite_difference(x, u, 0.01, A, B, d); }));
    EXPECT_TRUE(refuses_foreign_workspace([&] { m.frame_pose(x, 1, p, R, d); }));
    EXPECT_TRUE(refuses_foreign_workspace([&] { m.frame_position_jacobian(x, 1, J, d); }));
    EXPECT_TRUE(refuses_foreign_workspace([&] { m.difference_jacobian(x, xn, D, d); }));
    EXPECT_TRUE(refuses_foreign_workspace([&] { (void)m.center_of_mass(x, d); }));
  }
}

TEST(OcpResiduals, EuclideanModelJacobiansMatchFiniteDifferences) {
  const auto m = make_model<EuclidModel>();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    const VectorXd x = random_state(*m, rng), target = random_state(*m, rng);
    const VectorXd u = VectorXd::NullaryExpr(2, [&] { return uni(rng); });
    const VectorXd w = VectorXd::NullaryExpr(3, [&] { return 1 + uni(rng); });
    check_jacobians(*m, *make_state_residual(*m, target, w), x, u, "state");
    check_jacobians(*m, *make_control_residual(*m, VectorXd::Constant(2, 0.3), Eigen::Vector2d(2, 0.5)), x, u,
                    "control");
    check_jacobians(*m, *make_frame_position_residual(*m, 0, Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 4, 9)),
                    x, u, "frame");
    check_jacobians(*m, *make_ground_clearance_residual(*m, {0}, 5.0, 3.0), x, u, "ground");
  }
}

TEST(OcpResiduals, FloatingBaseJacobiansMatchFiniteDifferences) {
  const auto m = make_model<FloatingModel>();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1, 1);
  int tilt_active = 0, limits_active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const VectorXd x = random_state(*m, rng), target = random_state(*m, rng);
    const VectorXd u = VectorXd::NullaryExpr(2, [&] { return uni(rng); });
    const VectorXd w = VectorXd::NullaryExpr(14, [&] { return 1 + uni(rng); });
    check_jacobians(*m, *make_state_residual(*m, target, w), x, u, "state");
    check_jacobians(*m, *make_frame_position_residual(*m, 1, Eigen::Vector3d(1, -1, 0.5), Eigen::Vector3d(1, 2, 3)), x,
                    u, "tip");
    check_jacobians(*m, *make_ground_clearance_residual(*m, {0, 1}, 0.2, 10.0), x, u, "ground");
    const auto tilt = make_tilt_residual(*m, 0.3, 7.0);
    check_jacobians(*m, *tilt, x, u, "tilt");
    const auto limits =
        make_joint_limit_residual(*m, VectorXd::Constant(1, -0.2), VectorXd::Constant(1, 0.3), 0.05, 4.0);
    check_jacobians(*m, *limits, x, u, "joint limits");
    auto md = m->create_data();
    auto d = tilt->create_data(*m);
    tilt->calc(*m, *md, x, u, *d);
    tilt_active += d->r[0] > 0;
    d = limits->create_data(*m);
    limits->calc(*m, *md, x, u, *d);
    limits_active += d->r[0] > 0;
  }
  EXPECT_GT(tilt_active, 5);  // the check saw the active branches
  EXPECT_GT(limits_active, 5);
}

/// Euclidean, but its lift is skewed: x1 (-) x0 = M (x1 - x0) with a dense M, so the state
/// residual's Jacobian has no identity block (the dense products must be used).
class SkewedModel final : public DynamicsModel {
 public:
  void init() {
    set_sizes(3, 3, 0, 2, false);
    set_control_bounds(VectorXd::Constant(2, -5.0), VectorXd::Constant(2, 5.0));
    M_ << 1.0, 0.5, 0.0, 0.0, 1.0, -0.3, 0.2, 0.0, 1.0;
  }

 protected:
  void DoConfigure(const Params&) override { init(); }
  void DoNeutral(VectorRef x) const override { x.setZero(); }
  void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const override { out = x + M_.inverse() * dx; }
  void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const override { out = M_ * (x1 - x0); }
  void DoDifferenceJacobian(ConstVectorRef, ConstVectorRef, Eigen::Ref<MatrixXd> J, DynamicsData&) const override {
    J = M_;
  }
  void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef xn, DynamicsData&) const override {
    xn = x;
    xn.head<2>() += dt * u;
  }

 private:
  Eigen::Matrix3d M_;
};

/// Residual::add_gauss_newton of `res` at (x, u) against the dense products of the Rx, Ru that
/// calc_diff gives: lx += Rx^T r, lxx += Rx^T Rx (lower triangle) and, with the control, lu, luu,
/// lux; the outputs start from arbitrary values (the terms add to them).
void check_gauss_newton(const DynamicsModel& m, const Residual& res, const VectorXd& x, const VectorXd& u,
                        bool with_control, const std::string& what) {
  auto md = m.create_data();
  auto d = res.create_data(m);
  res.calc_diff(m, *md, x, u, *d);
  const int ndx = m.ndx(), nu = m.nu();
  const VectorXd lx0 = VectorXd::LinSpaced(ndx, -1.0, 2.0), lu0 = VectorXd::LinSpaced(nu, 0.5, -0.5);
  const MatrixXd lxx0 = MatrixXd::Constant(ndx, ndx, 0.25), luu0 = MatrixXd::Constant(nu, nu, -0.5),
                 lux0 = MatrixXd::Constant(nu, ndx, 0.125);
  VectorXd lx = lx0, lu = lu0;
  MatrixXd lxx = lxx0, luu = luu0, lux = lux0;
  GaussNewtonTerms out{lx, lu, lxx, luu, lux};
  res.add_gauss_newton(*d, with_control, out);
  const auto lower = [](const MatrixXd& a) { return MatrixXd(a.triangularView<Eigen::Lower>()); };
  const double tol = 1e-13;
  const VectorXd ex = lx0 + d->Rx.transpose() * d->r;
  const MatrixXd exx = lxx0 + d->Rx.transpose() * d->Rx;
  EXPECT_LT((lx - ex).norm(), tol * (1 + ex.norm())) << what << ": lx";
  EXPECT_LT((lower(lxx) - lower(exx)).norm(), tol * (1 + exx.norm())) << what << ": lxx\n"
                                                                      << lxx << "\nexpected\n"
                                                                      << exx;
  if (with_control) {
    const VectorXd eu = lu0 + d->Ru.transpose() * d->r;
    const MatrixXd euu = luu0 + d->Ru.transpose() * d->Ru, eux = lux0 + d->Ru.transpose() * d->Rx;
    EXPECT_LT((lu - eu).norm(), tol * (1 + eu.norm())) << what << ": lu";
    EXPECT_LT((lower(luu) - lower(euu)).norm(), tol * (1 + euu.norm())) << what << ": luu";
    EXPECT_LT((lux - eux).norm(), tol * (1 + eux.norm())) << what << ": lux";
  } else {
    EXPECT_EQ(lu, lu0) << what << ": lu without the control";
    EXPECT_EQ(luu, luu0) << what << ": luu without the control";
    EXPECT_EQ(lux, lux0) << what << ": lux without the control";
  }
}

TEST(OcpResiduals, GaussNewtonTermsEqualTheDenseProducts) {
  // Every residual's structured add_gauss_newton against Rx^T r, Rx^T Rx, ... of its Jacobians,
  // with the soft constraints active and inactive.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> uni(-1, 1);
  const auto f = make_model<FloatingModel>();
  const auto e = make_model<EuclidModel>();
  const auto k = make_model<SkewedModel>();
  int tilt_active = 0, limits_active = 0, ground_active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const VectorXd x = random_state(*f, rng), target = random_state(*f, rng);
    const VectorXd u = VectorXd::NullaryExpr(2, [&] { return uni(rng); });
    VectorXd w = VectorXd::NullaryExpr(14, [&] { return 1 + uni(rng); });
    for (bool control : {true, false}) {
      check_gauss_newton(*f, *make_state_residual(*f, target, w), x, u, control, "state");
      check_gauss_newton(*f, *make_control_residual(*f, VectorXd::Constant(2, 0.2), Eigen::Vector2d(3, 0.5)), x, u,
                         control, "control");
    }
    check_gauss_newton(*f, *make_frame_position_residual(*f, 1, Eigen::Vector3d(1, -1, 0.5), Eigen::Vector3d(1, 2, 3)),
                       x, u, false, "tip");
    check_gauss_newton(*f, *make_tilt_residual(*f, 0.3, 7.0), x, u, false, "tilt");
    check_gauss_newton(
        *f, *make_joint_limit_residual(*f, VectorXd::Constant(1, -0.2), VectorXd::Constant(1, 0.3), 0.05, 4.0), x, u,
        false, "joint limits");
    check_gauss_newton(*f, *make_ground_clearance_residual(*f, {0, 1}, 0.2, 10.0), x, u, false, "ground");
    // Velocity-only (the paper's Q_k): the pose part of the lift is skipped, the residual is the same.
    w.head(6).setZero();
    const auto velocity = make_state_residual(*f, target, w);
    check_gauss_newton(*f, *velocity, x, u, false, "velocity state");
    check_jacobians(*f, *velocity, x, u, "velocity state");
    {
      auto md = f->create_data();
      auto d = velocity->create_data(*f);
      velocity->calc_diff(*f, *md, x, u, *d);
      VectorXd lift(14);
      f->difference(target, x, lift);
      EXPECT_EQ(d->r, VectorXd(w.cwiseSqrt().cwiseProduct(lift))) << "velocity state: r";
    }
    // Euclidean and skewed models (the latter takes the dense fallback).
    const VectorXd xe = random_state(*e, rng), te = random_state(*e, rng);
    check_gauss_newton(*e, *make_state_residual(*e, te, Eigen::Vector3d(1, 2, 0)), xe, u, false, "euclidean state");
    check_gauss_newton(*e, *make_ground_clearance_residual(*e, {0}, 0.5, 3.0), xe, u, false, "euclidean ground");
    check_gauss_newton(*k, *make_state_residual(*k, te, Eigen::Vector3d(1, 2, 3)), xe, u, false, "skewed state");

    auto md = f->create_data();
    const auto count = [&](const Residual& r) {
      auto d = r.create_data(*f);
      r.calc(*f, *md, x, u, *d);
      return d->r.cwiseAbs().maxCoeff() > 0 ? 1 : 0;
    };
    tilt_active += count(*make_tilt_residual(*f, 0.3, 7.0));
    limits_active +=
        count(*make_joint_limit_residual(*f, VectorXd::Constant(1, -0.2), VectorXd::Constant(1, 0.3), 0.05, 4.0));
    ground_active += count(*make_ground_clearance_residual(*f, {0, 1}, 0.2, 10.0));
  }
  EXPECT_GT(tilt_active, 3);
  EXPECT_LT(tilt_active, 20);
  EXPECT_GT(limits_active, 3);
  EXPECT_LT(limits_active, 20);
  EXPECT_GT(ground_active, 3);
  EXPECT_LT(ground_active, 20);
}

TEST(OcpResiduals, SoftConstraintValues) {
  const auto m = make_model<FloatingModel>();
  auto md = m->create_data();
  VectorXd x(15);
  m->neutral(x);
  const VectorXd u = VectorXd::Zero(2);
  // Tilt: 40 degrees about x against a 30 degree limit; level is free.
  const auto tilt = make_tilt_residual(*m, 30 * std::numbers::pi / 180, 4.0);
  auto d = tilt->create_data(*m);
  tilt->calc(*m, *md, x, u, *d);
  EXPECT_EQ(d->r[0], 0.0);
  const double a = 40 * std::numbers::pi / 180;
  x.segment<4>(3) << std::cos(a / 2), std::sin(a / 2), 0, 0;
  tilt->calc(*m, *md, x, u, *d);
  EXPECT_NEAR(d->r[0], 2.0 * (std::cos(30 * std::numbers::pi / 180) - std::cos(a)), 1e-12);
  // Joint limits with margin.
  const auto limits = make_joint_limit_residual(*m, VectorXd::Constant(1, -1.0), VectorXd::Constant(1, 1.0), 0.1, 9.0);
  d = limits->create_data(*m);
  x[7] = 0.95;
  limits->calc(*m, *md, x, u, *d);
  EXPECT_NEAR(d->r[0], 3.0 * 0.05, 1e-12);
  x[7] = -1.2;
  limits->calc(*m, *md, x, u, *d);
  EXPECT_NEAR(d->r[0], 3.0 * 0.3, 1e-12);
  x[7] = 0.0;
  limits->calc(*m, *md, x, u, *d);
  EXPECT_EQ(d->r[0], 0.0);
  // Ground clearance: the base at z = 0.05 against 0.2.
  x[2] = 0.05;
  const auto ground = make_ground_clearance_residual(*m, {0}, 0.2, 16.0);
  d = ground->create_data(*m);
  ground->calc(*m, *md, x, u, *d);
  EXPECT_NEAR(d->r[0], 4.0 * 0.15, 1e-12);
}

TEST(OcpResiduals, ConstructorsRejectBadArguments) {
  const auto e = make_model<EuclidModel>();
  const auto f = make_model<FloatingModel>();
  const auto throws = [](const std::function<void()>& fn, const std::string& fragment) {
    try {
      fn();
      ADD_FAILURE() << "no error, expected '" << fragment << "'";
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find(fragment), std::string::npos) << err.what();
    }
  };
  throws([&] { make_state_residual(*e, VectorXd::Zero(2), VectorXd::Ones(3)); },
         "the target has 2 entries, expected 3");
  throws([&] { make_state_residual(*e, VectorXd::Zero(3), VectorXd::Ones(4)); }, "weights");
  throws([&] { make_state_residual(*e, VectorXd::Zero(3), -VectorXd::Ones(3)); }, "expected a finite number >= 0");
  throws([&] { make_control_residual(*e, VectorXd::Zero(3), VectorXd::Ones(2)); }, "control residual: the target");
  throws([&] { make_frame_position_residual(*e, 3, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()); },
         "frame index 3");
  throws([&] { make_joint_limit_residual(*e, VectorXd::Zero(1), VectorXd::Ones(1), 0, 1); },
         "needs a floating-base model");
  throws([&] { make_tilt_residual(*e, 0.5, 1); }, "needs a floating-base model");
  throws([&] { make_tilt_residual(*f, -0.5, 1); }, "maximum tilt");
  throws([&] { make_joint_limit_residual(*f, VectorXd::Ones(1), VectorXd::Zero(1), 0, 1); }, "above its upper limit");
  throws([&] { make_ground_clearance_residual(*f, {}, 0.1, 1); }, "no frames");
}

// ---- evaluator ---------------------------------------------------------------------------------

OptimalControlProblem euclid_problem(const DynamicsModel& m, int N = 6) {
  OptimalControlProblem p;
  p.model = &m;
  p.horizon = N;
  p.dt = 0.1;
  p.x0 = Eigen::Vector3d(0.2, -0.1, 0.3);
  p.costs.push_back({make_state_residual(m, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 2, 3)), 0, N});
  p.costs.push_back({make_control_residual(m, Eigen::Vector2d(0.1, 0), Eigen::Vector2d(0.5, 0.25)), 0, N});
  p.costs.push_back(
      {make_frame_position_residual(m, 0, Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(1, 1, 1)), N - 2, N});
  return p;
}

TEST(OcpEvaluator, GradientMatchesFiniteDifferencesOfTheStageCost) {
  const auto m = make_model<FloatingModel>();
  OptimalControlProblem p;
  p.model = m.get();
  p.horizon = 4;
  p.dt = 0.05;
  p.x0.resize(15);
  m->neutral(p.x0);
  std::mt19937 rng(11);
  const VectorXd w = VectorXd::Constant(14, 2.0);
  p.costs.push_back({make_state_residual(*m, random_state(*m, rng), w), 0, 4});
  p.costs.push_back({make_control_residual(*m, VectorXd::Zero(2), Eigen::Vector2d(1, 3)), 0, 3});
  p.costs.push_back({make_frame_position_residual(*m, 1, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(5, 5, 5)), 2, 4});
  p.costs.push_back({make_tilt_residual(*m, 0.1, 3.0), 0, 4});
  ProblemEvaluator ev(p);
  const int ndx = 14, nu = 2;
  VectorXd lx(ndx), lu(nu);
  MatrixXd lxx(ndx, ndx), luu(nu, nu), lux(nu, ndx);
  for (int k : {0, 2, 4}) {
    const VectorXd x = random_state(*m, rng), u = Eigen::Vector2d(0.3, -0.7);
    const double c = ev.stage_derivatives(k, x, u, lx, lu, lxx, luu, lux);
    EXPECT_NEAR(c, ev.stage_cost(k, x, u), 1e-12 * (1 + c));
    const auto cost_at = [&](const VectorXd& xx, const VectorXd& uu) { return ev.stage_cost(k, xx, uu); };
    const VectorXd gx = osprey::testing::central_difference_in_state(*m, x, [&](const VectorXd& xp) {
                          return cost_at(xp, u);
                        }).transpose();
    for (int i = 0; i < ndx; ++i)
      EXPECT_NEAR(gx[i], lx[i], 1e-5 * (1 + lx.norm())) << "stage " << k << " lx[" << i << "]";
    const VectorXd gu =
        osprey::testing::central_difference(u, [&](const VectorXd& up) { return cost_at(x, up); }).transpose();
    for (int j = 0; j < nu; ++j) EXPECT_NEAR(gu[j], k < 4 ? lu[j] : 0.0, 1e-6 * (1 + lu.norm())) << "stage " << k;
    EXPECT_TRUE(lxx.isApprox(lxx.transpose()));
    if (k == 4) {
      EXPECT_EQ(lu.norm() + luu.norm() + lux.norm(), 0.0);
    }
  }
}

TEST(OcpEvaluator, GaussNewtonHessianIsTheExactHessianForLinearResiduals) {
  // On a Euclidean model, state and control residuals are affine: Rx^T Rx is the exact Hessian.
  const auto m = make_model<EuclidModel>();
  OptimalControlProblem p = euclid_problem(*m);
  p.costs.pop_back();  // the frame residual is nonlinear
  ProblemEvaluator ev(p);
  VectorXd lx(3), lu(2);
  MatrixXd lxx(3, 3), luu(2, 2), lux(2, 3);
  const Eigen::Vector3d x(0.4, -0.3, 0.9);
  const Eigen::Vector2d u(0.2, 0.1);
  ev.stage_derivatives(1, x, u, lx, lu, lxx, luu, lux);
  // Second differences of the stage cost in z = (x, u).
  const auto cost = [&](const VectorXd& z) { return ev.stage_cost(1, z.head(3), z.tail(2)); };
  VectorXd z(5);
  z << x, u;
  const double h = 1e-4;
  MatrixXd H(5, 5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      VectorXd a = z, b = z, c = z, d = z;
      a[i] += h;
      a[j] += h;
      b[i] += h;
      b[j] -= h;
      c[i] -= h;
      c[j] += h;
      d[i] -= h;
      d[j] -= h;
      H(i, j) = (cost(a) - cost(b) - cost(c) + cost(d)) / (4 * h * h);
    }
  EXPECT_LT((H.topLeftCorner(3, 3) - lxx).norm(), 1e-6);
  EXPECT_LT((H.bottomRightCorner(2, 2) - luu).norm(), 1e-6);
  EXPECT_LT((H.bottomLeftCorner(2, 3) - lux).norm(), 1e-6);
  EXPECT_NEAR(luu(0, 0), 0.5, 1e-12);
}

TEST(OcpEvaluator, StackedResidualsMatchTheStageCostAndDerivatives) {
  const auto m = make_model<EuclidModel>();
  const OptimalControlProblem p = euclid_problem(*m);
  ProblemEvaluator ev(p);
  EXPECT_EQ(ev.stage_residual_size(0), 5);
  EXPECT_EQ(ev.stage_residual_size(p.horizon - 2), 8);
  EXPECT_EQ(ev.stage_residual_size(p.horizon), 6);  // no control term at the terminal stage
  const Eigen::Vector3d x(0.1, 0.5, -0.4);
  const Eigen::Vector2d u(-0.3, 0.8);
  for (int k : {0, p.horizon - 1, p.horizon}) {
    const int nr = ev.stage_residual_size(k);
    VectorXd r(nr), lx(3), lu(2);
    MatrixXd Rx(nr, 3), Ru(nr, 2), lxx(3, 3), luu(2, 2), lux(2, 3);
    ev.stage_residual(k, x, u, r, Rx, Ru);
    const double c = ev.stage_derivatives(k, x, u, lx, lu, lxx, luu, lux);
    EXPECT_NEAR(0.5 * r.squaredNorm(), c, 1e-12);
    EXPECT_LT((Rx.transpose() * r - lx).norm(), 1e-12);
    EXPECT_LT((Ru.transpose() * r - lu).norm(), 1e-12);
    EXPECT_LT((Rx.transpose() * Rx - lxx).norm(), 1e-12);
    EXPECT_LT((Ru.transpose() * Rx - lux).norm(), 1e-12);
  }
}

TEST(OcpEvaluator, RolloutInitialGuessAndWarmStart) {
  const auto m = make_model<EuclidModel>();
  OptimalControlProblem p = euclid_problem(*m);
  p.u_guess = Eigen::Vector2d(0.5, -9.0);  // clamped into [-5, 5]
  ProblemEvaluator ev(p);
  Trajectory t;
  ev.initial_guess(t);
  ASSERT_EQ(t.x.size(), 7u);
  ASSERT_EQ(t.u.size(), 6u);
  EXPECT_EQ(t.u[3], Eigen::Vector2d(0.5, -5.0));
  auto md = m->create_data();
  VectorXd x = p.x0, xn(3);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(t.x[static_cast<std::size_t>(k)], x);
    m->step(x, t.u[static_cast<std::size_t>(k)], p.dt, xn, *md);
    x = xn;
  }
  EXPECT_EQ(t.x[6], x);
  for (int k = 0; k < 6; ++k) t.u[static_cast<std::size_t>(k)] = Eigen::Vector2d(k, -k);
  const double c = ev.rollout(t);
  double sum = 0;
  for (int k = 0; k < 6; ++k)
    sum += ev.stage_cost(k, t.x[static_cast<std::size_t>(k)], t.u[static_cast<std::size_t>(k)]);
  sum += ev.stage_cost(6, t.x[6], VectorXd());
  EXPECT_NEAR(c, sum, 1e-12);
  EXPECT_NEAR(ev.total_cost(t), sum, 1e-12);

  Trajectory shifted;
  ev.shift_warm_start(t, shifted);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(shifted.u[static_cast<std::size_t>(k)], Eigen::Vector2d(k + 1, -(k + 1)));
  EXPECT_EQ(shifted.u[5], Eigen::Vector2d(5, -5));
  EXPECT_EQ(shifted.x[0], p.x0);
  ev.shift_warm_start(t, t);  // in place
  for (int k = 0; k < 6; ++k) EXPECT_EQ(t.u[static_cast<std::size_t>(k)], shifted.u[static_cast<std::size_t>(k)]);
  EXPECT_EQ(t.x[6], shifted.x[6]);

  VectorXd big = Eigen::Vector2d(7, -7);
  ev.clamp_controls(big);
  EXPECT_EQ(big, Eigen::Vector2d(5, -5));
  // Non-finite rollouts cost +infinity.
  t.u[0] = Eigen::Vector2d(std::numeric_limits<double>::infinity(), 0);
  EXPECT_EQ(ev.rollout(t), std::numeric_limits<double>::infinity());
}

TEST(OcpEvaluator, MidpointGuessWithoutUGuessAndProblemBounds) {
  const auto m = make_model<EuclidModel>();
  OptimalControlProblem p = euclid_problem(*m);
  p.u_min = Eigen::Vector2d(0, 1);
  p.u_max = Eigen::Vector2d(2, 4);
  ProblemEvaluator ev(p);
  EXPECT_EQ(ev.u_min(), Eigen::Vector2d(0, 1));
  Trajectory t;
  ev.initial_guess(t);
  EXPECT_EQ(t.u[0], Eigen::Vector2d(1, 2.5));
}

TEST(OcpEvaluator, ValidationErrorsNameTheProblem) {
  const auto m = make_model<EuclidModel>();
  const auto fm = make_model<FloatingModel>();
  const auto expect_error = [](OptimalControlProblem p, const std::string& fragment) {
    try {
      ProblemEvaluator ev(p);
      ADD_FAILURE() << "no error, expected '" << fragment << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  OptimalControlProblem p = euclid_problem(*m);
  {
    auto q = p;
    q.model = nullptr;
    expect_error(q, "no dynamics model");
  }
  {
    auto q = p;
    q.horizon = 0;
    expect_error(q, "horizon N must be at least 1");
  }
  {
    auto q = p;
    q.dt = -0.1;
    expect_error(q, "step dt must be a positive");
  }
  {
    auto q = p;
    q.x0 = VectorXd::Zero(4);
    expect_error(q, "x0 has 4 entries, the model's state has 3");
  }
  {
    auto q = p;
    q.x0[1] = std::nan("");
    expect_error(q, "x0 is not finite");
  }
  {
    auto q = p;
    q.costs[0].last_stage = 7;
    expect_error(q, "cost term 0 ('state') has stages [0, 7]");
  }
  {
    auto q = p;
    q.costs[0].first_stage = 3;
    q.costs[0].last_stage = 2;
    expect_error(q, "has stages [3, 2]");
  }
  {
    auto q = p;
    q.costs[1].first_stage = 6;
    expect_error(q, "active only at the terminal stage");
  }
  {
    auto q = p;
    q.costs[1].residual = nullptr;
    expect_error(q, "cost term 1 has no residual");
  }
  {
    auto q = p;
    q.u_min = VectorXd::Zero(3);
    expect_error(q, "u_min has 3 entries");
  }
  {
    auto q = p;
    q.u_min = Eigen::Vector2d(0, 2);
    q.u_max = Eigen::Vector2d(1, 1);
    expect_error(q, "u_min[1] = 2");
  }
  {
    auto q = p;
    q.u_guess = VectorXd::Zero(1);
    expect_error(q, "u_guess has 1 entries");
  }
  OptimalControlProblem f;
  f.model = fm.get();
  f.horizon = 2;
  f.dt = 0.1;
  f.x0 = VectorXd::Zero(15);
  expect_error(f, "quaternion");
}

TEST(OcpEvaluator, CallsCheckSizesAndStages) {
  const auto m = make_model<EuclidModel>();
  const OptimalControlProblem p = euclid_problem(*m);
  ProblemEvaluator ev(p);
  const Eigen::Vector3d x = Eigen::Vector3d::Zero();
  const Eigen::Vector2d u = Eigen::Vector2d::Zero();
  EXPECT_THROW(ev.stage_cost(7, x, u), std::out_of_range);
  EXPECT_THROW(ev.stage_cost(-1, x, u), std::out_of_range);
  EXPECT_THROW(ev.stage_cost(0, VectorXd::Zero(2), u), std::invalid_argument);
  EXPECT_THROW(ev.stage_cost(0, x, VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_NO_THROW(ev.stage_cost(6, x, VectorXd()));  // u is ignored at the terminal stage
  VectorXd lx(3), lu(2);
  MatrixXd lxx(3, 3), luu(2, 2), lux(3, 2);
  EXPECT_THROW(ev.stage_derivatives(0, x, u, lx, lu, lxx, luu, lux), std::invalid_argument);
  Trajectory wrong;
  EXPECT_THROW(ev.total_cost(wrong), std::invalid_argument);
}

TEST(OcpEvaluator, HoldsItsResidualsAndMatchesOnlyTheProblemItWasBuiltFor) {
  const auto m = make_model<EuclidModel>();
  OptimalControlProblem p = euclid_problem(*m);
  const std::weak_ptr<const Residual> state = p.costs[0].residual;
  const Eigen::Vector3d x(0.3, -0.2, 0.1);
  const Eigen::Vector2d u(0.4, -0.6);
  {
    ProblemEvaluator ev(p);
    const double c1 = ev.stage_cost(1, x, u);
    EXPECT_TRUE(ev.matches(p));
    p.x0[0] += 0.5;  // MPC moves x0: still the same problem
    EXPECT_TRUE(ev.matches(p));

    // The caller drops its cost terms: the evaluator still has them (and still evaluates them).
    const std::vector<CostTerm> costs = p.costs;
    p.costs.clear();
    EXPECT_FALSE(ev.matches(p));
    EXPECT_FALSE(state.expired());
    EXPECT_EQ(ev.stage_cost(1, x, u), c1);
    p.costs = costs;
    EXPECT_TRUE(ev.matches(p));

    // Anything the evaluator was built from, changed, is another problem.
    const auto differs = [&](const std::function<void(OptimalControlProblem&)>& change, const char* what) {
      const OptimalControlProblem saved = p;
      change(p);
      EXPECT_FALSE(ev.matches(p)) << what;
      p = saved;
      EXPECT_TRUE(ev.matches(p)) << what;
    };
    differs(
        [&](OptimalControlProblem& q) {
          q.costs[0].residual = make_state_residual(*m, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 2, 3));
        },
        "a new residual object (even with the same parameters)");
    differs([](OptimalControlProblem& q) { q.costs[2].first_stage -= 1; }, "a stage range");
    differs([](OptimalControlProblem& q) { q.horizon += 1; }, "the horizon");
    differs([](OptimalControlProblem& q) { q.dt *= 2; }, "dt");
    differs([](OptimalControlProblem& q) { q.u_min = VectorXd::Constant(2, -1.0); }, "u_min");
    differs([](OptimalControlProblem& q) { q.u_guess = VectorXd::Constant(2, 0.1); }, "u_guess");
    const OptimalControlProblem copy = p;  // equal contents, another object
    EXPECT_FALSE(ev.matches(copy));
  }
  p.costs.clear();
  EXPECT_TRUE(state.expired());  // the evaluator released its share
}

}  // namespace
}  // namespace osprey::ocp
