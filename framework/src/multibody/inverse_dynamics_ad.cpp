// Exact derivatives of inverse dynamics by forward-mode automatic differentiation.
//
// Dual numbers are Eigen's AutoDiffScalar (unsupported/Eigen/AutoDiff, shipped by libeigen3-dev)
// with a FIXED-size derivative vector, so no evaluation allocates. (No Debian package offers a
// fixed-size forward-mode AD integrated with Eigen other than this one: `apt-cache search
// autodiff` lists none.) The width W is chosen from the number of directions n + (6 + n) — one
// for each joint position and each velocity — among a few compiled widths; models with more
// directions than the widest dual are differentiated in chunks of W directions.
#include <algorithm>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>  // needs Eigen/Core first

#include "model_impl.hpp"
#include "rnea.hpp"

namespace osprey::multibody::detail {
namespace {

template <int W>
class AutoDiffInverseDynamics final : public InverseDynamicsDerivatives {
 public:
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, W, 1>>;

  explicit AutoDiffInverseDynamics(const ModelImpl& model)
      : work_(model.bodies.size()),
        r_(static_cast<std::size_t>(model.n)),
        v_(static_cast<std::size_t>(model.nv)),
        tau_(static_cast<std::size_t>(model.nv)) {}

  void compute(const ModelImpl& model, const Eigen::Vector3d& gravity_in_base, const Eigen::VectorXd& r,
               const Eigen::VectorXd& v, const Eigen::VectorXd& a, Eigen::MatrixXd& D) override {
    const int n = model.n, nv = model.nv, directions = n + nv;
    for (int start = 0; start < directions; start += W) {
      // Seed: direction k (k < n: r_k; else v_{k-n}) gets derivative slot k - start.
      for (int k = 0; k < n; ++k) seed(r_[static_cast<std::size_t>(k)], r[k], k - start);
      for (int k = 0; k < nv; ++k) seed(v_[static_cast<std::size_t>(k)], v[k], n + k - start);
      rnea<true>(model, gravity_in_base, r_.data(), v_.data(), a.data(), work_.data(),
                         tau_.data());
      const int width = std::min(W, directions - start);
      for (int row = 0; row < nv; ++row) {
        D.row(row).segment(start, width) =
            tau_[static_cast<std::size_t>(row)].derivatives().head(width).transpose();
      }
    }
  }

 private:
  static void seed(Dual& x, double value, int slot) {
    x.value() = value;
    x.derivatives().setZero();
    if (slot >= 0 && slot < W) x.derivatives()[slot] = 1.0;
  }

  std::vector<RneaBody<Dual>> work_;
  std::vector<Dual> r_, v_, tau_;
};

}  // namespace

std::unique_ptr<InverseDynamicsDerivatives> make_inverse_dynamics_derivatives(const ModelImpl& model) {
  const int directions = model.n + model.nv;  // 6 + 2n
  if (directions <= 6) return std::make_unique<AutoDiffInverseDynamics<6>>(model);
  if (directions <= 8) return std::make_unique<AutoDiffInverseDynamics<8>>(model);
  if (directions <= 10) return std::make_unique<AutoDiffInverseDynamics<10>>(model);
  if (directions <= 12) return std::make_unique<AutoDiffInverseDynamics<12>>(model);
  return std::make_unique<AutoDiffInverseDynamics<16>>(model);
}

}  // namespace osprey::multibody::detail
