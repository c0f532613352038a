// Internal representation of Model and Data (not installed, not part of the public API).
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "osprey/multibody/model.hpp"

// Force-inlining of the small helpers of the recursions (GCC and Clang; plain inline elsewhere).
#if defined(__GNUC__)
#define OSPREY_MB_INLINE inline __attribute__((always_inline))
#define OSPREY_MB_LAMBDA_INLINE __attribute__((always_inline))
#else
#define OSPREY_MB_INLINE inline
#define OSPREY_MB_LAMBDA_INLINE
#endif

namespace osprey::multibody::detail {

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;

/// A plain 3-vector of scalar S for the recursions of rnea.hpp: no expression templates, so dual
/// numbers (dual.hpp) are combined one coordinate at a time without temporaries.
template <class S>
struct V3 {
  S c[3];
  S& operator[](int i) { return c[i]; }
  const S& operator[](int i) const { return c[i]; }
};

/// Per-body workspace of rnea() for scalar S.
template <class S>
struct RneaBody {
  Mat3<S> E;     // link frame in parent frame: rotation (general revolute axes; see Body::axis_index)
  Vec3<S> p;     // ... and position (prismatic joints; revolute ones use Body::p_tree)
  S c, s;        // cos and sin of the joint angle (revolute)
  V3<S> w, v;    // spatial velocity
  V3<S> aw, av;  // spatial acceleration (gravity included as a base acceleration)
  V3<S> n, f;    // spatial force transmitted by the joint
};

/// One body as the recursive algorithms need it: everything in the body's link frame, the joint
/// transform split so that E(r) = E_tree + sin(r) EK + (1 - cos(r)) EK2 (Rodrigues, revolute) or
/// p(r) = p_tree + E_axis r (prismatic) needs no matrix product at run time.
struct Body {
  int parent = -1;
  bool revolute = true;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  // Fast path for the common URDF case: a revolute joint whose origin has no rotation and whose
  // axis is +-e_k. Then E(r) = Rot(e_k, axis_sign r) and rotations cost 4 products, not 9.
  int axis_index = -1;  // k in {0, 1, 2}, or -1 for the general case
  double axis_sign = 1.0;
  int axis_a = 1, axis_b = 2;                            // (k + 1) % 3 and (k + 2) % 3: e_a x e_b = e_k
  Eigen::Matrix3d E_tree = Eigen::Matrix3d::Identity();  // link frame at r = 0 in parent frame
  Eigen::Vector3d p_tree = Eigen::Vector3d::Zero();
  Eigen::Matrix3d EK = Eigen::Matrix3d::Zero();      // E_tree hat(axis)
  Eigen::Matrix3d EK2 = Eigen::Matrix3d::Zero();     // E_tree hat(axis)^2
  Eigen::Vector3d E_axis = Eigen::Vector3d::Zero();  // E_tree axis
  // Spatial inertia about the link origin: I (w, v) = (I_O w + h x v, m v - h x w).
  double mass = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();  // mass * com
  Eigen::Matrix3d I_O = Eigen::Matrix3d::Zero();
  // The same inertia about the centre of mass, for the Newton-Euler form of rnea.hpp: centre of
  // mass com (zero for a massless body), rotational inertia I_C about it in link axes, and whether
  // I_C is diagonal (then I_C x costs 3 products, not 9).
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_C = Eigen::Matrix3d::Zero();
  bool I_C_diagonal = false;
};

/// Computes the derivatives D = d(M(r) a + b(q, v)) / d(r, v) at fixed a and R (columns: r then
/// v), TRANSPOSED: into the first n + nv rows of DT (any further rows are left alone), by
/// forward-mode AD; one implementation per dual-number width (inverse_dynamics_ad.cpp).
class InverseDynamicsDerivatives {
 public:
  virtual ~InverseDynamicsDerivatives() = default;
  virtual void compute(const ModelImpl& model, const Eigen::Vector3d& gravity_in_base, const Eigen::VectorXd& r,
                       const Eigen::VectorXd& v, const Eigen::VectorXd& a, Eigen::MatrixXd& DT) = 0;
};

/// Makes the AD workspace for a model (chooses the dual-number width from n).
std::unique_ptr<InverseDynamicsDerivatives> make_inverse_dynamics_derivatives(const ModelImpl& model);

struct ModelImpl {
  RobotDescription description;
  std::vector<Body> bodies;
  int n = 0, nv = 6, ndx = 12, nrot = 0, nu = 0;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  double total_mass = 0.0;
  Eigen::MatrixXd B;
  Eigen::VectorXd u_lower, u_upper, r_lower, r_upper;
  int tip_frame = 0;
};

/// s = sin(q), c = cos(q) in one call where the C library has sincos (glibc), the same values.
inline void sin_cos(double q, double& s, double& c) {
#if defined(__GLIBC__) && defined(_GNU_SOURCE)
  ::sincos(q, &s, &c);
#else
  s = std::sin(q);
  c = std::cos(q);
#endif
}

/// Pose (x.E, x.p) of a body's link frame in its parent's at joint position q, with x.c, x.s
/// (double only).
inline void joint_transform(const Body& b, double q, RneaBody<double>& x) {
  if (b.revolute) {
    sin_cos(q, x.s, x.c);
    x.E = b.E_tree + x.s * b.EK + (1.0 - x.c) * b.EK2;
    x.p = b.p_tree;
    x.s *= b.axis_sign;  // the fast path rotates about +e_k
  } else {
    x.E = b.E_tree;
    x.p = b.p_tree + b.E_axis * q;
  }
}

/// Composite rigid-body inertia about a link origin (same layout as Body's inertia).
struct CompositeInertia {
  double mass = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
};

struct DataImpl {
  const ModelImpl* owner = nullptr;
  std::vector<geometry::Pose> world, in_base;
  std::vector<RneaBody<double>> work;  // joint transforms and RNEA workspace
  std::vector<CompositeInertia> composite;
  Eigen::MatrixXd M;
  Eigen::MatrixXd L;           // Cholesky factor of M
  Eigen::VectorXd L_inv_diag;  // 1 / L_jj
  Eigen::VectorXd b, tau, vdot, zero_nv, rhs, v_next;
  // Linearization workspace.
  std::unique_ptr<InverseDynamicsDerivatives> ad;
  // (n + nv + nu, padded to a multiple of 8) x nv: [d(ID)/d(r, v) | B]^T, then (M^-1 [...])^T.
  Eigen::MatrixXd GT;
  // Finite-difference workspace.
  State x_plus, x_minus, y_plus, y_minus;
  Eigen::VectorXd dx, dy, u_pert;
};

}  // namespace osprey::multibody::detail
