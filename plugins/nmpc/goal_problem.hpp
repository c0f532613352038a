// The NMPC's problem template turned into the problem of one goal: the overrides that retarget
// its reach term, set its duration and start, and for base goals aim the base frame instead of the
// tip (docs/problems.md: the template's costs are named, so that goals can address them).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "osprey/messages/planning.hpp"
#include "osprey/ocp/problem_file.hpp"

namespace osprey::nmpc {

/// The template's terms that goals address, and how.
struct GoalTerms {
  std::string problem_file;   ///< the template (for the errors)
  std::string reach_term;     ///< tip_position cost the goals retarget
  std::string above_term;     ///< ground_clearance cost on the base raised for tip goals (empty: none)
  std::string base_frame;     ///< frame that base goals bring to the target
  double above_m = 0.05;      ///< tip goals: the base this far above the target [m]
  double payload_mass = 0.0;  ///< carried at the tip while a goal holds the object [kg]

  /// The overrides of goal `g` from the estimated state `x` (flat, floating base): target, duration,
  /// payload, clearance, the base frame for base goals, and the start (x's position and joints,
  /// level at x's heading). `with_joints`: the template's model has joints to set.
  std::vector<std::string> overrides(const msg::ManipulationGoal& g, const Eigen::VectorXd& x, bool with_joints) const;

  /// Throws InputError when the template lacks a term or frame the goals need.
  void check(const ocp::LoadedProblem& problem) const;
};

}  // namespace osprey::nmpc
