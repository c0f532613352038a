// Dynamics, paper (3)-(7): the mass matrix by the composite rigid body algorithm, the bias and
// inverse dynamics by recursive Newton-Euler (rnea.hpp), forward dynamics through the Cholesky of
// M (cholesky.hpp) and the semi-implicit discrete step.
#include <stdexcept>

#include "cholesky.hpp"
#include "model_impl.hpp"
#include "osprey/check.hpp"
#include "osprey/multibody/model.hpp"
#include "rnea.hpp"

namespace osprey::multibody {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

inline Matrix3d skew(const Vector3d& a) {
  Matrix3d S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

/// E I E^T for a symmetric I, with the axis-aligned fast path (E = rotation about e_k).
inline Matrix3d rotate_inertia(const detail::Body& body, const detail::RneaBody<double>& w, const Matrix3d& I) {
  if (!(body.revolute && body.axis_index >= 0)) {
    const Matrix3d T = w.E * I;
    Matrix3d out;
    out.noalias() = T * w.E.transpose();
    return out;
  }
  // E restricted to the (a, b) plane is [[c, -s], [s, c]]; e_k is fixed.
  const int k = body.axis_index, a = body.axis_a, b = body.axis_b;
  const double c = w.c, s = w.s;
  Matrix3d out;
  out(k, k) = I(k, k);
  const double xa = c * I(a, k) - s * I(b, k), xb = s * I(a, k) + c * I(b, k);
  out(a, k) = out(k, a) = xa;
  out(b, k) = out(k, b) = xb;
  // [[c, -s], [s, c]] [[Iaa, Iab], [Iab, Ibb]] [[c, s], [-s, c]]
  const double Iaa = I(a, a), Ibb = I(b, b), Iab = I(a, b);
  const double cc = c * c, ss = s * s, cs = c * s;
  out(a, a) = cc * Iaa - 2.0 * cs * Iab + ss * Ibb;
  out(b, b) = ss * Iaa + 2.0 * cs * Iab + cc * Ibb;
  out(a, b) = out(b, a) = cs * (Iaa - Ibb) + (cc - ss) * Iab;
  return out;
}

/// The composite inertia of every subtree about its root's link origin, in its link frame, into
/// d.composite (the first half of the composite rigid body algorithm).
void composite_inertias(const detail::ModelImpl& m, detail::DataImpl& d) {
  const int nb = static_cast<int>(m.bodies.size());
  for (int i = 0; i < nb; ++i) {
    const detail::Body& body = m.bodies[static_cast<std::size_t>(i)];
    detail::CompositeInertia& c = d.composite[static_cast<std::size_t>(i)];
    c.mass = body.mass;
    c.h = body.h;
    c.I = body.I_O;
  }
  // Accumulate composite inertias towards the base: child inertia expressed in the parent frame,
  // I_P = E I_C E^T - (hat(E h) hat(p) + hat(p) hat(E h) + m hat(p)^2), h_P = E h + m p; with
  // hat(a) hat(b) = b a^T - (a . b) 1 the bracket is p Eh^T + Eh p^T + m p p^T - (2 Eh.p + m p.p) 1.
  for (int i = nb - 1; i >= 1; --i) {
    const detail::Body& body = m.bodies[static_cast<std::size_t>(i)];
    const detail::RneaBody<double>& w = d.work[static_cast<std::size_t>(i)];
    const detail::CompositeInertia& c = d.composite[static_cast<std::size_t>(i)];
    detail::CompositeInertia& parent = d.composite[static_cast<std::size_t>(body.parent)];
    const Vector3d& p = body.revolute ? body.p_tree : w.p;
    const detail::V3<double> ch{{c.h[0], c.h[1], c.h[2]}};
    const detail::V3<double> Eh3 = detail::to_parent(body, w, ch);
    const Vector3d Eh(Eh3[0], Eh3[1], Eh3[2]);
    parent.mass += c.mass;
    parent.h += Eh + c.mass * p;
    const Matrix3d EIE = rotate_inertia(body, w, c.I);
    const Vector3d q = Eh + 0.5 * c.mass * p;  // p Eh^T + Eh p^T + m p p^T = p q^T + q p^T
    const double diag = 2.0 * Eh.dot(p) + c.mass * p.dot(p);
    for (int b = 0; b < 3; ++b) {  // symmetric: the lower triangle, then mirrored
      parent.I(b, b) += EIE(b, b) - 2.0 * p[b] * q[b] + diag;
      for (int a = b + 1; a < 3; ++a) {
        const double value = parent.I(a, b) + EIE(a, b) - (p[a] * q[b] + q[a] * p[b]);
        parent.I(a, b) = value;
        parent.I(b, a) = value;
      }
    }
  }
}

/// M(r) of paper (4) from the composite inertias (the second half of the composite rigid body
/// algorithm): the base block, then for each joint the force F = I_c S_i carried to the base.
void mass_matrix_from_composites(const detail::ModelImpl& m, detail::DataImpl& d) {
  const int nb = static_cast<int>(m.bodies.size());
  Eigen::MatrixXd& M = d.M;
  {
    const detail::CompositeInertia& c = d.composite[0];
    M.topLeftCorner<3, 3>() = 0.5 * (c.I + c.I.transpose());  // exactly symmetric
    M.block<3, 3>(0, 3) = skew(c.h);
    M.block<3, 3>(3, 0) = -skew(c.h);
    M.block<3, 3>(3, 3) = c.mass * Matrix3d::Identity();
  }
  for (int i = 1; i < nb; ++i) {
    const detail::Body& body = m.bodies[static_cast<std::size_t>(i)];
    const detail::CompositeInertia& c = d.composite[static_cast<std::size_t>(i)];
    // F = I_c S_i, the force that unit joint acceleration needs, in body i coordinates.
    detail::V3<double> n, f;
    if (body.revolute) {
      const Vector3d In = c.I * body.axis, Jf = body.axis.cross(c.h);
      n = detail::V3<double>{{In[0], In[1], In[2]}};
      f = detail::V3<double>{{Jf[0], Jf[1], Jf[2]}};
    } else {
      const Vector3d Jn = c.h.cross(body.axis);
      n = detail::V3<double>{{Jn[0], Jn[1], Jn[2]}};
      f = detail::V3<double>{{c.mass * body.axis[0], c.mass * body.axis[1], c.mass * body.axis[2]}};
    }
    const int ci = 5 + i;
    M(ci, ci) = body.revolute ? detail::dot_axis(body, n) : detail::dot_axis(body, f);
    int j = i;
    while (true) {
      const detail::Body& bj = m.bodies[static_cast<std::size_t>(j)];
      const detail::RneaBody<double>& w = d.work[static_cast<std::size_t>(j)];
      const detail::V3<double> Ef = detail::to_parent(bj, w, f);
      if (bj.revolute) {
        n = detail::to_parent(bj, w, n) + detail::cross(bj.p_tree, Ef);
      } else {
        const detail::V3<double> p{{w.p[0], w.p[1], w.p[2]}};
        n = detail::to_parent(bj, w, n) + detail::cross(p, Ef);
      }
      f = Ef;
      j = bj.parent;
      if (j == 0) break;
      const detail::Body& bp = m.bodies[static_cast<std::size_t>(j)];
      const double value = bp.revolute ? detail::dot_axis(bp, n) : detail::dot_axis(bp, f);
      M(5 + j, ci) = value;
      M(ci, 5 + j) = value;
    }
    for (int k = 0; k < 3; ++k) {
      M(k, ci) = M(ci, k) = n[k];
      M(3 + k, ci) = M(ci, 3 + k) = f[k];
    }
  }
}

/// Composite rigid body algorithm: M(r) of paper (4), using the joint transforms in d.work.
void crba(const detail::ModelImpl& m, detail::DataImpl& d) {
  composite_inertias(m, d);
  mass_matrix_from_composites(m, d);
}

/// Joint transforms for the dynamics (rnea<false>, crba): like detail::joint_transform, but the
/// axis-aligned revolute fast path needs only (c, s), not E.
void update_joint_transforms(const detail::ModelImpl& m, detail::DataImpl& d, const Eigen::Ref<const VectorXd>& r) {
  for (std::size_t i = 1; i < m.bodies.size(); ++i) {
    const detail::Body& body = m.bodies[i];
    detail::RneaBody<double>& w = d.work[i];
    const double q = r[static_cast<Eigen::Index>(i) - 1];
    if (body.revolute && body.axis_index >= 0) {
      detail::sin_cos(q, w.s, w.c);
      w.s *= body.axis_sign;
    } else {
      detail::joint_transform(body, q, w);
    }
  }
}

/// Double-precision RNEA (rnea.hpp) on the joint transforms in d.work: tau = ID(r, v, a) with
/// gravity in base link axes R^T g.
void rnea_double(const detail::ModelImpl& m, detail::DataImpl& d, const Matrix3d& R,
                 const Eigen::Ref<const VectorXd>& r, const Eigen::Ref<const VectorXd>& v, const double* a,
                 VectorXd& tau) {
  const Vector3d gravity_in_base = R.transpose() * m.gravity;
  detail::rnea<false>(m, gravity_in_base, r.data(), v.data(), a, d.work.data(), tau.data());
}

}  // namespace

void Model::compute_mass_matrix(Data& data, const Eigen::Ref<const VectorXd>& r) const {
  detail::DataImpl& d = *data.impl_;
  OSPREY_DEMAND(d.owner == impl_.get(),
                "osprey::multibody::Model::compute_mass_matrix: data was created by another model");
  OSPREY_DEMAND(r.size() == impl_->n, "osprey::multibody::Model::compute_mass_matrix: r has the wrong size");
  update_joint_transforms(*impl_, d, r);
  crba(*impl_, d);
}

void Model::compute_bias(Data& data, const Matrix3d& R, const Eigen::Ref<const VectorXd>& r,
                         const Eigen::Ref<const VectorXd>& v) const {
  detail::DataImpl& d = *data.impl_;
  OSPREY_DEMAND(d.owner == impl_.get(), "osprey::multibody::Model::compute_bias: data was created by another model");
  OSPREY_DEMAND(r.size() == impl_->n && v.size() == impl_->nv,
                "osprey::multibody::Model::compute_bias: r or v has the wrong size");
  update_joint_transforms(*impl_, d, r);
  rnea_double(*impl_, d, R, r, v, d.zero_nv.data(), d.b);
}

void Model::inverse_dynamics(Data& data, const Matrix3d& R, const Eigen::Ref<const VectorXd>& r,
                             const Eigen::Ref<const VectorXd>& v, const Eigen::Ref<const VectorXd>& a) const {
  detail::DataImpl& d = *data.impl_;
  OSPREY_DEMAND(d.owner == impl_.get(),
                "osprey::multibody::Model::inverse_dynamics: data was created by another model");
  OSPREY_DEMAND(r.size() == impl_->n && v.size() == impl_->nv && a.size() == impl_->nv,
                "osprey::multibody::Model::inverse_dynamics: r, v or a has the wrong size");
  update_joint_transforms(*impl_, d, r);
  d.rhs = a;  // a may not be contiguous-double-backed in general; copy (no allocation, same size)
  rnea_double(*impl_, d, R, r, v, d.rhs.data(), d.tau);
}

void Model::forward_dynamics(Data& data, const Matrix3d& R, const Eigen::Ref<const VectorXd>& r,
                             const Eigen::Ref<const VectorXd>& v, const Eigen::Ref<const VectorXd>& u) const {
  detail::DataImpl& d = *data.impl_;
  const detail::ModelImpl& m = *impl_;
  OSPREY_DEMAND(d.owner == &m, "osprey::multibody::Model::forward_dynamics: data was created by another model");
  OSPREY_DEMAND(r.size() == m.n && v.size() == m.nv && u.size() == m.nu,
                "osprey::multibody::Model::forward_dynamics: r, v or u has the wrong size");
  update_joint_transforms(m, d, r);
  crba(m, d);
  rnea_double(m, d, R, r, v, d.zero_nv.data(), d.b);
  if (!detail::cholesky_factor(d.M, d.L, d.L_inv_diag)) {
    throw std::runtime_error("osprey::multibody::Model::forward_dynamics: mass matrix not positive definite");
  }
  // B u: rotor block in the top six rows, identity joint block.
  // (A plain loop: Eigen's dynamic-size matrix-vector product costs more than it computes here.)
  {
    Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();
    const double* B = m.B.data();
    const Eigen::Index ld = m.B.outerStride();
    for (int i = 0; i < m.nrot; ++i) wrench += u[i] * Eigen::Map<const Eigen::Matrix<double, 6, 1>>(B + i * ld);
    double* vdot = d.vdot.data();
    const double* b = d.b.data();
    for (int k = 0; k < 6; ++k) vdot[k] = wrench[k] - b[k];
    for (int j = 0; j < m.n; ++j) vdot[6 + j] = u[m.nrot + j] - b[6 + j];
  }
  detail::cholesky_solve(d.L, d.L_inv_diag, d.vdot);  // paper (3): vdot = M^-1 (B u - b)
}

void Model::step(Data& data, const State& x, const Eigen::Ref<const VectorXd>& u, double dt, State& x_next) const {
  const detail::ModelImpl& m = *impl_;
  OSPREY_DEMAND(x_next.r.size() == m.n && x_next.v.size() == m.nv,
                "osprey::multibody::Model::step: x_next has the wrong size");
  forward_dynamics(data, x.g.R, x.r, x.v, u);
  detail::DataImpl& d = *data.impl_;
  d.v_next = x.v + dt * d.vdot;              // (7)
  x_next.r = x.r + dt * d.v_next.tail(m.n);  // (6)
  const geometry::Vector6 xi = dt * d.v_next.head<6>();
  x_next.g = x.g * geometry::cay(xi);  // (5)
  x_next.v = d.v_next;
}

}  // namespace osprey::multibody
