// Recursive Newton-Euler inverse dynamics templated on the scalar type (double, or a forward-mode
// dual number for the exact linearization). Internal header.
//
// Spatial vectors are in body coordinates at the link origin, ordered (angular, linear) as the
// paper orders twists (omega, nu) and wrenches (torque, force).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model_impl.hpp"

namespace osprey::multibody::detail {

// The helpers below take mixed scalar types (double and S) and return S; every line is one
// expression per coordinate so that dual numbers evaluate their derivative part in one pass.

template <class S, class A, class B>
inline Vec3<S> cross(const Vec3<A>& a, const Vec3<B>& b) {
  return Vec3<S>(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

template <class S, class A, class B>
inline Vec3<S> mul(const Mat3<A>& E, const Vec3<B>& x) {
  return Vec3<S>(E(0, 0) * x[0] + E(0, 1) * x[1] + E(0, 2) * x[2],
                 E(1, 0) * x[0] + E(1, 1) * x[1] + E(1, 2) * x[2],
                 E(2, 0) * x[0] + E(2, 1) * x[1] + E(2, 2) * x[2]);
}

template <class S, class A, class B>
inline Vec3<S> mul_transpose(const Mat3<A>& E, const Vec3<B>& x) {
  return Vec3<S>(E(0, 0) * x[0] + E(1, 0) * x[1] + E(2, 0) * x[2],
                 E(0, 1) * x[0] + E(1, 1) * x[1] + E(2, 1) * x[2],
                 E(0, 2) * x[0] + E(1, 2) * x[1] + E(2, 2) * x[2]);
}

template <class A, class B>
inline auto dot(const Vec3<A>& a, const Vec3<B>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// f = I a + v x* (I v) for one body (Newton-Euler in body coordinates).
template <class S>
inline void body_force(const Body& body, RneaBody<S>& x) {
  const Vec3<S> Iv_n = mul<S>(body.I_O, x.w) + cross<S>(body.h, x.v);
  const Vec3<S> Iv_f = body.mass * x.v - cross<S>(body.h, x.w);
  x.n = mul<S>(body.I_O, x.aw) + cross<S>(body.h, x.av) + cross<S>(x.w, Iv_n) + cross<S>(x.v, Iv_f);
  x.f = body.mass * x.av - cross<S>(body.h, x.aw) + cross<S>(x.w, Iv_f);
}

/// Inverse dynamics tau = M(r) a + b(q, v) (paper (3) read from left to right).
/// @param gravity_in_base R^T g_world. @param r joint positions (n). @param qd velocity v (6+n).
/// @param qdd acceleration a (6+n). @param tau output (6+n).
template <class S, class Acc>
void rnea(const ModelImpl& model, const Eigen::Vector3d& gravity_in_base, const S* r, const S* qd,
          const Acc* qdd, RneaBody<S>* work, S* tau) {
  const auto& bodies = model.bodies;
  const int nb = static_cast<int>(bodies.size());
  {
    RneaBody<S>& x = work[0];
    x.w = Vec3<S>(qd[0], qd[1], qd[2]);
    x.v = Vec3<S>(qd[3], qd[4], qd[5]);
    // Gravity as a fictitious upward acceleration of the base (Featherstone's trick).
    x.aw = Vec3<S>(S(qdd[0]), S(qdd[1]), S(qdd[2]));
    x.av = Vec3<S>(qdd[3] - gravity_in_base[0], qdd[4] - gravity_in_base[1],
                   qdd[5] - gravity_in_base[2]);
    body_force(bodies[0], x);
  }
  for (int i = 1; i < nb; ++i) {
    const Body& body = bodies[static_cast<std::size_t>(i)];
    const RneaBody<S>& parent = work[body.parent];
    RneaBody<S>& x = work[i];
    const S& q = r[i - 1];
    const S& dq = qd[5 + i];
    const Acc& ddq = qdd[5 + i];
    Vec3<S> v_at_child, a_at_child;  // parent's linear velocity/acceleration at the child origin
    if (body.revolute) {
      using std::cos;
      using std::sin;
      const S s = sin(q);
      const S c1 = 1.0 - cos(q);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) x.E(a, b) = body.E_tree(a, b) + s * body.EK(a, b) + c1 * body.EK2(a, b);
      v_at_child = parent.v + cross<S>(parent.w, body.p_tree);
      a_at_child = parent.av + cross<S>(parent.aw, body.p_tree);
    } else {
      x.E = body.E_tree.template cast<S>();
      x.p = Vec3<S>(body.p_tree[0] + body.E_axis[0] * q, body.p_tree[1] + body.E_axis[1] * q,
                    body.p_tree[2] + body.E_axis[2] * q);
      v_at_child = parent.v + cross<S>(parent.w, x.p);
      a_at_child = parent.av + cross<S>(parent.aw, x.p);
    }
    x.w = mul_transpose<S>(x.E, parent.w);
    x.v = mul_transpose<S>(x.E, v_at_child);
    x.aw = mul_transpose<S>(x.E, parent.aw);
    x.av = mul_transpose<S>(x.E, a_at_child);
    const Vec3<S> kdq = body.axis * dq;  // joint axis times its rate
    if (body.revolute) {
      x.w += kdq;
      x.aw += body.axis * ddq + cross<S>(x.w, kdq);
      x.av += cross<S>(x.v, kdq);
    } else {
      x.v += kdq;
      x.av += body.axis * ddq + cross<S>(x.w, kdq);
    }
    body_force(body, x);
  }
  for (int i = nb - 1; i >= 1; --i) {
    const Body& body = bodies[static_cast<std::size_t>(i)];
    RneaBody<S>& x = work[i];
    tau[5 + i] = body.revolute ? S(dot(body.axis, x.n)) : S(dot(body.axis, x.f));
    RneaBody<S>& parent = work[body.parent];
    const Vec3<S> Ef = mul<S>(x.E, x.f);
    if (body.revolute) {
      parent.n += mul<S>(x.E, x.n) + cross<S>(body.p_tree, Ef);
    } else {
      parent.n += mul<S>(x.E, x.n) + cross<S>(x.p, Ef);
    }
    parent.f += Ef;
  }
  for (int k = 0; k < 3; ++k) {
    tau[k] = work[0].n[k];
    tau[3 + k] = work[0].f[k];
  }
}

}  // namespace osprey::multibody::detail
