// Linearization of the discrete dynamics (5)-(7) in trivialized coordinates, paper (15).
//
// The step is f(x, u) = (g cay(dt V'), r + dt rdot', v'), v' = v + dt a, a = M(r)^-1 (B u - b(q, v)).
// Its Jacobians follow from the chain rule; the only hard part is da/d(r, v). Since
// M(r) a + b(q, v) = B u, differentiating at fixed u gives
//     da/d(r, v) = -M^-1 d(ID)/d(r, v) evaluated at a,   ID(q, v, a) = M(r) a + b(q, v),
// and d(ID)/d(r, v) is computed exactly by forward-mode AD through RNEA (inverse_dynamics_ad.cpp).
// The base rotation enters only through gravity in base axes, gamma = R^T g_world; under
// R -> R cay(dtheta), d gamma = hat(gamma) dtheta, and gravity acts as a base acceleration, so
// da/d(dtheta) has hat(gamma) in its linear-base rows and zeros elsewhere. Nothing depends on the
// base position.
#include <algorithm>
#include <cmath>

#include "osprey/multibody/model.hpp"
#include "model_impl.hpp"

namespace osprey::multibody {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
inline void require(bool ok, const char* function, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("osprey::multibody::Model::") + function + ": " + what);
}
}  // namespace

void Model::linearize(Data& data, const State& x, const Eigen::Ref<const VectorXd>& u, double dt,
                      Eigen::Ref<MatrixXd> A, Eigen::Ref<MatrixXd> Bk) const {
  const detail::ModelImpl& m = *impl_;
  const int n = m.n, nv = m.nv;
  require(A.rows() == m.ndx && A.cols() == m.ndx, "linearize", "A must be ndx x ndx");
  require(Bk.rows() == m.ndx && Bk.cols() == m.nu, "linearize", "B must be ndx x nu");
  forward_dynamics(data, x.g.R, x.r, x.v, u);
  detail::DataImpl& d = *data.impl_;
  d.v_next = x.v + dt * d.vdot;

  const Eigen::Vector3d gamma = x.g.R.transpose() * m.gravity;
  d.ad->compute(m, gamma, x.r, x.v, d.vdot, d.D);
  detail::cholesky_solve(d.L, d.D);  // M^-1 d(ID)/d(r, v)

  // dv'/dx, columns (dg, dr, dv): (7) differentiated.
  d.dv_dx.setZero();
  d.dv_dx.block<3, 3>(3, 0) = dt * geometry::hat(gamma);
  d.dv_dx.middleCols(6, n) = -dt * d.D.leftCols(n);
  d.dv_dx.rightCols(nv) = -dt * d.D.rightCols(nv);
  d.dv_dx.rightCols(nv).diagonal().array() += 1.0;
  // dv'/du = dt M^-1 B.
  d.dv_du = m.B;
  detail::cholesky_solve(d.L, d.dv_du);
  d.dv_du *= dt;

  // Rows of dv' (bottom), dr' = dr + dt drdot' (6), dg' from (5):
  // g' = g cay(xi), xi = dt V'  =>  dg' = Ad_{cay(xi)^-1} dg + dcay(-xi) dt dV', with dcay of (19)
  // (the right-trivialized derivative; cay(xi)^-1 dcay = dcay(-xi) in body coordinates).
  A.bottomRows(nv) = d.dv_dx;
  Bk.bottomRows(nv) = d.dv_du;
  A.middleRows(6, n) = dt * d.dv_dx.bottomRows(n);
  A.block(6, 6, n, n).diagonal().array() += 1.0;
  Bk.middleRows(6, n) = dt * d.dv_du.bottomRows(n);
  const geometry::Vector6 xi = dt * d.v_next.head<6>();
  const geometry::Matrix6 L = dt * geometry::dcay(-xi);
  A.topRows<6>().noalias() = L * d.dv_dx.topRows<6>();
  A.topLeftCorner<6, 6>() += geometry::Ad(geometry::cay(xi).inverse());
  Bk.topRows<6>().noalias() = L * d.dv_du.topRows<6>();
}

void Model::linearize_finite_differences(Data& data, const State& x, const Eigen::Ref<const VectorXd>& u,
                                         double dt, Eigen::Ref<MatrixXd> A, Eigen::Ref<MatrixXd> Bk,
                                         double eps) const {
  const detail::ModelImpl& m = *impl_;
  require(A.rows() == m.ndx && A.cols() == m.ndx, "linearize_finite_differences",
          "A must be ndx x ndx");
  require(Bk.rows() == m.ndx && Bk.cols() == m.nu, "linearize_finite_differences",
          "B must be ndx x nu");
  require(eps > 0.0, "linearize_finite_differences", "eps must be positive");
  detail::DataImpl& d = *data.impl_;
  require(d.owner == &m, "linearize_finite_differences", "data was created by another model");
  const double scale = 1.0 / (2.0 * eps);
  // Central differences with the overloaded operators, paper §III-D:
  // A e_i = (f(x + eps e_i, u) - f(x - eps e_i, u)) / 2 eps, "+" = (14), "-" = (13).
  for (int i = 0; i < m.ndx; ++i) {
    d.dx.setZero();
    d.dx[i] = eps;
    integrate(x, d.dx, d.x_plus);
    d.dx[i] = -eps;
    integrate(x, d.dx, d.x_minus);
    step(data, d.x_plus, u, dt, d.y_plus);
    step(data, d.x_minus, u, dt, d.y_minus);
    difference(d.y_minus, d.y_plus, d.dy);
    A.col(i) = scale * d.dy;
  }
  // Controls span many magnitudes (rotor speeds squared ~1e5, torques ~1): relative steps.
  for (int j = 0; j < m.nu; ++j) {
    const double h = eps * std::max(1.0, std::abs(u[j]));
    d.u_pert = u;
    d.u_pert[j] += h;
    step(data, x, d.u_pert, dt, d.y_plus);
    d.u_pert[j] -= 2.0 * h;
    step(data, x, d.u_pert, dt, d.y_minus);
    difference(d.y_minus, d.y_plus, d.dy);
    Bk.col(j) = d.dy / (2.0 * h);
  }
}

}  // namespace osprey::multibody
