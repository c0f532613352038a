// Exact derivatives of inverse dynamics by forward-mode automatic differentiation.
//
// Dual numbers are the hand-written fixed-width Dual<W> of dual.hpp (no expression templates, no
// allocation; several times cheaper than Eigen's AutoDiffScalar with the same arithmetic). The
// width W is chosen from the number of directions n + (6 + n) — one for each joint position and
// each velocity — among a few compiled widths; models with more directions than the widest dual are
// differentiated in chunks of W directions.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <Eigen/Core>

#include "dual.hpp"
#include "model_impl.hpp"
#include "rnea.hpp"

namespace osprey::multibody::detail {
namespace {

#if defined(__GNUC__) && defined(__x86_64__)
// The same RNEA on dual numbers compiled for AVX2 (every call inlined into this one function, so
// nothing compiled for AVX2 is shared with the baseline code), chosen at run time where the CPU
// has it: the dual number's derivative lanes take half the instructions. Elementwise arithmetic
// without contraction (ISO C++ mode: -ffp-contract=off), so the results are bit for bit the same.
#define OSPREY_MB_AVX2 1
template <int W>
__attribute__((target("avx2"), flatten)) void rnea_dual_avx2(const ModelImpl& model, const Eigen::Vector3d& gravity,
                                                             const Dual<W>* r, const Dual<W>* v, const double* a,
                                                             RneaBody<Dual<W>>* work, Dual<W>* tau) {
  rnea<true>(model, gravity, r, v, a, work, tau);
}

bool cpu_has_avx2() {
  __builtin_cpu_init();
  const char* off = std::getenv("OSPREY_DISABLE_AVX2");
  if (off != nullptr && *off != '\0' && std::strcmp(off, "0") != 0) return false;
  return __builtin_cpu_supports("avx2");
}
#endif

template <int W>
class AutoDiffInverseDynamics final : public InverseDynamicsDerivatives {
 public:
  using Dual = detail::Dual<W>;

  explicit AutoDiffInverseDynamics(const ModelImpl& model)
      : work_(model.bodies.size()),
        r_(static_cast<std::size_t>(model.n)),
        v_(static_cast<std::size_t>(model.nv)),
        tau_(static_cast<std::size_t>(model.nv)) {}

  void compute(const ModelImpl& model, const Eigen::Vector3d& gravity_in_base, const Eigen::VectorXd& r,
               const Eigen::VectorXd& v, const Eigen::VectorXd& a, Eigen::MatrixXd& DT) override {
    const int n = model.n, nv = model.nv, directions = n + nv;
    for (int start = 0; start < directions; start += W) {
      // Seed: direction k (k < n: r_k; else v_{k-n}) gets derivative slot k - start.
      for (int k = 0; k < n; ++k) seed(r_[static_cast<std::size_t>(k)], r[k], k - start);
      for (int k = 0; k < nv; ++k) seed(v_[static_cast<std::size_t>(k)], v[k], n + k - start);
#ifdef OSPREY_MB_AVX2
      if (avx2_)
        rnea_dual_avx2<W>(model, gravity_in_base, r_.data(), v_.data(), a.data(), work_.data(), tau_.data());
      else
#endif
        rnea<true>(model, gravity_in_base, r_.data(), v_.data(), a.data(), work_.data(), tau_.data());
      const int width = std::min(W, directions - start);
      for (int row = 0; row < nv; ++row) {  // column `row` of D^T holds row `row` of D
        const double* d = tau_[static_cast<std::size_t>(row)].d;
        double* out = DT.col(row).data() + start;
        for (int col = 0; col < width; ++col) out[col] = d[col];
      }
    }
  }

 private:
  static void seed(Dual& x, double value, int slot) {
    x = Dual(value);
    if (slot >= 0 && slot < W) x.d[slot] = 1.0;
  }

  std::vector<RneaBody<Dual>> work_;
  std::vector<Dual> r_, v_, tau_;
#ifdef OSPREY_MB_AVX2
  bool avx2_ = cpu_has_avx2();
#endif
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
