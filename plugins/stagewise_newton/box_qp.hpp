// Box-constrained QP of one DDP stage, by projected Newton (Tassa, Mansard & Todorov 2014,
// "Control-limited differential dynamic programming", Algorithm 3):
//   min_x 1/2 x^T H x + g^T x   s.t.  lower <= x <= upper.
// Preallocated: nothing allocates after resize().
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace osprey::stagewise_newton {

class BoxQp {
 public:
  enum class Result { Solved, NotPositiveDefinite };

  /// Sizes every buffer for n variables and gains of `gain_columns` columns (free_gain). Allocates;
  /// call when a size changes.
  void resize(int n, int gain_columns = 0);
  int size() const { return n_; }

  /// Solves the QP from the initial guess `x` (clamped into the box first); the solution is left
  /// in `x`. `H` must be symmetric with the size given to resize(). Returns NotPositiveDefinite
  /// when the Hessian block of the free variables is not positive definite (x is then unchanged
  /// past its clamping).
  Result solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& lower,
               const Eigen::VectorXd& upper, Eigen::VectorXd& x);

  /// After solve(): x_j is at a bound with the gradient of the objective pushing outwards.
  bool clamped(int j) const { return clamped_[static_cast<std::size_t>(j)] != 0; }
  int num_free() const { return num_free_; }
  /// Projected Newton iterations of the last solve().
  int iterations() const { return iterations_; }

  /// The feedback gain restricted to the free subspace (box-DDP): K_f = -H_ff^-1 R_f and zero rows
  /// for clamped variables. R and K have n rows and any (equal) number of columns; K must not
  /// alias R. Valid after a successful solve(). With the gain_columns given to resize() the
  /// solve runs on K^T (contiguous columns, vectorizable), else row by row; the same arithmetic.
  void free_gain(const Eigen::Ref<const Eigen::MatrixXd>& R, Eigen::MatrixXd& K);

 private:
  /// Factorizes H with clamped rows and columns replaced by the identity: block-diagonal after a
  /// permutation, so solving with it applies H_ff^-1 to the free entries and keeps clamped ones 0.
  bool factorize(const Eigen::MatrixXd& H);
  double objective(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& x);
  /// Z <- reduced^-1 Z by the Cholesky factor (n is small: plain loops beat the blocked
  /// triangular solvers).
  void solve_in_place(Eigen::Ref<Eigen::MatrixXd> Z) const;

  int n_ = 0;
  int num_free_ = 0;
  int iterations_ = 0;
  std::vector<char> clamped_, factorized_clamped_;
  bool factorized_ = false;
  Eigen::VectorXd gradient_, search_, trial_, work_, inverse_diagonal_;
  Eigen::MatrixXd reduced_;
  Eigen::MatrixXd gain_transposed_;  ///< gain_columns x n: K^T during free_gain
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace osprey::stagewise_newton
