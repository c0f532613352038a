// The parts of a problem file that need the model (problem_file.cpp reads the rest): states,
// weights, controls, stage times and frames written in the file, and the cost entries built from
// them (problem_costs.cpp). Private to framework/src/ocp.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "osprey/families/dynamics_model.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/value.hpp"

namespace osprey::ocp::detail {

/// A list of exactly `size` finite numbers, or (with allow_scalar) one number for all of them.
/// `layout` names the entries in messages ("x y z").
Eigen::VectorXd numbers(const Value& v, Eigen::Index size, const std::string& what, bool allow_scalar,
                        const std::string& layout = "");
/// numbers() with every entry >= 0, one number allowed.
Eigen::VectorXd nonnegative_numbers(const Value& v, Eigen::Index size, const std::string& what,
                                    const std::string& layout = "");

/// Reads the model-dependent values of one problem file.
class ProblemBuilder {
 public:
  /// `model_name` names the model plugin in messages; x0 is set later (set_initial_state).
  ProblemBuilder(const DynamicsModel& model, std::string model_name, int horizon, double dt);

  const DynamicsModel& model() const { return model_; }
  int horizon() const { return N_; }
  double dt() const { return dt_; }
  /// Joints of a floating-base model (0 otherwise).
  int joints() const { return n_; }
  const Eigen::VectorXd& x0() const { return x0_; }
  void set_initial_state(Eigen::VectorXd x0) { x0_ = std::move(x0); }

  /// Hover controls at x0, computed once on first use; `where` locates the error when there are none.
  const Eigen::VectorXd& hover_at_x0(const SourceLocation& where);
  /// Hover controls at x0 if they exist (computed if not yet tried), else empty.
  Eigen::VectorXd hover_if_any();

  /// A state written readably (floating base) or as x: [...]; missing parts from the neutral state.
  Eigen::VectorXd state(const Value& v, const std::string& what) const;
  /// State weights (ndx, tangent order (omega, nu, r, ...)): one number, ndx numbers or a map of groups.
  Eigen::VectorXd state_weights(const Value& v, const std::string& what) const;
  /// Control weights: one number, nu numbers or {rotors, joint_torques}.
  Eigen::VectorXd control_weights(const Value& v, const std::string& what) const;
  /// 'hover' or nu numbers.
  Eigen::VectorXd controls(const Value& v, const std::string& what);
  /// The stage nearest to a time in seconds within the horizon.
  int stage_at_time(const Value& v, const std::string& what) const;
  /// A frame of the model by name.
  int frame(const Value& v, const std::string& what) const;

 private:
  Eigen::VectorXd named_state(const Value& v, const std::string& what) const;

  const DynamicsModel& model_;
  std::string model_name_;
  int N_ = 0;
  double dt_ = 0.0;
  int n_ = 0;
  Eigen::VectorXd neutral_;
  Eigen::VectorXd x0_;
  bool hover_tried_ = false;
  Eigen::VectorXd hover_;
  std::string hover_error_;
};

/// The keys a cost entry of `type` may have.
std::vector<std::string> cost_keys(const std::string& type);
/// One entry of `costs:` (costs[index]); `label` gets its name (its `name:` or its type).
CostTerm parse_cost(const Value& c, std::size_t index, ProblemBuilder& b, std::string& label);

}  // namespace osprey::ocp::detail
