// The dynamics-model conformance suite: the GoogleTest checks every dynamics-model plugin (family
// 'dynamics_model', osprey/families/dynamics_model.hpp) must pass, shipped with the SDK as
// osprey::dynamics_conformance.
//
//   #include <osprey/testing/dynamics_conformance.hpp>
//   OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(MyModel, {.plugin = "my_model",
//                                                     .params = "{length: 0.5}",
//                                                     .plugin_path = {MY_PLUGIN_DIR}});
//
// links the suite into a test executable (with GTest::gtest_main): every check becomes a test
// MyModel/DynamicsConformance.<Check>. The suite creates the model by name through the plugin
// loader, as a graph does, and compares it with itself: its exact Jacobians with central
// differences of its own step, frame poses and lift (osprey/testing/central_difference.hpp), its
// integrate with its difference, and counts heap allocations in its hot paths. What each check
// asserts: docs/dynamics_models.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace osprey::conformance {

/// Where the suite finds the SDK's plugins; OSPREY_DYNAMICS_CONFORMANCE_SDK gives the ones of the
/// SDK the test executable is built against (the osprey::dynamics_conformance target carries them
/// as compile definitions: the installed, relocatable prefix; in-tree, the build tree).
struct DynamicsSdkPaths {
  std::filesystem::path plugin_dir;
  std::filesystem::path config_dir;  ///< osprey's configs/ (models/): for params naming a model file
};

/// What to test. Members are in designated-initializer order; only `plugin` is required.
struct DynamicsConformanceConfig {
  std::string plugin;  ///< the dynamics-model plugin's name (libosprey_<plugin>.so)
  /// Its parameters, a YAML map; "${config_dir}" in it stands for the SDK's configs directory, e.g.
  /// "{model: ${config_dir}/models/quadrotor.yaml}".
  std::string params = "{}";
  /// Number of sampled (state, control) pairs per check; the samples are the same in every run.
  int samples = 4;
  std::uint32_t seed = 1;
  double dt = 0.01;  ///< time step of step() and linearize() [s]
  /// Samples: the neutral state moved by a tangent vector with entries in [-spread, spread];
  /// controls uniform within the bounds (within [-1, 1] where a bound is infinite).
  double state_spread = 0.5;
  /// Exact derivatives (linearize, frame_position_jacobian, difference_jacobian) against central
  /// differences with step `finite_difference_step` (controls: step * max(1, |u_j|)): every entry
  /// within derivative_tolerance * max(1, largest entry of the finite-difference matrix).
  double derivative_tolerance = 1e-6;
  double finite_difference_step = 1e-6;
  /// integrate / difference round trips, relative to max(1, |dx|).
  double round_trip_tolerance = 1e-9;
  /// The number of heap allocations so far in this process, for the check that step, linearize
  /// and the kinematics do not allocate: the test executable provides it by replacing the global
  /// operator new (see docs/dynamics_models.md). Without one that check is skipped, saying why:
  /// a library cannot replace operator new for its users, and sanitizers own it.
  long (*allocation_count)() = nullptr;
  /// Searched first for plugins: where the model under test is built. Then sdk_plugin_dir, then
  /// $OSPREY_PLUGIN_PATH and the host's default directories.
  std::vector<std::filesystem::path> plugin_path = {};
  std::filesystem::path sdk_plugin_dir = {};  ///< empty: the SDK's
  std::filesystem::path config_dir = {};      ///< what ${config_dir} stands for; empty: the SDK's
};

/// Registers the suite's tests as `<prefix>/DynamicsConformance.<Check>` (call before
/// RUN_ALL_TESTS, e.g. from a static initializer). Empty SDK directories in `config` are taken
/// from `sdk` (pass OSPREY_DYNAMICS_CONFORMANCE_SDK). Returns the number of tests registered.
int register_dynamics_conformance(const std::string& prefix, DynamicsConformanceConfig config,
                                  const DynamicsSdkPaths& sdk = {});

/// The names of the checks, in registration order.
std::vector<std::string> dynamics_conformance_checks();

}  // namespace osprey::conformance

// A macro, not an inline function: it expands in the test's own translation unit, with the paths
// of the SDK that test is built against.
#if defined(OSPREY_DYNAMICS_CONFORMANCE_PLUGIN_DIR) && defined(OSPREY_DYNAMICS_CONFORMANCE_CONFIG_DIR)
#define OSPREY_DYNAMICS_CONFORMANCE_SDK                                            \
  (::osprey::conformance::DynamicsSdkPaths{OSPREY_DYNAMICS_CONFORMANCE_PLUGIN_DIR, \
                                           OSPREY_DYNAMICS_CONFORMANCE_CONFIG_DIR})
#else
#define OSPREY_DYNAMICS_CONFORMANCE_SDK (::osprey::conformance::DynamicsSdkPaths{})
#endif

/// OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(Prefix, {.plugin = "name", ...}): registers the suite
/// for one model configuration at static initialization. Prefix must be a valid identifier.
#define OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(Prefix, ...)                          \
  [[maybe_unused]] static const int osprey_dynamics_conformance_registered_##Prefix = \
      ::osprey::conformance::register_dynamics_conformance(                           \
          #Prefix, ::osprey::conformance::DynamicsConformanceConfig __VA_ARGS__, OSPREY_DYNAMICS_CONFORMANCE_SDK)
