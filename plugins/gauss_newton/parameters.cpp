// gauss_newton's descriptor (its parameter schema) and configuration.
#include <string>

#include "gauss_newton.hpp"
#include "osprey/plugin.hpp"

namespace osprey::gauss_newton {

PluginDescriptor GaussNewton::describe() {
  using osprey::ParamSpec;
  osprey::PluginDescriptor d;
  d.name = "gauss_newton";
  d.version = "1.0.0";
  d.description =
      "Gauss-Newton shooting (paper §III-C): controls or B-spline knots as decision vector, Levenberg-Marquardt "
      "damping, backtracking line search, projected steps for the control bounds";
  d.params = {
      ParamSpec::string("parametrization", "controls")
          .one_of({"controls", "bspline"})
          .describe("decision vector: the controls u_0..u_{N-1}, or the knots of a clamped uniform B-spline"),
      ParamSpec::string("stabilization", "auto")
          .one_of({"auto", "lqr", "none"})
          .describe(
              "trial rollouts: 'lqr' closes a feedback loop around the current trajectory (LQR gains of the cost's "
              "Gauss-Newton model; controls parametrization only), 'none' is open-loop single shooting, 'auto' = "
              "lqr for controls, none for bspline"),
      ParamSpec::integer("degree", 3).range(1, 7).describe("B-spline degree p (bspline only)"),
      ParamSpec::integer("knots", 10)
          .range(2, 10000)
          .describe("number l of B-spline knots (control points), p + 1 <= l <= N (bspline only)"),
      ParamSpec::integer("max_decision_size", 600)
          .range(1, 100000)
          .describe(
              "largest decision vector (N nu or l nu) accepted; the dense Cholesky costs O(size^3) per iteration"),
      ParamSpec::real("initial_damping", 1e-4)
          .range(0, 1e12)
          .describe("initial Levenberg-Marquardt damping mu, relative to diag(J^T J)"),
      ParamSpec::real("min_damping", 1e-12).range(0, 1e12).describe("lower limit of mu after a successful step"),
      ParamSpec::real("max_damping", 1e12)
          .range(1e-6, 1e300)
          .describe("upper limit of mu: no decrease found below it ends the solve"),
      ParamSpec::integer("max_line_search_steps", 10)
          .range(0, 60)
          .describe("backtracking halvings of the projected step before the damping is raised"),
      ParamSpec::real("armijo", 1e-4)
          .range(0, 0.5)
          .describe(
              "sufficient decrease: accept when the actual decrease >= armijo * the Gauss-Newton predicted decrease"),
      ParamSpec::real("gradient_tolerance", 1e-9)
          .range(0, 1e300)
          .describe("converged when the max-norm of the projected gradient J^T h is at most this"),
      ParamSpec::real("cost_tolerance", 1e-10)
          .range(0, 1)
          .describe("converged when an accepted full step changes the cost by at most this fraction (actual and "
                    "predicted)"),
  };
  return d;
}

void GaussNewton::DoConfigure(const Params& p) {
  s_.parametrization = p.get_string("parametrization") == "bspline" ? ControlParametrization::Kind::BSpline
                                                                    : ControlParametrization::Kind::Controls;
  const std::string stabilization = p.get_string("stabilization");
  if (stabilization == "lqr" && s_.parametrization == ControlParametrization::Kind::BSpline)
    throw osprey::InputError(p.where("stabilization"),
                             "stabilization 'lqr' needs parametrization 'controls' (a feedback would leave the "
                             "B-spline's control space); use 'none' or 'auto'");
  s_.stabilize = stabilization == "lqr" ||
                 (stabilization == "auto" && s_.parametrization == ControlParametrization::Kind::Controls);
  s_.degree = static_cast<int>(p.get_int("degree"));
  s_.knots = static_cast<int>(p.get_int("knots"));
  s_.max_decision_size = static_cast<int>(p.get_int("max_decision_size"));
  s_.initial_damping = p.get_double("initial_damping");
  s_.min_damping = p.get_double("min_damping");
  s_.max_damping = p.get_double("max_damping");
  s_.max_line_search_steps = static_cast<int>(p.get_int("max_line_search_steps"));
  s_.armijo = p.get_double("armijo");
  s_.gradient_tolerance = p.get_double("gradient_tolerance");
  s_.cost_tolerance = p.get_double("cost_tolerance");
  if (s_.parametrization == ControlParametrization::Kind::BSpline && s_.knots < s_.degree + 1)
    throw osprey::InputError(p.where("knots"), "a B-spline of degree " + std::to_string(s_.degree) +
                                                   " needs at least " + std::to_string(s_.degree + 1) + " knots, got " +
                                                   std::to_string(s_.knots));
  if (s_.min_damping > s_.max_damping)
    throw osprey::InputError(p.where("min_damping"), "min_damping exceeds max_damping");
}

}  // namespace osprey::gauss_newton
