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

#include "cholesky.hpp"
#include "model_impl.hpp"
#include "osprey/check.hpp"
#include "osprey/multibody/model.hpp"

namespace osprey::multibody {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void Model::linearize(Data& data, const State& x, const Eigen::Ref<const VectorXd>& u, double dt,
                      Eigen::Ref<MatrixXd> A, Eigen::Ref<MatrixXd> Bk) const {
  const detail::ModelImpl& m = *impl_;
  const int n = m.n, nv = m.nv, nu = m.nu, ndx = m.ndx;
  OSPREY_DEMAND(A.rows() == m.ndx && A.cols() == m.ndx, "osprey::multibody::Model::linearize: A must be ndx x ndx");
  OSPREY_DEMAND(Bk.rows() == m.ndx && Bk.cols() == m.nu, "osprey::multibody::Model::linearize: B must be ndx x nu");
  forward_dynamics(data, x.g.R, x.r, x.v, u);
  detail::DataImpl& d = *data.impl_;
  d.v_next = x.v + dt * d.vdot;

  // G = [d(ID)/d(r, v) | B] (nv x (n + nv + nu)), then G <- M^-1 G in one solve with all
  // right-hand sides at once; kept transposed (GT) so that the solve updates contiguous columns.
  const Eigen::Vector3d gamma = x.g.R.transpose() * m.gravity;
  d.ad->compute(m, gamma, x.r, x.v, d.vdot, d.GT);
  d.GT.middleRows(n + nv, nu) = m.B.transpose();
  detail::cholesky_solve_rows(d.L, d.L_inv_diag, d.GT);
  const Eigen::Index ld = d.GT.rows();  // column c of M^-1 G is row c of GT: stride ld

  // Each column of (A, B_k) from the column y = dv'/d(.) of (7) differentiated:
  //   dv'/d(dg) = [0; dt hat(gamma) (linear rows, dtheta columns); 0], dv'/dr = -dt M^-1 dID/dr,
  //   dv'/dv = 1 - dt M^-1 dID/dv, dv'/du = dt M^-1 B;
  // rows dv' = y, dr' = dr + dt y_r (6), and from (5), g' = g cay(xi), xi = dt V':
  //   dg' = Ad_{cay(xi)^-1} dg + dcay(-xi) dt dV', with dcay of (19) (the right-trivialized
  //   derivative; cay(xi)^-1 dcay = dcay(-xi) in body coordinates).
  const geometry::Vector6 xi = dt * d.v_next.head<6>();
  const geometry::Matrix6 L6 = dt * geometry::dcay(-xi);
  const geometry::Matrix6 Ad_inv = geometry::Ad(geometry::cay(xi).inverse());
  const Eigen::Matrix3d G = dt * geometry::hat(gamma);
  auto fill = [&](double* col, const double* y_src, double y_scale, int unit_v, int unit_r, const double* top_add) {
    // col: one column of A or B_k (ndx entries); y = y_scale * y_src (+ e_unit_v), or 0 if null.
    double* y = col + 6 + n;
    if (y_src != nullptr) {
      for (int k = 0; k < nv; ++k) y[k] = y_scale * y_src[k * ld];
    } else {
      for (int k = 0; k < nv; ++k) y[k] = 0.0;
    }
    if (unit_v >= 0) y[unit_v] += 1.0;
    for (int j = 0; j < n; ++j) col[6 + j] = dt * y[6 + j];
    if (unit_r >= 0) col[6 + unit_r] += 1.0;
    Eigen::Map<geometry::Vector6> top(col);
    top.noalias() = L6 * Eigen::Map<const geometry::Vector6>(y);
    if (top_add != nullptr) top += Eigen::Map<const geometry::Vector6>(top_add);
  };
  for (int c = 0; c < 6; ++c) {  // dg = (dtheta, dp)
    double* col = A.col(c).data();
    fill(col, nullptr, 0.0, -1, -1, Ad_inv.col(c).data());
    if (c < 3) {
      double* y = col + 6 + n;
      for (int k = 0; k < 3; ++k) y[3 + k] = G(k, c);
      Eigen::Map<geometry::Vector6> top(col);
      top.noalias() += L6.middleCols<3>(3) * G.col(c);
    }
  }
  const double* GT = d.GT.data();
  for (int j = 0; j < n; ++j) fill(A.col(6 + j).data(), GT + j, -dt, -1, j, nullptr);
  for (int k = 0; k < nv; ++k) fill(A.col(6 + n + k).data(), GT + n + k, -dt, k, -1, nullptr);
  for (int j = 0; j < nu; ++j) fill(Bk.col(j).data(), GT + n + nv + j, dt, -1, -1, nullptr);
  (void)ndx;
}

void Model::linearize_finite_differences(Data& data, const State& x, const Eigen::Ref<const VectorXd>& u, double dt,
                                         Eigen::Ref<MatrixXd> A, Eigen::Ref<MatrixXd> Bk, double eps) const {
  const detail::ModelImpl& m = *impl_;
  OSPREY_DEMAND(A.rows() == m.ndx && A.cols() == m.ndx,
                "osprey::multibody::Model::linearize_finite_differences: A must be ndx x ndx");
  OSPREY_DEMAND(Bk.rows() == m.ndx && Bk.cols() == m.nu,
                "osprey::multibody::Model::linearize_finite_differences: B must be ndx x nu");
  OSPREY_DEMAND(eps > 0.0, "osprey::multibody::Model::linearize_finite_differences: eps must be positive");
  detail::DataImpl& d = *data.impl_;
  OSPREY_DEMAND(d.owner == &m,
                "osprey::multibody::Model::linearize_finite_differences: data was created by another model");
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
