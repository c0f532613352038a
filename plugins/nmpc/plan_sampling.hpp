// Reading a solved plan at other times than its stages: the state between two stages (along the
// model's manifold), the plan resampled on a new grid for a warm start, and the statistics of the
// solve times.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/time.hpp"

namespace osprey::nmpc {

/// A plan: the solver's trajectory, stage k valid at start + k dt.
struct Plan {
  const Trajectory& trajectory;
  Time start = 0;
  double dt = 0.0;
};

/// The plan's state at t into `out` (nx), interpolated between its stages along the model's
/// manifold, clamped to its ends; `tangent` is a workspace. False when the plan is empty or the
/// result not finite.
bool plan_state_at(const DynamicsModel& model, const Plan& plan, Time t, Eigen::VectorXd& tangent,
                   Eigen::VectorXd& out);

/// The plan's u and x resampled at t + k dt, k = 0..N (linear in u, nearest stage in x: the
/// solvers roll the states out again from x0 anyway).
void resample(const Plan& plan, Time t, double dt, Trajectory& out);

/// The q-quantile of `v` (linear between order statistics); 0 when empty.
double percentile(std::vector<double> v, double q);

}  // namespace osprey::nmpc
