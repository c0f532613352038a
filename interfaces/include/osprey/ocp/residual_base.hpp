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

/// Where Residual::add_gauss_newton accumulates one stage's cost derivatives (paper (17)-(18)).
/// Views into the caller's buffers; tangent vectors ordered (omega, nu, r, ...) as in
/// dynamics_model.hpp. Only the lower triangles of lxx and luu are read back (the caller mirrors
/// them), so a residual may add just those.
struct GaussNewtonTerms {
  Eigen::Ref<Eigen::VectorXd> lx;   ///< ndx: += Rx^T r
  Eigen::Ref<Eigen::VectorXd> lu;   ///< nu: += Ru^T r
  Eigen::Ref<Eigen::MatrixXd> lxx;  ///< ndx x ndx: += Rx^T Rx (lower triangle)
  Eigen::Ref<Eigen::MatrixXd> luu;  ///< nu x nu: += Ru^T Ru (lower triangle)
  Eigen::Ref<Eigen::MatrixXd> lux;  ///< nu x ndx: += Ru^T Rx
};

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
  /// Adds this term's gradient and Gauss-Newton Hessian (paper (17)-(18)) at the r, Rx, Ru that
  /// calc_diff just left in `data`:
  ///   lx += Rx^T r,  lxx += Rx^T Rx,  and if `with_control`:  lu += Ru^T r,  luu += Ru^T Ru,  lux += Ru^T Rx
  /// (with_control is false at the terminal stage and for terms that do not use u). Only the lower
  /// triangles of lxx and luu count. Must not allocate. The default forms the dense products;
  /// residuals whose Jacobians have structure (identity blocks, a few non-zero columns, diagonal
  /// weights) override it with the same sums restricted to the non-zero entries.
  virtual void add_gauss_newton(const ResidualData& data, bool with_control, GaussNewtonTerms& out) const {
    out.lx.noalias() += data.Rx.transpose() * data.r;
    out.lxx.noalias() += data.Rx.transpose() * data.Rx;
    if (!with_control) return;
    out.lu.noalias() += data.Ru.transpose() * data.r;
    out.luu.noalias() += data.Ru.transpose() * data.Ru;
    out.lux.noalias() += data.Ru.transpose() * data.Rx;
  }
};

/// A residual applied at stages first_stage..last_stage (inclusive; stage N is terminal).
struct CostTerm {
  std::shared_ptr<const Residual> residual;
  int first_stage = 0;
  int last_stage = 0;
};

}  // namespace osprey
