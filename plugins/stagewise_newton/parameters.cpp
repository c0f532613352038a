// stagewise_newton's descriptor (its parameter schema) and configuration.
#include <string>

#include "osprey/plugin.hpp"
#include "stagewise_newton.hpp"

namespace osprey::stagewise_newton {

PluginDescriptor StagewiseNewton::describe() {
  PluginDescriptor d;
  d.name = "stagewise_newton";
  d.version = "1.0.0";
  d.description =
      "Box-constrained DDP / Stagewise Newton (paper §III-D): Gauss-Newton Riccati sweep on trivialized "
      "linearizations, a projected-Newton box QP per stage for the control bounds, Levenberg-Marquardt "
      "regularization and a backtracking line search on the expected decrease";
  const Settings s;
  d.params = {
      ParamSpec::real("gradient_tolerance", s.gradient_tolerance)
          .range(0, 1e10)
          .describe("converged when the scaled gradient norm sqrt(sum over stages and free controls of "
                    "Qu_j^2 / Quu_jj) is at most this [sqrt(cost)]: the Q-function gradient of every control "
                    "divided by the square root of its curvature, so rotor speeds squared and joint torques "
                    "weigh alike; controls held at a bound by the gradient are left out"),
      ParamSpec::real("cost_tolerance", s.cost_tolerance)
          .range(0, 1)
          .describe("converged when an accepted step (or, after a failed line search, the predicted step) "
                    "changes the cost by at most this fraction of it"),
      ParamSpec::real("regularization_initial", s.regularization_initial)
          .range(1e-20, 1e20)
          .describe("first Levenberg-Marquardt regularization mu: Quu + mu diag(Quu) (diagonal scaling keeps it "
                    "meaningful for rotor speeds squared and joint torques alike); later solves continue from the "
                    "last value"),
      ParamSpec::real("regularization_min", s.regularization_min).range(1e-20, 1e20).describe("lower limit of mu"),
      ParamSpec::real("regularization_max", s.regularization_max)
          .range(1e-20, 1e20)
          .describe("mu beyond this ends the solve as diverged"),
      ParamSpec::real("regularization_increase", s.regularization_increase)
          .range(1.01, 1e6)
          .describe("mu is multiplied by this when Quu is not positive definite or the line search fails"),
      ParamSpec::real("regularization_decrease", s.regularization_decrease)
          .range(1.01, 1e6)
          .describe("mu is divided by this after an accepted step"),
      ParamSpec::real("line_search_min_step", s.line_search_min_step)
          .range(1e-16, 1)
          .describe("smallest step alpha tried by the backtracking line search (alpha = 1, 1/2, 1/4, ...)"),
      ParamSpec::real("line_search_acceptance", s.line_search_acceptance)
          .range(0, 0.99)
          .describe("a step is accepted when the actual decrease is at least this fraction of the decrease "
                    "the quadratic model predicts (and the cost decreases)"),
      ParamSpec::integer("line_search_max_steps", s.line_search_max_steps)
          .range(0, 60)
          .describe("most halvings of alpha per iteration"),
      ParamSpec::boolean("stabilized_start", s.stabilized_start)
          .describe("roll the initial controls out through a stabilizing feedback around the warm start's states "
                    "(or x0 at rest) and keep it when it beats the open-loop rollout (MPC from a state off the plan)"),
      ParamSpec::boolean("verbose", s.verbose)
          .describe("log every iteration through the context logger at debug level"),
  };
  return d;
}

void StagewiseNewton::DoConfigure(const Params& p) {
  settings_.gradient_tolerance = p.get_double("gradient_tolerance");
  settings_.cost_tolerance = p.get_double("cost_tolerance");
  settings_.regularization_initial = p.get_double("regularization_initial");
  settings_.regularization_min = p.get_double("regularization_min");
  settings_.regularization_max = p.get_double("regularization_max");
  settings_.regularization_increase = p.get_double("regularization_increase");
  settings_.regularization_decrease = p.get_double("regularization_decrease");
  settings_.line_search_min_step = p.get_double("line_search_min_step");
  settings_.line_search_acceptance = p.get_double("line_search_acceptance");
  settings_.line_search_max_steps = static_cast<int>(p.get_int("line_search_max_steps"));
  settings_.verbose = p.get_bool("verbose");
  settings_.stabilized_start = p.get_bool("stabilized_start");
  if (settings_.regularization_min > settings_.regularization_max)
    throw InputError(p.where("regularization_min"),
                     "regularization_min (" + std::to_string(settings_.regularization_min) +
                         ") must not exceed regularization_max (" + std::to_string(settings_.regularization_max) + ")");
  if (settings_.regularization_initial < settings_.regularization_min ||
      settings_.regularization_initial > settings_.regularization_max)
    throw InputError(p.where("regularization_initial"),
                     "regularization_initial must lie within [regularization_min, regularization_max]");
  regularization_ = settings_.regularization_initial;
}

}  // namespace osprey::stagewise_newton
