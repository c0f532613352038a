// Floating-base multibody dynamics of a multirotor with an arm: immutable Model, workspace Data.
//
// State and tangent conventions (shared by every plugin; paper §II):
//  - q = (g, r): g = (R, p) in SE(3) is the pose of the base LINK frame in the world frame (world z
//    up, gravity along -z by default), r in R^n the joint positions.
//  - v = (V, rdot) in R^(6+n), V = (omega, nu) the body-fixed angular and linear velocity of the base
//    link frame at its origin, in base link axes: hat(V) = g^-1 gdot, paper (1)-(2). Order
//    (omega, nu, rdot) exactly as in the paper.
//  - Generalized forces are ordered alike: (torque about the base link origin, force, both in base
//    link axes, then joint torques/forces). Dynamics: M(r) vdot + b(q, v) = B u, paper (3).
//  - Controls u = (rotor speeds squared Omega_i^2 ..., joint torques ...), paper §II.
//  - Tangent vectors of the state x = (g, r, V, rdot) are dx = (dg, dr, dV, drdot) in R^(12+2n),
//    dg = (g^-1 delta g)^vee = (dtheta, dp) (right trivialization, (omega, nu) order), paper (15);
//    x + dx = (g cay(dg), r + dr, v + dv), paper (14).
//
// Model / data split: a Model is built once from a RobotDescription and never changes; a Data made
// by Model::create_data() holds every temporary. No algorithm below allocates memory (checked by
// tests), except where a comment says so. One Data must not be used by two threads at once; a Model
// may be shared freely.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "osprey/geometry/lie.hpp"
#include "osprey/multibody/description.hpp"
#include "osprey/multibody/model_error.hpp"

namespace osprey::multibody {

/// Standard gravity used by the paper [m/s^2].
inline constexpr double kStandardGravity = 9.81;

/// State x = (g, r, v) of the floating-base system; see the conventions at the top of this file.
struct State {
  geometry::Pose g;   ///< base link frame in world
  Eigen::VectorXd r;  ///< joint positions, size n
  Eigen::VectorXd v;  ///< (omega, nu, rdot), size 6 + n
};

class Data;

namespace detail {
struct ModelImpl;
struct DataImpl;
}  // namespace detail

/// Immutable multibody model: topology, mass properties, rotors, constant control matrix B.
/// Copies are cheap (shared, immutable implementation).
class Model {
 public:
  /// Validates `description` and builds the model.
  /// @param gravity gravity acceleration in the world frame [m/s^2].
  /// @throws ModelError if the description is inconsistent (bad tree order, zero axis, inertia not
  ///         symmetric positive definite, bad rotor constants, unknown tip frame, singular M, ...).
  explicit Model(RobotDescription description,
                 const Eigen::Vector3d& gravity = Eigen::Vector3d(0.0, 0.0, -kStandardGravity));

  // ---- sizes ------------------------------------------------------------------------------------
  int num_bodies() const;      ///< 1 + n (fixed-jointed links are merged)
  int num_joints() const;      ///< n
  int num_velocities() const;  ///< 6 + n
  int num_tangent() const;     ///< ndx = 12 + 2n
  int num_rotors() const;
  int num_controls() const;  ///< rotors + n

  // ---- parameters -------------------------------------------------------------------------------
  const RobotDescription& description() const;
  const Eigen::Vector3d& gravity() const;
  double total_mass() const;
  /// Constant control matrix B ((6+n) x (rotors+n)), paper §II: rotor column i is
  /// (c_i x k_t a_i + s_i k_m a_i, k_t a_i), the joint block is [0; I].
  const Eigen::MatrixXd& control_matrix() const;
  const Eigen::VectorXd& control_lower_bound() const;  ///< (min_speed^2 ..., -effort ...)
  const Eigen::VectorXd& control_upper_bound() const;  ///< (max_speed^2 ..., effort ...)
  const Eigen::VectorXd& joint_lower_limit() const;    ///< size n, may be -inf
  const Eigen::VectorXd& joint_upper_limit() const;    ///< size n, may be +inf
  /// Index of joint `name` in r (depth-first order of the tree). @throws ModelError with a
  /// suggestion if there is no such joint.
  int joint_index(const std::string& name) const;
  /// Index of the frame `name` (every URDF link is a frame). @throws ModelError with a suggestion.
  int frame_id(const std::string& name) const;
  int tip_frame_id() const;  ///< the gripper tip frame
  /// Identity base pose, r = 0 clamped into the joint limits, zero velocity. Allocates.
  State neutral_state() const;
  /// A workspace for this model. Allocates; do it once.
  Data create_data() const;

  // ---- kinematics -------------------------------------------------------------------------------
  /// Poses of every body: in world (g_i = g g_0i(r)) and relative to the base link (g_0i(r)).
  /// Read them with Data::body_pose / Data::body_pose_in_base.
  void forward_kinematics(Data& data, const geometry::Pose& g, const Eigen::Ref<const Eigen::VectorXd>& r) const;
  /// World pose of a frame; valid after forward_kinematics on `data`.
  geometry::Pose frame_pose(const Data& data, int frame) const;
  /// World centre of mass at (g, r); runs forward_kinematics on `data`.
  Eigen::Vector3d center_of_mass(Data& data, const geometry::Pose& g, const Eigen::Ref<const Eigen::VectorXd>& r) const;

  // ---- dynamics, paper (3)-(4) --------------------------------------------------------------------
  /// Mass matrix M(r) of paper (4) by the composite rigid body algorithm -> Data::mass_matrix.
  void compute_mass_matrix(Data& data, const Eigen::Ref<const Eigen::VectorXd>& r) const;
  /// Bias b(q, v) (Coriolis, centripetal, gravity) by recursive Newton-Euler with vdot = 0
  /// -> Data::bias. Depends on g only through its rotation R.
  void compute_bias(Data& data, const Eigen::Matrix3d& R, const Eigen::Ref<const Eigen::VectorXd>& r,
                    const Eigen::Ref<const Eigen::VectorXd>& v) const;
  /// Inverse dynamics M(r) a + b(q, v) -> Data::generalized_forces.
  void inverse_dynamics(Data& data, const Eigen::Matrix3d& R, const Eigen::Ref<const Eigen::VectorXd>& r,
                        const Eigen::Ref<const Eigen::VectorXd>& v, const Eigen::Ref<const Eigen::VectorXd>& a) const;
  /// Forward dynamics vdot = M(r)^-1 (B u - b(q, v)) -> Data::acceleration (also leaves M, its
  /// Cholesky factor and b in `data`).
  void forward_dynamics(Data& data, const Eigen::Matrix3d& R, const Eigen::Ref<const Eigen::VectorXd>& r,
                        const Eigen::Ref<const Eigen::VectorXd>& v, const Eigen::Ref<const Eigen::VectorXd>& u) const;

  // ---- discrete dynamics, paper (5)-(7), (15) --------------------------------------------------
  /// One semi-implicit step: v' = v + dt M(r)^-1 (B u - b(q, v)) (7), r' = r + dt rdot' (6),
  /// g' = g cay(dt V') (5). `x_next` must have the model's sizes; it may be `x` itself.
  void step(Data& data, const State& x, const Eigen::Ref<const Eigen::VectorXd>& u, double dt, State& x_next) const;
  /// Exact Jacobians of step() in trivialized coordinates, paper (15): dx' = A dx + B_k du with
  /// A (ndx x ndx) and B_k (ndx x nu). Analytic chain rule around the step, with the derivatives of
  /// inverse dynamics by forward-mode automatic differentiation (see linearization.cpp).
  void linearize(Data& data, const State& x, const Eigen::Ref<const Eigen::VectorXd>& u, double dt,
                 Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B) const;
  /// The same Jacobians by central finite differences with the overloaded operators (13), (14),
  /// paper §III-D; reference and fallback for linearize(). State directions use the step `eps`,
  /// control j uses eps * max(1, |u_j|) (rotor inputs are speeds squared, ~1e5).
  void linearize_finite_differences(Data& data, const State& x, const Eigen::Ref<const Eigen::VectorXd>& u, double dt,
                                    Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B,
                                    double eps = 1e-6) const;

  // ---- state manifold, paper (13)-(14) ---------------------------------------------------------
  /// out = x + dx = (g cay(dg), r + dr, v + dv). `out` may be `x`.
  void integrate(const State& x, const Eigen::Ref<const Eigen::VectorXd>& dx, State& out) const;
  /// dx = x1 - x0 = (cay^-1(g0^-1 g1), r1 - r0, v1 - v0).
  void difference(const State& x0, const State& x1, Eigen::Ref<Eigen::VectorXd> dx) const;

  // ---- helpers --------------------------------------------------------------------------------
  /// Controls that hold the system still with the base level (R = I), v = 0 and joints at r:
  /// minimum-norm rotor inputs and the joint holding torques, so that forward_dynamics gives
  /// vdot = 0 (the rotor inputs by hover_rotor_inputs, osprey/multibody/hover.hpp). Allocates (not
  /// for hot loops).
  /// @throws ModelError if the rotors cannot produce the needed wrench.
  Eigen::VectorXd hover_controls(Data& data, const Eigen::Ref<const Eigen::VectorXd>& r) const;

 private:
  std::shared_ptr<const detail::ModelImpl> impl_;
};

/// Workspace of one Model: every temporary of the algorithms, sized once. Results of the last call
/// are readable here.
class Data {
 public:
  Data(Data&&) noexcept;
  Data& operator=(Data&&) noexcept;
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;
  ~Data();

  /// World pose g_i of body i's link frame (after forward_kinematics).
  const geometry::Pose& body_pose(int body) const;
  /// Pose g_0i(r) of body i's link frame in the base link frame (after forward_kinematics).
  const geometry::Pose& body_pose_in_base(int body) const;
  /// M(r) (after compute_mass_matrix, forward_dynamics, step or linearize).
  const Eigen::MatrixXd& mass_matrix() const;
  /// b(q, v) (after compute_bias, forward_dynamics, step or linearize).
  const Eigen::VectorXd& bias() const;
  /// M a + b (after inverse_dynamics).
  const Eigen::VectorXd& generalized_forces() const;
  /// vdot (after forward_dynamics, step or linearize).
  const Eigen::VectorXd& acceleration() const;

 private:
  friend class Model;
  explicit Data(std::unique_ptr<detail::DataImpl> impl);
  std::unique_ptr<detail::DataImpl> impl_;
};

}  // namespace osprey::multibody
