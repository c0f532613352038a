#include "goal_problem.hpp"

#include "osprey/format.hpp"
#include "osprey/ocp/hover.hpp"
#include "osprey/state_view.hpp"
#include "osprey/value.hpp"

namespace osprey::nmpc {

std::vector<std::string> GoalTerms::overrides(const msg::ManipulationGoal& g, const Eigen::VectorXd& x,
                                              bool with_joints) const {
  using msg::ManipulationGoal;
  std::vector<std::string> out;
  const ConstStateView s(x);
  out.push_back("duration=" + format_exact(g.duration_s));
  out.push_back("costs." + reach_term + ".target=" + format_exact_list(g.target));
  if (g.holding && payload_mass > 0.0) out.push_back("model.params.payload_mass=" + format_exact(payload_mass));
  if (!above_term.empty()) {
    // Approaching an object: above it; carrying and base goals: the ground term alone.
    const double height = g.kind == ManipulationGoal::kTip && !g.holding ? g.target.z() + above_m : 0.0;
    out.push_back("costs." + above_term + ".height=" + format_exact(height));
  }
  if (g.kind == ManipulationGoal::kBase) {
    out.push_back("costs." + reach_term + ".type=frame_position");
    out.push_back("costs." + reach_term + ".frame=" + base_frame);
  }
  // The template's start (and so its hover guess): the estimated position and joints, level,
  // with the estimated heading. problem.x0 gets the full estimate afterwards.
  out.push_back("initial_state.position=" + format_exact_list(s.position()));
  const Eigen::Vector4d level = ocp::level_quaternion(x);
  out.push_back("initial_state.quaternion=" + format_exact_list(level));
  if (with_joints && s.num_joints() > 0) out.push_back("initial_state.joints=" + format_exact_list(s.joints()));
  return out;
}

void GoalTerms::check(const ocp::LoadedProblem& problem) const {
  const auto has_cost = [&](const std::string& name) {
    for (const std::string& c : problem.cost_names)
      if (c == name) return true;
    return false;
  };
  if (!has_cost(reach_term)) throw InputError(problem_file + ": no cost named '" + reach_term + "' (param reach_term)");
  if (!above_term.empty() && !has_cost(above_term))
    throw InputError(problem_file + ": no cost named '" + above_term + "' (param above_term)");
  if (problem.model->frame_index(base_frame) < 0)
    throw InputError(problem_file + ": the model has no frame '" + base_frame + "' (param base_frame)");
}

}  // namespace osprey::nmpc
