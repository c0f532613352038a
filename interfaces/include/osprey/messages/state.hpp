// Full state of the aerial manipulator and reference trajectories over it.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "osprey/time.hpp"

namespace osprey::msg {

/// The multibody state in the flat convention of DynamicsModel (osprey/families/dynamics_model.hpp):
/// x = (p [3], quaternion (w, x, y, z) [4], r [n], omega [3], nu [3], r_dot [n]) with p and the
/// quaternion the base link pose in the world, omega and nu its body-fixed angular and linear
/// velocity (the paper's V), r the joint angles. `valid` is false when an estimator's output is
/// stale (no fresh measurement within its timeout): consumers must not act on it.
struct MultibodyState {
  static constexpr std::string_view kTypeName = "osprey.msg.MultibodyState";
  Time stamp = 0;
  std::vector<double> x;
  bool valid = true;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("x", m.x);
    v("valid", m.valid);
  }
};

/// A reference trajectory over the multibody state: states x_0..x_N (each nx values in the flat
/// convention above, stacked) and controls u_0..u_{N-1} (each nu values, u = (rotor speeds
/// squared ..., joint torques ...)), stage k valid at start + k dt. A new reference replaces the
/// previous one from its start on; after the last state the reference holds x_N with u_{N-1}.
struct ReferenceTrajectory {
  static constexpr std::string_view kTypeName = "osprey.msg.ReferenceTrajectory";
  Time stamp = 0;
  Time start = 0;      ///< executor time of stage 0
  double dt = 0.0;     ///< stage spacing [s]
  std::int64_t nx = 0;
  std::int64_t nu = 0;
  std::vector<double> states;    ///< (N + 1) nx
  std::vector<double> controls;  ///< N nu
  std::int64_t sequence = 0;     ///< increments with every new reference

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("start", m.start);
    v("dt", m.dt);
    v("nx", m.nx);
    v("nu", m.nu);
    v("sequence", m.sequence);
    v("states", m.states);
    v("controls", m.controls);
  }
};

}  // namespace osprey::msg
