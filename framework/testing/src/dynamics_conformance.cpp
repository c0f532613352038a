// The dynamics-model conformance suite (osprey/testing/dynamics_conformance.hpp;
// docs/dynamics_models.md).
//
// Every check creates the model through the plugin loader from {plugin: NAME, params: ...}, as a
// graph does, and holds it to its own promises (osprey/families/dynamics_model.hpp): the exact
// derivatives against central differences of its own step, frame poses and lift
// (osprey/testing/central_difference.hpp), integrate against difference, a reused workspace
// against a fresh one, and no heap allocation in the calls a solver makes per iteration.
// Failures say in words what was checked, the worst entry and the tolerance.
#include "osprey/testing/dynamics_conformance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/testing/central_difference.hpp"

namespace osprey::conformance {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string text(const VectorXd& v) {
  std::ostringstream o;
  o.precision(6);
  o << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  o << "]";
  return o.str();
}

/// The largest entry-wise difference between an exact matrix and its reference, against a
/// tolerance relative to max(1, largest |entry| of the reference). Empty when within.
std::string compare(const MatrixXd& exact, const MatrixXd& reference, double tolerance) {
  if (exact.rows() != reference.rows() || exact.cols() != reference.cols()) {
    std::ostringstream o;
    o << "it is " << exact.rows() << " x " << exact.cols() << ", the finite differences " << reference.rows() << " x "
      << reference.cols();
    return o.str();
  }
  const double scale = std::max(1.0, reference.size() ? reference.cwiseAbs().maxCoeff() : 0.0);
  const double allowed = tolerance * scale;
  double worst = -1.0;
  Eigen::Index wr = 0, wc = 0;
  for (Eigen::Index c = 0; c < exact.cols(); ++c)
    for (Eigen::Index r = 0; r < exact.rows(); ++r) {
      const double e = std::abs(exact(r, c) - reference(r, c));
      const double err = std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
      if (err > worst) {
        worst = err;
        wr = r;
        wc = c;
      }
    }
  if (worst <= allowed) return {};
  std::ostringstream o;
  o << "the worst entry (" << wr << ", " << wc << ") is " << exact(wr, wc) << " against " << reference(wr, wc)
    << " by finite differences: off by " << worst << ", allowed " << tolerance << " x max(1, largest entry " << scale
    << ") = " << allowed;
  return o.str();
}

/// One fixture per check: a plugin loader, a context and the model of its own.
class DynamicsConformanceTest : public ::testing::Test {
 public:
  using Body = void (DynamicsConformanceTest::*)();

  DynamicsConformanceTest(DynamicsConformanceConfig config, std::string check, Body body)
      : config_(std::move(config)),
        check_(std::move(check)),
        body_(body),
        loader_(search_path(config_)),
        context_(loader_, "conformance") {}

  void SetUp() override {
    const std::string spec = "plugin: " + config_.plugin + "\nparams: " + expand(config_.params) + "\n";
    model_ = context_.create<DynamicsModel>(load_yaml_string(spec, "model spec of the dynamics conformance suite"));
  }
  void TestBody() override { (this->*body_)(); }
  /// One report per check: its first failures in full, then how many more there were.
  void TearDown() override {
    if (failures_.empty()) return;
    std::string report;
    const std::size_t shown = std::min<std::size_t>(failures_.size(), 3);
    for (std::size_t i = 0; i < shown; ++i) report += (i ? "\n" : "") + failures_[i];
    if (failures_.size() > shown)
      report += "\n(and " + std::to_string(failures_.size() - shown) + " more failures of this check)";
    ADD_FAILURE_AT(("dynamics conformance of '" + config_.plugin + "', " + check_).c_str(), -1) << report;
  }

  // ---- the checks (registered by checks() below; docs/dynamics_models.md lists what each asserts) ----
  void SizesAndBoundsAreConsistent();
  void IntegrateAndDifferenceAreInverse();
  void LinearizeMatchesFiniteDifferences();
  void FramePositionJacobianMatchesFiniteDifferences();
  void DifferenceJacobianMatchesFiniteDifferences();
  void AReusedWorkspaceGivesTheResultsOfAFreshOne();
  void StepAndLinearizeDoNotAllocate();

 private:
  static std::vector<fs::path> search_path(const DynamicsConformanceConfig& c) {
    std::vector<fs::path> path = c.plugin_path;
    if (!c.sdk_plugin_dir.empty()) path.push_back(c.sdk_plugin_dir);
    for (auto& p : PluginLoader::default_search_path()) path.push_back(p);
    return path;
  }
  std::string expand(std::string params) const {
    const std::string key = "${config_dir}";
    for (std::size_t at = params.find(key); at != std::string::npos; at = params.find(key, at))
      params.replace(at, key.size(), config_.config_dir.string());
    return params;
  }

  /// A failure in plain words, reported by TearDown at the check (not at a line of this file).
  void fail(std::string message) { failures_.push_back(std::move(message)); }

  struct Sample {
    VectorXd x, u;
  };
  /// config.samples (state, control) pairs, the same in every run.
  std::vector<Sample> samples() const {
    const DynamicsModel& m = *model_;
    std::mt19937 rng(config_.seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<Sample> out;
    VectorXd neutral(m.nx()), dx(m.ndx());
    m.neutral(neutral);
    for (int k = 0; k < config_.samples; ++k) {
      Sample s{VectorXd(m.nx()), VectorXd(m.nu())};
      for (Eigen::Index i = 0; i < dx.size(); ++i) dx[i] = config_.state_spread * unit(rng);
      m.integrate(neutral, dx, s.x);
      for (int j = 0; j < m.nu(); ++j) {
        const double lo = m.u_min()[j], hi = m.u_max()[j], t = 0.5 * (1.0 + unit(rng));
        s.u[j] = std::isfinite(lo) && std::isfinite(hi) ? lo + t * (hi - lo) : std::clamp(2.0 * t - 1.0, lo, hi);
      }
      out.push_back(std::move(s));
    }
    return out;
  }
  std::string at(std::size_t k, const Sample& s) const {
    return "at sample " + std::to_string(k) + " (x = " + text(s.x) + ", u = " + text(s.u) + ")";
  }

  DynamicsConformanceConfig config_;
  std::string check_;
  Body body_;
  PluginLoader loader_;
  StandaloneContext context_;
  PluginPtr<DynamicsModel> model_;
  std::vector<std::string> failures_;
};

// ---- sizes, bounds, frames -------------------------------------------------------------------------

void DynamicsConformanceTest::SizesAndBoundsAreConsistent() {
  const DynamicsModel& m = *model_;
  std::ostringstream sizes;
  sizes << "nx = " << m.nx() << ", ndx = " << m.ndx() << ", nv = " << m.nv() << ", nu = " << m.nu();
  if (m.floating_base()) {
    // The documented layout: x = (p, quaternion, r, omega, nu, r_dot), dx = (dg, dr, dv).
    const int n = m.ndx() / 2 - 6;
    if (m.ndx() % 2 != 0 || n < 0 || m.nx() != 13 + 2 * n || m.nv() != 6 + n)
      fail("a floating-base model has nx = 13 + 2n, ndx = 12 + 2n and nv = 6 + n for n joints; it has " + sizes.str());
    if (!(m.total_mass() > 0.0) || !std::isfinite(m.total_mass()))
      fail("a floating-base model has a finite positive total mass; it has " + std::to_string(m.total_mass()));
  } else if (m.nx() != m.ndx()) {
    fail("a model without a floating base has nx == ndx (plain vector addition); it has " + sizes.str());
  }
  for (int j = 0; j < m.nu(); ++j)
    if (std::isnan(m.u_min()[j]) || std::isnan(m.u_max()[j]) || !(m.u_min()[j] <= m.u_max()[j]))
      fail("control " + std::to_string(j) + " has bounds [" + std::to_string(m.u_min()[j]) + ", " +
           std::to_string(m.u_max()[j]) + "]: expected u_min <= u_max, neither NaN");
  const std::vector<std::string>& frames = m.frame_names();
  for (std::size_t f = 0; f < frames.size(); ++f)
    if (m.frame_index(frames[f]) != static_cast<int>(f))
      fail("frame '" + frames[f] + "' (index " + std::to_string(f) + ") is found at index " +
           std::to_string(m.frame_index(frames[f])) + ": frame names must be unique");
  VectorXd x(m.nx());
  m.neutral(x);
  if (!x.allFinite()) fail("the neutral state " + text(x) + " is not finite");
  if (m.floating_base() && std::abs(x.segment<4>(3).norm() - 1.0) > 1e-12)
    fail("the neutral state's quaternion " + text(x.segment<4>(3)) + " is not a unit quaternion");
}

// ---- the state manifold ------------------------------------------------------------------------------

void DynamicsConformanceTest::IntegrateAndDifferenceAreInverse() {
  const DynamicsModel& m = *model_;
  const double tol = config_.round_trip_tolerance;
  std::mt19937 rng(config_.seed + 1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  VectorXd dx(m.ndx()), back(m.ndx()), y(m.nx()), z(m.nx()), zero = VectorXd::Zero(m.ndx());
  const std::vector<Sample> all = samples();
  for (std::size_t k = 0; k < all.size(); ++k) {
    const VectorXd& x = all[k].x;
    for (Eigen::Index i = 0; i < dx.size(); ++i) dx[i] = config_.state_spread * unit(rng);
    m.integrate(x, dx, y);
    m.difference(x, y, back);
    const double scale = std::max(1.0, dx.cwiseAbs().maxCoeff());
    if ((back - dx).cwiseAbs().maxCoeff() > tol * scale)
      fail("difference(x, integrate(x, dx)) is " + text(back) + ", expected dx = " + text(dx) + " " + at(k, all[k]) +
           "; allowed " + std::to_string(tol * scale) + " per entry");
    m.difference(x, x, back);
    if (back.cwiseAbs().maxCoeff() > tol)
      fail("difference(x, x) is " + text(back) + ", expected zero, " + at(k, all[k]));
    m.integrate(x, zero, z);
    m.difference(x, z, back);
    if (back.cwiseAbs().maxCoeff() > tol)
      fail("integrate(x, 0) moved the state by " + text(back) + ", expected no motion, " + at(k, all[k]));
    // integrate(x, difference(x, y)) lands on y.
    m.difference(x, y, back);
    m.integrate(x, back, z);
    m.difference(y, z, back);
    if (back.cwiseAbs().maxCoeff() > tol * scale)
      fail("integrate(x, difference(x, y)) is " + text(back) + " away from y = " + text(y) + ", " + at(k, all[k]));
    // `out` may alias `x`.
    z = x;
    m.integrate(z, dx, z);
    if (z != y) fail("integrate(x, dx, out) with out aliasing x gives " + text(z) + ", not " + text(y));
  }
}

// ---- exact derivatives against central differences ----------------------------------------------------

void DynamicsConformanceTest::LinearizeMatchesFiniteDifferences() {
  const DynamicsModel& m = *model_;
  auto data = m.create_data();
  const double dt = config_.dt, h = config_.finite_difference_step;
  MatrixXd A(m.ndx(), m.ndx()), B(m.ndx(), m.nu());
  VectorXd f0(m.nx()), f(m.nx()), d(m.ndx());
  const std::vector<Sample> all = samples();
  for (std::size_t k = 0; k < all.size(); ++k) {
    const Sample& s = all[k];
    m.step(s.x, s.u, dt, f0, *data);
    if (!f0.allFinite()) {
      fail("step() returned a non-finite state " + text(f0) + " " + at(k, s));
      continue;
    }
    m.linearize(s.x, s.u, dt, A, B, *data);
    // The reference: (f(x (+) h e_i, u) (-) f(x, u)) differenced, and plain steps in u.
    const auto lift_of_step = [&](const VectorXd& x, const VectorXd& u) {
      m.step(x, u, dt, f, *data);
      m.difference(f0, f, d);
      return d;
    };
    const MatrixXd A_fd = testing::central_difference_in_state(
        m, s.x, [&](const VectorXd& xp) { return lift_of_step(xp, s.u); }, h);
    const MatrixXd B_fd = testing::central_difference(
        s.u, [&](const VectorXd& up) { return lift_of_step(s.x, up); }, h, testing::Step::Relative);
    if (const std::string e = compare(A, A_fd, config_.derivative_tolerance); !e.empty())
      fail("linearize()'s A (d x_next / d x, ndx x ndx) disagrees with central differences of step() " + at(k, s) +
           ": " + e);
    if (const std::string e = compare(B, B_fd, config_.derivative_tolerance); !e.empty())
      fail("linearize()'s B (d x_next / d u, ndx x nu) disagrees with central differences of step() " + at(k, s) +
           ": " + e);
  }
}

void DynamicsConformanceTest::FramePositionJacobianMatchesFiniteDifferences() {
  const DynamicsModel& m = *model_;
  if (m.frame_names().empty()) GTEST_SKIP() << "the model names no frames";
  auto data = m.create_data();
  MatrixXd J(3, m.ndx());
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  const std::vector<Sample> all = samples();
  for (std::size_t k = 0; k < all.size(); ++k)
    for (int frame = 0; frame < static_cast<int>(m.frame_names().size()); ++frame) {
      m.frame_position_jacobian(all[k].x, frame, J, *data);
      const MatrixXd J_fd = testing::central_difference_in_state(
          m, all[k].x,
          [&](const VectorXd& xp) {
            m.frame_pose(xp, frame, p, R, *data);
            return p;
          },
          config_.finite_difference_step);
      if (const std::string e = compare(J, J_fd, config_.derivative_tolerance); !e.empty())
        fail("frame_position_jacobian() of frame '" + m.frame_names()[static_cast<std::size_t>(frame)] +
             "' disagrees with central differences of frame_pose() " + at(k, all[k]) + ": " + e);
    }
}

void DynamicsConformanceTest::DifferenceJacobianMatchesFiniteDifferences() {
  const DynamicsModel& m = *model_;
  auto data = m.create_data();
  MatrixXd J(m.ndx(), m.ndx());
  VectorXd d(m.ndx());
  const std::vector<Sample> all = samples();
  for (std::size_t k = 0; k < all.size(); ++k) {
    const VectorXd& x0 = all[k].x;
    const VectorXd& x1 = all[(k + 1) % all.size()].x;
    m.difference_jacobian(x0, x1, J, *data);
    const MatrixXd J_fd = testing::central_difference_in_state(
        m, x1,
        [&](const VectorXd& xp) {
          m.difference(x0, xp, d);
          return d;
        },
        config_.finite_difference_step);
    if (const std::string e = compare(J, J_fd, config_.derivative_tolerance); !e.empty())
      fail("difference_jacobian(x0, x1) (d (x1 (-) x0) / d x1) disagrees with central differences of difference() " +
           at(k, all[k]) + " and x1 of sample " + std::to_string((k + 1) % all.size()) + ": " + e);
  }
}

// ---- the workspace -------------------------------------------------------------------------------------

void DynamicsConformanceTest::AReusedWorkspaceGivesTheResultsOfAFreshOne() {
  // A workspace may cache (kinematics at the last state), but never change a result: a solver
  // calls the model at many states with one workspace, in any order.
  const DynamicsModel& m = *model_;
  auto reused = m.create_data();
  const double dt = config_.dt;
  const std::vector<Sample> all = samples();
  VectorXd a(m.nx()), b(m.nx());
  MatrixXd A1(m.ndx(), m.ndx()), B1(m.ndx(), m.nu()), A2(m.ndx(), m.ndx()), B2(m.ndx(), m.nu());
  MatrixXd J1(3, m.ndx()), J2(3, m.ndx());
  Eigen::Vector3d p1, p2;
  Eigen::Matrix3d R1, R2;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const Sample& s = all[k];
    auto fresh = m.create_data();
    const std::string where = at(k, s) + " after the workspace was used at the other samples";
    m.step(s.x, s.u, dt, a, *reused);
    m.step(s.x, s.u, dt, b, *fresh);
    if (a != b) fail("step() " + where + " gives " + text(a) + ", a fresh workspace " + text(b));
    m.linearize(s.x, s.u, dt, A1, B1, *reused);
    m.linearize(s.x, s.u, dt, A2, B2, *fresh);
    if (A1 != A2 || B1 != B2) fail("linearize() " + where + " differs from linearize() with a fresh workspace");
    for (int frame = 0; frame < static_cast<int>(m.frame_names().size()); ++frame) {
      m.frame_pose(s.x, frame, p1, R1, *reused);
      m.frame_pose(s.x, frame, p2, R2, *fresh);
      m.frame_position_jacobian(s.x, frame, J1, *reused);
      m.frame_position_jacobian(s.x, frame, J2, *fresh);
      if (p1 != p2 || R1 != R2 || J1 != J2)
        fail("frame_pose() or frame_position_jacobian() of frame '" + m.frame_names()[static_cast<std::size_t>(frame)] +
             "' " + where + " differs from the results with a fresh workspace");
    }
    const Eigen::Vector3d c1 = m.center_of_mass(s.x, *reused), c2 = m.center_of_mass(s.x, *fresh);
    if (c1 != c2) fail("center_of_mass() " + where + " differs from the result with a fresh workspace");
  }
}

// ---- allocation ----------------------------------------------------------------------------------------

void DynamicsConformanceTest::StepAndLinearizeDoNotAllocate() {
  if (config_.allocation_count == nullptr)
    GTEST_SKIP() << "no allocation counter: set DynamicsConformanceConfig::allocation_count to a function of the "
                    "test executable that counts calls of the global operator new (docs/dynamics_models.md)";
  const DynamicsModel& m = *model_;
  auto data = m.create_data();
  const std::vector<Sample> all = samples();
  VectorXd next(m.nx()), dx(m.ndx()), y(m.nx());
  MatrixXd A(m.ndx(), m.ndx()), B(m.ndx(), m.nu()), J(3, m.ndx()), D(m.ndx(), m.ndx());
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  const int frames = static_cast<int>(m.frame_names().size());
  struct Call {
    const char* name;
    std::function<void(const Sample&)> run;
  };
  const std::vector<Call> calls = {
      {"step()", [&](const Sample& s) { m.step(s.x, s.u, config_.dt, next, *data); }},
      {"linearize()", [&](const Sample& s) { m.linearize(s.x, s.u, config_.dt, A, B, *data); }},
      {"integrate()", [&](const Sample& s) { m.integrate(s.x, dx, y); }},
      {"difference()", [&](const Sample& s) { m.difference(s.x, y, dx); }},
      {"difference_jacobian()", [&](const Sample& s) { m.difference_jacobian(s.x, y, D, *data); }},
      {"frame_pose()",
       [&](const Sample& s) {
         for (int f = 0; f < frames; ++f) m.frame_pose(s.x, f, p, R, *data);
       }},
      {"frame_position_jacobian()",
       [&](const Sample& s) {
         for (int f = 0; f < frames; ++f) m.frame_position_jacobian(s.x, f, J, *data);
       }},
  };
  dx.setConstant(1e-3);
  for (const Call& call : calls) {
    call.run(all.front());  // warm-up: a first call may size a lazy buffer
    long allocations = 0;
    for (const Sample& s : all) {
      const long before = config_.allocation_count();
      call.run(s);
      allocations += config_.allocation_count() - before;
    }
    if (allocations != 0)
      fail(std::string(call.name) + " allocated heap memory " + std::to_string(allocations) + " times in " +
           std::to_string(all.size()) +
           " calls with a workspace from create_data() (expected none: solvers call it in every iteration)");
  }
}

// ---- registration ----------------------------------------------------------------------------------------

struct Check {
  const char* name;
  DynamicsConformanceTest::Body body;
};

const std::vector<Check>& checks() {
  using T = DynamicsConformanceTest;
  static const std::vector<Check> list = {
      {"SizesAndBoundsAreConsistent", &T::SizesAndBoundsAreConsistent},
      {"IntegrateAndDifferenceAreInverse", &T::IntegrateAndDifferenceAreInverse},
      {"LinearizeMatchesFiniteDifferences", &T::LinearizeMatchesFiniteDifferences},
      {"FramePositionJacobianMatchesFiniteDifferences", &T::FramePositionJacobianMatchesFiniteDifferences},
      {"DifferenceJacobianMatchesFiniteDifferences", &T::DifferenceJacobianMatchesFiniteDifferences},
      {"AReusedWorkspaceGivesTheResultsOfAFreshOne", &T::AReusedWorkspaceGivesTheResultsOfAFreshOne},
      {"StepAndLinearizeDoNotAllocate", &T::StepAndLinearizeDoNotAllocate},
  };
  return list;
}

}  // namespace

std::vector<std::string> dynamics_conformance_checks() {
  std::vector<std::string> names;
  for (const Check& c : checks()) names.emplace_back(c.name);
  return names;
}

int register_dynamics_conformance(const std::string& prefix, DynamicsConformanceConfig config,
                                  const DynamicsSdkPaths& sdk) {
  if (config.plugin.empty()) throw std::invalid_argument("register_dynamics_conformance: config.plugin is empty");
  if (config.samples < 2) throw std::invalid_argument("register_dynamics_conformance: config.samples must be >= 2");
  if (config.sdk_plugin_dir.empty()) config.sdk_plugin_dir = sdk.plugin_dir;
  if (config.config_dir.empty()) config.config_dir = sdk.config_dir;
  const std::string suite = prefix + "/DynamicsConformance";
  const std::string value = "plugin: " + config.plugin + ", params: " + config.params;
  int count = 0;
  for (const Check& c : checks()) {
    ::testing::RegisterTest(suite.c_str(), c.name, nullptr, value.c_str(), __FILE__, __LINE__,
                            [config, name = std::string(c.name), body = c.body]() -> DynamicsConformanceTest* {
                              return new DynamicsConformanceTest(config, name, body);
                            });
    ++count;
  }
  return count;
}

}  // namespace osprey::conformance
