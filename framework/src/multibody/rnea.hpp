// Recursive Newton-Euler inverse dynamics templated on the scalar type (double, or the forward-mode
// dual number of dual.hpp for the exact linearization). Internal header.
//
// Spatial vectors are in body coordinates at the link origin, ordered (angular, linear) as the
// paper orders twists (omega, nu) and wrenches (torque, force).
//
// Every helper is force-inlined and written one expression per coordinate on plain V3 vectors, so
// that a dual number evaluates its derivative part in one pass without temporaries; products with
// model constants (double) cost the dual nothing beyond one scaling.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "model_impl.hpp"

namespace osprey::multibody::detail {

template <class S>
OSPREY_MB_INLINE V3<S> make3(const S& a, const S& b, const S& c) {
  return V3<S>{{a, b, c}};
}

template <class S>
OSPREY_MB_INLINE V3<S> operator+(const V3<S>& a, const V3<S>& b) {
  return V3<S>{{a[0] + b[0], a[1] + b[1], a[2] + b[2]}};
}

template <class S>
OSPREY_MB_INLINE V3<S> operator-(const V3<S>& a, const V3<S>& b) {
  return V3<S>{{a[0] - b[0], a[1] - b[1], a[2] - b[2]}};
}

template <class S>
OSPREY_MB_INLINE V3<S>& operator+=(V3<S>& a, const V3<S>& b) {
  a[0] += b[0];
  a[1] += b[1];
  a[2] += b[2];
  return a;
}

template <class S>
OSPREY_MB_INLINE V3<S> scale(double k, const V3<S>& a) {
  return V3<S>{{k * a[0], k * a[1], k * a[2]}};
}

/// a x b, both of scalar S.
template <class S>
OSPREY_MB_INLINE V3<S> cross(const V3<S>& a, const V3<S>& b) {
  return V3<S>{{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}

/// a x c for a constant c.
template <class S>
OSPREY_MB_INLINE V3<S> cross(const V3<S>& a, const Eigen::Vector3d& c) {
  return V3<S>{{a[1] * c[2] - a[2] * c[1], a[2] * c[0] - a[0] * c[2], a[0] * c[1] - a[1] * c[0]}};
}

/// c x a for a constant c.
template <class S>
OSPREY_MB_INLINE V3<S> cross(const Eigen::Vector3d& c, const V3<S>& a) {
  return V3<S>{{c[1] * a[2] - c[2] * a[1], c[2] * a[0] - c[0] * a[2], c[0] * a[1] - c[1] * a[0]}};
}

/// E x for a matrix E of scalar T (double or S).
template <class S, class T>
OSPREY_MB_INLINE V3<S> mul(const Mat3<T>& E, const V3<S>& x) {
  return V3<S>{{E(0, 0) * x[0] + E(0, 1) * x[1] + E(0, 2) * x[2], E(1, 0) * x[0] + E(1, 1) * x[1] + E(1, 2) * x[2],
                E(2, 0) * x[0] + E(2, 1) * x[1] + E(2, 2) * x[2]}};
}

/// E^T x for a matrix E of scalar T (double or S).
template <class S, class T>
OSPREY_MB_INLINE V3<S> mul_transpose(const Mat3<T>& E, const V3<S>& x) {
  return V3<S>{{E(0, 0) * x[0] + E(1, 0) * x[1] + E(2, 0) * x[2], E(0, 1) * x[0] + E(1, 1) * x[1] + E(2, 1) * x[2],
                E(0, 2) * x[0] + E(1, 2) * x[1] + E(2, 2) * x[2]}};
}

/// I_C x with the body's rotational inertia about its centre of mass.
template <class S>
OSPREY_MB_INLINE V3<S> inertia_times(const Body& body, const V3<S>& x) {
  if (body.I_C_diagonal) return V3<S>{{body.I_C(0, 0) * x[0], body.I_C(1, 1) * x[1], body.I_C(2, 2) * x[2]}};
  return mul(body.I_C, x);
}

/// f = I a + v x* (I v) for one body (Newton-Euler in body coordinates), in the centre-of-mass
/// form: f = m (a_v + a_w x c + w x (v + w x c)), n = I_C a_w + w x (I_C w) + c x f.
template <class S>
OSPREY_MB_INLINE void body_force(const Body& body, RneaBody<S>& x) {
  const V3<S> vc = x.v + cross(x.w, body.com);  // velocity of the centre of mass
  const V3<S> ac = x.av + cross(x.aw, body.com);
  x.f = scale(body.mass, ac + cross(x.w, vc));
  x.n = inertia_times(body, x.aw) + cross(x.w, inertia_times(body, x.w)) + cross(body.com, x.f);
}

/// E^T x: a parent-frame vector in the child frame.
template <class S>
OSPREY_MB_INLINE V3<S> to_child(const Body& body, const RneaBody<S>& j, const V3<S>& x) {
  if (!body.revolute) return mul_transpose(body.E_tree, x);
  if (body.axis_index < 0) return mul_transpose(j.E, x);
  const int k = body.axis_index, a = body.axis_a, b = body.axis_b;  // e_a x e_b = e_k
  V3<S> out;
  out[a] = j.c * x[a] + j.s * x[b];
  out[b] = j.c * x[b] - j.s * x[a];
  out[k] = x[k];
  return out;
}

/// E x: a child-frame vector in the parent frame.
template <class S>
OSPREY_MB_INLINE V3<S> to_parent(const Body& body, const RneaBody<S>& j, const V3<S>& x) {
  if (!body.revolute) return mul(body.E_tree, x);
  if (body.axis_index < 0) return mul(j.E, x);
  const int k = body.axis_index, a = body.axis_a, b = body.axis_b;
  V3<S> out;
  out[a] = j.c * x[a] - j.s * x[b];
  out[b] = j.s * x[a] + j.c * x[b];
  out[k] = x[k];
  return out;
}

/// x += axis * q for a joint axis (one coordinate on the fast path).
template <class S, class Q>
OSPREY_MB_INLINE void add_axis(const Body& body, V3<S>& x, const Q& q) {
  if (body.axis_index >= 0) {
    x[body.axis_index] += body.axis_sign * q;
  } else {
    for (int k = 0; k < 3; ++k) x[k] += body.axis[k] * q;
  }
}

/// axis . x (one coordinate on the fast path).
template <class S>
OSPREY_MB_INLINE S dot_axis(const Body& body, const V3<S>& x) {
  if (body.axis_index >= 0) return body.axis_sign * x[body.axis_index];
  return body.axis[0] * x[0] + body.axis[1] * x[1] + body.axis[2] * x[2];
}

/// x += w x (axis qd) for a joint axis.
template <class S>
OSPREY_MB_INLINE void add_cross_axis(const Body& body, V3<S>& x, const V3<S>& w, const S& qd) {
  if (body.axis_index >= 0) {
    const int a = body.axis_a, b = body.axis_b;
    const S sq = body.axis_sign * qd;
    x[a] += w[b] * sq;  // (w x e_k)_a = w_b
    x[b] -= w[a] * sq;  // (w x e_k)_b = -w_a
    return;
  }
  const V3<S> sq{{body.axis[0] * qd, body.axis[1] * qd, body.axis[2] * qd}};
  x += cross(w, sq);
}

/// Joint transform of body i at q (dual numbers); the double path precomputes it instead.
template <class S>
OSPREY_MB_INLINE void joint_transform(const Body& body, const S& q, RneaBody<S>& x) {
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
    for (int k = 0; k < 3; ++k) x.p[k] = body.p_tree[k] + body.E_axis[k] * q;
  }
}

/// Inverse dynamics tau = M(r) a + b(q, v) (paper (3) read from left to right).
/// @tparam kComputeTransforms false if work[i] already holds the joint transforms at r (double).
/// @param gravity_in_base R^T g_world. @param r joint positions (n). @param qd velocity v (6+n).
/// @param qdd acceleration a (6+n). @param tau output (6+n).
template <bool kComputeTransforms, class S>
void rnea(const ModelImpl& model, const Eigen::Vector3d& gravity_in_base, const S* r, const S* qd, const double* qdd,
          RneaBody<S>* work, S* tau) {
  const Body* bodies = model.bodies.data();
  const int nb = static_cast<int>(model.bodies.size());
  {
    RneaBody<S>& x = work[0];
    x.w = make3(qd[0], qd[1], qd[2]);
    x.v = make3(qd[3], qd[4], qd[5]);
    // Gravity as a fictitious upward acceleration of the base (Featherstone's trick).
    x.aw = make3(S(qdd[0]), S(qdd[1]), S(qdd[2]));
    x.av = make3(S(qdd[3] - gravity_in_base[0]), S(qdd[4] - gravity_in_base[1]), S(qdd[5] - gravity_in_base[2]));
    body_force(bodies[0], x);
  }
  for (int i = 1; i < nb; ++i) {
    const Body& body = bodies[i];
    const RneaBody<S>& parent = work[body.parent];
    RneaBody<S>& x = work[i];
    if constexpr (kComputeTransforms) joint_transform(body, r[i - 1], x);
    const S& dq = qd[5 + i];
    const double ddq = qdd[5 + i];
    // Parent's linear velocity/acceleration at the child origin.
    V3<S> v_at_child, a_at_child;
    if (body.revolute) {
      v_at_child = parent.v + cross(parent.w, body.p_tree);
      a_at_child = parent.av + cross(parent.aw, body.p_tree);
    } else {
      const V3<S> p{{x.p[0], x.p[1], x.p[2]}};
      v_at_child = parent.v + cross(parent.w, p);
      a_at_child = parent.av + cross(parent.aw, p);
    }
    x.w = to_child(body, x, parent.w);
    x.v = to_child(body, x, v_at_child);
    x.aw = to_child(body, x, parent.aw);
    x.av = to_child(body, x, a_at_child);
    // Joint motion S qd (S = (axis, 0) revolute, (0, axis) prismatic) and its velocity product.
    if (body.revolute) {
      add_axis(body, x.w, dq);
      add_axis(body, x.aw, ddq);
      add_cross_axis(body, x.aw, x.w, dq);
      add_cross_axis(body, x.av, x.v, dq);
    } else {
      add_axis(body, x.v, dq);
      add_axis(body, x.av, ddq);
      add_cross_axis(body, x.av, x.w, dq);
    }
    body_force(body, x);
  }
  for (int i = nb - 1; i >= 1; --i) {
    const Body& body = bodies[i];
    RneaBody<S>& x = work[i];
    tau[5 + i] = body.revolute ? dot_axis(body, x.n) : dot_axis(body, x.f);
    RneaBody<S>& parent = work[body.parent];
    const V3<S> Ef = to_parent(body, x, x.f);
    if (body.revolute) {
      parent.n += to_parent(body, x, x.n) + cross(body.p_tree, Ef);
    } else {
      const V3<S> p{{x.p[0], x.p[1], x.p[2]}};
      parent.n += to_parent(body, x, x.n) + cross(p, Ef);
    }
    parent.f += Ef;
  }
  for (int k = 0; k < 3; ++k) {
    tau[k] = work[0].n[k];
    tau[3 + k] = work[0].f[k];
  }
}

}  // namespace osprey::multibody::detail
