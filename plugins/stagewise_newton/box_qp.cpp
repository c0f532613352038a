#include "box_qp.hpp"

#include <algorithm>
#include <cmath>

#include "osprey/ocp/llt.hpp"

namespace osprey::stagewise_newton {

namespace {
// Projected Newton settings, as in Tassa et al. 2014. The QP has nu (~6) variables and is
// warm-started from the previous iteration's step, so a few iterations are the norm.
constexpr int kMaxIterations = 50;
constexpr double kArmijo = 0.1;  // accept a projected step decreasing >= 10% of the linear model
constexpr double kBacktrack = 0.5;
constexpr double kMinStep = 1e-20;
constexpr double kMinRelativeImprovement = 1e-14;
}  // namespace

void BoxQp::resize(int n, int gain_columns) {
  n_ = n;
  gain_transposed_.setZero(gain_columns, n);
  clamped_.assign(static_cast<std::size_t>(n), 0);
  factorized_clamped_.assign(static_cast<std::size_t>(n), 0);
  gradient_.setZero(n);
  search_.setZero(n);
  trial_.setZero(n);
  work_.setZero(n);
  inverse_diagonal_.setZero(n);
  reduced_.setZero(n, n);
  ocp::size_llt(llt_, n);
  factorized_ = false;
  num_free_ = n;
  iterations_ = 0;
}

double BoxQp::objective(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& x) {
  work_.noalias() = H * x;
  return 0.5 * x.dot(work_) + g.dot(x);
}

bool BoxQp::factorize(const Eigen::MatrixXd& H) {
  reduced_ = H;
  for (int j = 0; j < n_; ++j) {
    if (!clamped(j)) continue;
    reduced_.row(j).setZero();
    reduced_.col(j).setZero();
    reduced_(j, j) = 1.0;
  }
  llt_.compute(reduced_);
  factorized_ = llt_.info() == Eigen::Success;
  factorized_clamped_ = clamped_;
  if (factorized_) inverse_diagonal_ = llt_.matrixLLT().diagonal().cwiseInverse();
  return factorized_;
}

BoxQp::Result BoxQp::solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper, Eigen::VectorXd& x) {
  iterations_ = 0;
  factorized_ = false;
  for (int j = 0; j < n_; ++j) x[j] = std::clamp(x[j], lower[j], upper[j]);
  // Eigen's Cholesky does not see NaN as "not positive definite".
  if (!H.allFinite() || !g.allFinite()) return Result::NotPositiveDefinite;

  // Marks clamped variables at x from the current gradient_; returns whether the set changed.
  const auto update_clamped = [&]() {
    bool changed = false;
    num_free_ = 0;
    for (int j = 0; j < n_; ++j) {
      const char c = (x[j] <= lower[j] && gradient_[j] > 0.0) || (x[j] >= upper[j] && gradient_[j] < 0.0);
      changed = changed || c != clamped_[static_cast<std::size_t>(j)];
      clamped_[static_cast<std::size_t>(j)] = c;
      num_free_ += c ? 0 : 1;
    }
    return changed;
  };

  double value = objective(H, g, x);
  bool last_step_exact = false;  // a full Newton step that no bound cut short
  for (int it = 0; it < kMaxIterations; ++it) {
    gradient_.noalias() = H * x;
    gradient_ += g;
    const bool changed = update_clamped();
    if (num_free_ == 0) break;
    if (it > 0 && !changed && last_step_exact) break;  // x minimizes the QP on this face
    if ((!factorized_ || clamped_ != factorized_clamped_) && !factorize(H)) return Result::NotPositiveDefinite;

    // Newton step on the free variables, clamped ones held: search_f = -H_ff^-1 gradient_f.
    for (int j = 0; j < n_; ++j) search_[j] = clamped(j) ? 0.0 : -gradient_[j];
    solve_in_place(search_);
    const double slope = search_.dot(gradient_);
    if (!(slope < 0.0)) break;  // stationary on the face

    ++iterations_;
    double step = 1.0;
    bool accepted = false, projected = false;
    double trial_value = value;
    while (step >= kMinStep) {
      projected = false;
      for (int j = 0; j < n_; ++j) {
        const double unclamped = x[j] + step * search_[j];
        trial_[j] = std::clamp(unclamped, lower[j], upper[j]);
        projected = projected || trial_[j] != unclamped;
      }
      trial_value = objective(H, g, trial_);
      if (trial_value - value <= kArmijo * step * slope) {
        accepted = true;
        break;
      }
      step *= kBacktrack;
    }
    if (!accepted) break;
    last_step_exact = step == 1.0 && !projected;
    const double improvement = value - trial_value;
    x = trial_;
    value = trial_value;
    if (!last_step_exact && improvement <= kMinRelativeImprovement * std::abs(value)) break;
  }

  // The free set at the solution defines the feedback gains.
  gradient_.noalias() = H * x;
  gradient_ += g;
  update_clamped();
  if (num_free_ > 0 && (!factorized_ || clamped_ != factorized_clamped_) && !factorize(H))
    return Result::NotPositiveDefinite;
  return Result::Solved;
}

void BoxQp::solve_in_place(Eigen::Ref<Eigen::MatrixXd> Z) const {
  // Row operations over all right-hand sides at once: independent columns pipeline, where one
  // column's substitution would wait on every previous entry. Raw loops: Eigen's row
  // expressions on a strided block cost several times the arithmetic at these sizes.
  const Eigen::MatrixXd& Lm = llt_.matrixLLT();  // lower triangle: L with reduced = L L^T
  const double* L = Lm.data();
  const Eigen::Index ldl = Lm.outerStride(), ld = Z.outerStride(), cols = Z.cols();
  const double* inv = inverse_diagonal_.data();
  double* z = Z.data();
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < i; ++j) {
      const double a = L[i + j * ldl];  // L(i, j)
      for (Eigen::Index c = 0; c < cols; ++c) z[i + c * ld] -= a * z[j + c * ld];
    }
    for (Eigen::Index c = 0; c < cols; ++c) z[i + c * ld] *= inv[i];
  }
  for (int i = n_ - 1; i >= 0; --i) {
    for (int j = i + 1; j < n_; ++j) {
      const double a = L[j + i * ldl];  // L(j, i)
      for (Eigen::Index c = 0; c < cols; ++c) z[i + c * ld] -= a * z[j + c * ld];
    }
    for (Eigen::Index c = 0; c < cols; ++c) z[i + c * ld] *= inv[i];
  }
}

void BoxQp::free_gain(const Eigen::Ref<const Eigen::MatrixXd>& R, Eigen::MatrixXd& K) {
  if (num_free_ == 0) {
    K.setZero();
    return;
  }
  if (R.cols() != gain_transposed_.rows()) {
    K = -R;
    for (int j = 0; j < n_; ++j)
      if (clamped(j)) K.row(j).setZero();
    solve_in_place(K);
    return;
  }
  // The row operations of solve_in_place on X = K^T, where each row of K is a contiguous column:
  // the same operations in the same order, so the same numbers.
  Eigen::MatrixXd& X = gain_transposed_;
  const Eigen::Index m = X.rows();
  for (int j = 0; j < n_; ++j) {
    double* x = X.col(j).data();
    if (clamped(j)) {
      for (Eigen::Index r = 0; r < m; ++r) x[r] = 0.0;
    } else {
      for (Eigen::Index r = 0; r < m; ++r) x[r] = -R(j, r);
    }
  }
  const Eigen::MatrixXd& Lm = llt_.matrixLLT();
  for (int i = 0; i < n_; ++i) {
    double* xi = X.col(i).data();
    for (int j = 0; j < i; ++j) {
      const double a = Lm(i, j);
      const double* xj = X.col(j).data();
      for (Eigen::Index r = 0; r < m; ++r) xi[r] -= a * xj[r];
    }
    const double d = inverse_diagonal_[i];
    for (Eigen::Index r = 0; r < m; ++r) xi[r] *= d;
  }
  for (int i = n_ - 1; i >= 0; --i) {
    double* xi = X.col(i).data();
    for (int j = i + 1; j < n_; ++j) {
      const double a = Lm(j, i);
      const double* xj = X.col(j).data();
      for (Eigen::Index r = 0; r < m; ++r) xi[r] -= a * xj[r];
    }
    const double d = inverse_diagonal_[i];
    for (Eigen::Index r = 0; r < m; ++r) xi[r] *= d;
  }
  K = X.transpose();
}

}  // namespace osprey::stagewise_newton
