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

/// E^T x: a parent-frame vector in the child frame.
template <class S, class T>
inline Vec3<S> to_child(const Body& body, const RneaBody<S>& j, const Vec3<T>& x) {
  if (!body.revolute) return mul_transpose<S>(body.E_tree, x);
  if (body.axis_index < 0) return mul_transpose<S>(j.E, x);
  const int k = body.axis_index, a = (k + 1) % 3, b = (k + 2) % 3;  // e_a x e_b = e_k
  Vec3<S> out;
  out[a] = j.c * x[a] + j.s * x[b];
  out[b] = j.c * x[b] - j.s * x[a];
  out[k] = x[k];
  return out;
}

/// E x: a child-frame vector in the parent frame.
template <class S, class T>
inline Vec3<S> to_parent(const Body& body, const RneaBody<S>& j, const Vec3<T>& x) {
  if (!body.revolute) return mul<S>(body.E_tree, x);
  if (body.axis_index < 0) return mul<S>(j.E, x);
  const int k = body.axis_index, a = (k + 1) % 3, b = (k + 2) % 3;
  Vec3<S> out;
  out[a] = j.c * x[a] - j.s * x[b];
  out[b] = j.s * x[a] + j.c * x[b];
  out[k] = x[k];
  return out;
}

/// w x (axis qd) for a joint axis.
template <class S>
inline Vec3<S> cross_axis(const Body& body, const Vec3<S>& w, const S& qd) {
  if (body.axis_index < 0) return cross<S>(w, Vec3<S>(body.axis * qd));
  const int k = body.axis_index, a = (k + 1) % 3, b = (k + 2) % 3;
  const S sq = body.axis_sign * qd;
  Vec3<S> out;
  out[a] = w[b] * sq;   // (w x e_k)_a = w_b
  out[b] = -w[a] * sq;  // (w x e_k)_b = -w_a
  out[k] = S(0.0);
  return out;
}

/// Joint transform of body i at q (dual numbers); the double path precomputes it instead.
template <class S>
inline void joint_transform(const Body& body, const S& q, RneaBody<S>& x) {
  using std::cos;
  using std::sin;
  if (body.revolute) {
    x.c = cos(q);
    x.s = sin(q);
    if (body.axis_index < 0) {
      const S c1 = 1.0 - x.c;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) x.E(a, b) = body.E_tree(a, b) + x.s * body.EK(a, b) + c1 * body.EK2(a, b);
    } else if (body.axis_sign < 0.0) {
      x.s = -x.s;
    }
  } else {
    x.p = Vec3<S>(body.p_tree[0] + body.E_axis[0] * q, body.p_tree[1] + body.E_axis[1] * q,
                  body.p_tree[2] + body.E_axis[2] * q);
  }
}

/// Inverse dynamics tau = M(r) a + b(q, v) (paper (3) read from left to right).
/// @tparam kComputeTransforms false if work[i] already holds the joint transforms at r (double).
/// @param gravity_in_base R^T g_world. @param r joint positions (n). @param qd velocity v (6+n).
/// @param qdd acceleration a (6+n). @param tau output (6+n).
template <bool kComputeTransforms, class S>
void rnea(const ModelImpl& model, const Eigen::Vector3d& gravity_in_base, const S* r, const S* qd,
          const double* qdd, RneaBody<S>* work, S* tau) {
  const auto& bodies = model.bodies;
  const int nb = static_cast<int>(bodies.size());
  {
    RneaBody<S>& x = work[0];
    x.w = Vec3<S>(qd[0], qd[1], qd[2]);
    x.v = Vec3<S>(qd[3], qd[4], qd[5]);
    // Gravity as a fictitious upward acceleration of the base (Featherstone's trick).
    x.aw = Vec3<S>(S(qdd[0]), S(qdd[1]), S(qdd[2]));
    x.av = Vec3<S>(S(qdd[3] - gravity_in_base[0]), S(qdd[4] - gravity_in_base[1]),
                   S(qdd[5] - gravity_in_base[2]));
    body_force(bodies[0], x);
  }
  for (int i = 1; i < nb; ++i) {
    const Body& body = bodies[static_cast<std::size_t>(i)];
    const RneaBody<S>& parent = work[body.parent];
    RneaBody<S>& x = work[i];
    if constexpr (kComputeTransforms) joint_transform(body, r[i - 1], x);
    const S& dq = qd[5 + i];
    const double ddq = qdd[5 + i];
    Vec3<S> v_at_child, a_at_child;  // parent's linear velocity/acceleration at the child origin
    if (body.revolute) {
      v_at_child = parent.v + cross<S>(parent.w, body.p_tree);
      a_at_child = parent.av + cross<S>(parent.aw, body.p_tree);
    } else {
      v_at_child = parent.v + cross<S>(parent.w, x.p);
      a_at_child = parent.av + cross<S>(parent.aw, x.p);
    }
    x.w = to_child(body, x, parent.w);
    x.v = to_child(body, x, v_at_child);
    x.aw = to_child(body, x, parent.aw);
    x.av = to_child(body, x, a_at_child);
    // Joint motion S qd (S = (axis, 0) revolute, (0, axis) prismatic) and its velocity product.
    if (body.revolute) {
      for (int k = 0; k < 3; ++k) {
        x.w[k] += body.axis[k] * dq;
        x.aw[k] += body.axis[k] * ddq;
      }
      x.aw += cross_axis(body, x.w, dq);
      x.av += cross_axis(body, x.v, dq);
    } else {
      for (int k = 0; k < 3; ++k) {
        x.v[k] += body.axis[k] * dq;
        x.av[k] += body.axis[k] * ddq;
      }
      x.av += cross<S>(x.w, Vec3<S>(body.axis * dq));
    }
    body_force(body, x);
  }
  for (int i = nb - 1; i >= 1; --i) {
    const Body& body = bodies[static_cast<std::size_t>(i)];
    RneaBody<S>& x = work[i];
    tau[5 + i] = body.revolute ? S(dot(body.axis, x.n)) : S(dot(body.axis, x.f));
    RneaBody<S>& parent = work[body.parent];
    const Vec3<S> Ef = to_parent(body, x, x.f);
    if (body.revolute) {
      parent.n += to_parent(body, x, x.n) + cross<S>(body.p_tree, Ef);
    } else {
      parent.n += to_parent(body, x, x.n) + cross<S>(x.p, Ef);
    }
    parent.f += Ef;
  }
  for (int k = 0; k < 3; ++k) {
    tau[k] = work[0].n[k];
    tau[3 + k] = work[0].f[k];
  }
}

}  // namespace osprey::multibody::detail
