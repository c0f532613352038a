// Multibody dynamics benchmarks on the framework Model directly (no graph, no plugin): the
// semi-implicit step of paper (5)-(7) and its linearization (15), exact and by finite differences.
// What each measures and its target: bench/README.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../tests/support/paths.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"

#ifndef OSPREY_SOURCE_DIR
#error "OSPREY_SOURCE_DIR must be defined by the build (the source tree holding configs/models/)"
#endif

namespace {
namespace fs = std::filesystem;
namespace mb = osprey::multibody;

constexpr double kDt = 0.01;  // [s], the NMPC step of the paper's experiments
constexpr int kStates = 64;   // distinct states cycled through, so no branch pattern is learnt
constexpr unsigned kSeed = 20240607;

using osprey::test::source_dir;

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// A model and a fixed set of random states near hover (small tilt and rates, joints anywhere in
/// their limits) with the hover controls of each joint configuration plus a small perturbation.
struct Workload {
  explicit Workload(const std::string& name)
      : model(mb::load_model(source_dir() / "configs" / "models" / (name + ".yaml"))), data(model.create_data()) {
    std::mt19937 rng(kSeed);
    const int n = model.num_joints(), nrot = model.num_rotors();
    for (int s = 0; s < kStates; ++s) {
      mb::State x = model.neutral_state();
      x.g.R = osprey::geometry::so3_exp(
          Eigen::Vector3d(uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2), uniform(rng, -3.1, 3.1)));
      x.g.p = Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, 0.5, 2));
      for (int j = 0; j < n; ++j) {
        const double lo = std::max(model.joint_lower_limit()[j], -3.0);
        const double hi = std::min(model.joint_upper_limit()[j], 3.0);
        x.r[j] = uniform(rng, lo, hi);
      }
      for (int k = 0; k < 3; ++k) x.v[k] = uniform(rng, -0.5, 0.5);      // body rates [rad/s]
      for (int k = 3; k < 6; ++k) x.v[k] = uniform(rng, -1.0, 1.0);      // body velocity [m/s]
      for (int j = 0; j < n; ++j) x.v[6 + j] = uniform(rng, -1.0, 1.0);  // joint rates [rad/s]
      Eigen::VectorXd u = model.hover_controls(data, x.r);
      for (int i = 0; i < nrot; ++i) u[i] *= uniform(rng, 0.9, 1.1);
      for (int j = 0; j < n; ++j) u[nrot + j] += uniform(rng, -0.1, 0.1);
      u = u.cwiseMax(model.control_lower_bound()).cwiseMin(model.control_upper_bound());
      states.push_back(x);
      controls.push_back(u);
    }
  }
  mb::Model model;
  mb::Data data;
  std::vector<mb::State> states;
  std::vector<Eigen::VectorXd> controls;
};

void dynamics_step(benchmark::State& state, const std::string& name) {
  try {
    Workload w(name);
    mb::State next = w.model.neutral_state();
    std::size_t k = 0;
    for (auto _ : state) {
      w.model.step(w.data, w.states[k], w.controls[k], kDt, next);
      benchmark::DoNotOptimize(next.v.data());
      benchmark::ClobberMemory();
      k = (k + 1) % w.states.size();
    }
    if (!next.v.allFinite()) state.SkipWithError("non-finite step");
    state.SetItemsProcessed(state.iterations());
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

void linearize(benchmark::State& state, const std::string& name, bool exact) {
  try {
    Workload w(name);
    const int ndx = w.model.num_tangent(), nu = w.model.num_controls();
    Eigen::MatrixXd A(ndx, ndx), B(ndx, nu);
    std::size_t k = 0;
    for (auto _ : state) {
      if (exact) {
        w.model.linearize(w.data, w.states[k], w.controls[k], kDt, A, B);
      } else {
        w.model.linearize_finite_differences(w.data, w.states[k], w.controls[k], kDt, A, B);
      }
      benchmark::DoNotOptimize(A.data());
      benchmark::DoNotOptimize(B.data());
      benchmark::ClobberMemory();
      k = (k + 1) % w.states.size();
    }
    if (!A.allFinite() || !B.allFinite()) state.SkipWithError("non-finite Jacobians");
    state.SetItemsProcessed(state.iterations());
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

[[maybe_unused]] const bool kRegistered = [] {
  const std::vector<std::string> models = {"quadrotor_arm", "quadrotor", "hexarotor_arm"};
  for (const std::string& name : models) {
    benchmark::RegisterBenchmark(("BM_DynamicsStep/" + name).c_str(), [name](benchmark::State& s) {
      dynamics_step(s, name);
    })->Unit(benchmark::kNanosecond);
  }
  for (const std::string& name : models) {
    benchmark::RegisterBenchmark(("BM_Linearize/exact/" + name).c_str(), [name](benchmark::State& s) {
      linearize(s, name, true);
    })->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("BM_Linearize/finite_difference/quadrotor_arm", [](benchmark::State& s) {
    linearize(s, "quadrotor_arm", false);
  })->Unit(benchmark::kMicrosecond);
  return true;
}();

}  // namespace
