// Cost terms of optimal control problems, in least-squares form (paper §III-A, (11)-(12)).
//
// Every cost term is 1/2 |r(x, u)|^2 with a residual r in R^nr, so that both solver families use
// the same description: Stagewise Newton / DDP takes the gradient Rx^T r and the Gauss-Newton
// Hessian Rx^T Rx (paper (17)-(18)), Gauss-Newton shooting stacks the residuals into h(xi)
// (§III-C). Weighted tracking, velocity-only costs, tip-position targets and soft constraints
// (penalties max(0, g)) are all residuals.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "osprey/families/dynamics_model.hpp"

namespace osprey {

/// Workspace of one Residual at one stage: value and Jacobians, sized by Residual::create_data.
class ResidualData {
 public:
  virtual ~ResidualData() = default;
  Eigen::VectorXd r;   ///< nr
  Eigen::MatrixXd Rx;  ///< nr x ndx, in trivialized coordinates (paper §III-D)
  Eigen::MatrixXd Ru;  ///< nr x nu (zero for terms that do not depend on u)
};

class Residual {
 public:
  virtual ~Residual() = default;

  /// Number of residual components nr.
  virtual int size() const = 0;
  /// True if r depends on u (such terms are skipped at the terminal stage).
  virtual bool uses_control() const = 0;
  /// A short name for statistics ("state", "tip_position", ...).
  virtual std::string name() const = 0;

  virtual std::unique_ptr<ResidualData> create_data(const DynamicsModel& model) const {
    auto d = std::make_unique<ResidualData>();
    d->r.setZero(size());
    d->Rx.setZero(size(), model.ndx());
    d->Ru.setZero(size(), model.nu());
    return d;
  }
  /// r(x, u) into data.r. At the terminal stage u has size 0.
  virtual void calc(const DynamicsModel& model, DynamicsData& model_data, const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& u, ResidualData& data) const = 0;
  /// r, Rx and Ru into data. Must not allocate.
  virtual void calc_diff(const DynamicsModel& model, DynamicsData& model_data,
                         const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                         ResidualData& data) const = 0;
};

/// A residual applied at stages first_stage..last_stage (inclusive; stage N is terminal).
struct CostTerm {
  std::shared_ptr<const Residual> residual;
  int first_stage = 0;
  int last_stage = 0;
};

}  // namespace osprey
