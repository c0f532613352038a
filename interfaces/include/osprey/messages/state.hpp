// Full state of a floating-base multibody system (aerial manipulator) in osprey's flat layout.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// The state vector of osprey::DynamicsModel for floating-base models
/// (osprey/families/dynamics_model.hpp), paper §II:
///   x = (p[3], quaternion (w, x, y, z)[4], r[n], omega[3], nu[3], r_dot[n]),  size 13 + 2n,
/// with (p, quaternion) the pose of the base link frame in the world (quaternion unit, w >= 0),
/// r the joint positions in the model's order, and V = (omega, nu) the body-fixed angular and
/// linear velocity of the base link frame at its origin, in base link axes. n = (size - 13) / 2.
/// `stamp` is the time the state was valid. `valid` is false when an estimator's output is stale
/// (no fresh measurement within its timeout): consumers must not act on it.
struct MultibodyState {
  static constexpr std::string_view kTypeName = "osprey.msg.MultibodyState";
  Time stamp = 0;
  Eigen::VectorXd x;
  bool valid = true;

  OSPREY_FIELDS(x, valid)
};

/// A reference trajectory over the multibody state: states x_0..x_N (each nx values in the flat
/// layout above, stacked) and controls u_0..u_{N-1} (each nu values, u = (rotor speeds squared
/// ..., joint torques ...)), stage k valid at start + k dt. A new reference replaces the previous
/// one from its start on; after the last state a consumer holds x_N (at rest) with u_{N-1}. A
/// plan may end still braking, so planners follow it with a hover reference (nmpc does).
struct ReferenceTrajectory {
  static constexpr std::string_view kTypeName = "osprey.msg.ReferenceTrajectory";
  Time stamp = 0;
  Time start = 0;   ///< executor time of stage 0
  double dt = 0.0;  ///< stage spacing [s]
  std::int64_t nx = 0;
  std::int64_t nu = 0;
  std::int64_t sequence = 0;  ///< increments with every new reference of a planner
  Eigen::VectorXd states;     ///< (N + 1) nx
  Eigen::VectorXd controls;   ///< N nu

  /// Number of stages N (0 if empty or inconsistent).
  std::int64_t horizon() const {
    if (nx <= 0 || nu <= 0 || states.size() % nx != 0 || states.size() / nx < 2) return 0;
    const std::int64_t N = states.size() / nx - 1;
    return controls.size() == N * nu ? N : 0;
  }

  OSPREY_FIELDS(start, dt, nx, nu, sequence, states, controls)
};

}  // namespace osprey::msg
