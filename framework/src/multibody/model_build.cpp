// Model construction: a validated RobotDescription (validation.cpp) turned into the recursions'
// bodies (model_impl.hpp), the joint and control bounds and the constant control matrix B.
#include <utility>
#include <vector>

#include "cholesky.hpp"
#include "model_impl.hpp"
#include "osprey/format.hpp"
#include "osprey/multibody/model.hpp"
#include "validation.hpp"

namespace osprey::multibody {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using geometry::hat;

namespace {

/// Spatial inertia of a body about its link origin from mass, COM and inertia about the COM.
void set_inertia(detail::Body& body, const InertiaDescription& in) {
  body.mass = in.mass;
  body.h = in.mass * in.com;
  const Matrix3d C = hat(in.com);
  body.I_O = in.rotational - in.mass * C * C;
  body.I_O = (0.5 * (body.I_O + body.I_O.transpose())).eval();  // exactly symmetric (CRBA relies on it)
  body.com = in.mass > 0.0 ? Vector3d(in.com) : Vector3d::Zero();
  body.I_C = 0.5 * (in.rotational + in.rotational.transpose());
  body.I_C_diagonal = body.I_C(0, 1) == 0.0 && body.I_C(0, 2) == 0.0 && body.I_C(1, 2) == 0.0;
}

/// The joint of body i > 0: axis, the Rodrigues split of its transform and the axis-aligned fast
/// path (model_impl.hpp, Body).
void set_joint(detail::Body& body, const BodyDescription& b) {
  body.revolute = b.joint_type == JointType::kRevolute;
  body.axis = b.joint_axis.normalized();
  body.E_tree = b.joint_origin.R;
  body.p_tree = b.joint_origin.p;
  const Matrix3d K = hat(body.axis);
  body.EK = body.E_tree * K;
  body.EK2 = body.E_tree * K * K;
  body.E_axis = body.E_tree * body.axis;
  body.axis_index = -1;
  if (body.revolute && body.E_tree == Matrix3d::Identity()) {
    for (int k = 0; k < 3; ++k) {
      const Vector3d e = Vector3d::Unit(k);
      if (body.axis == e || body.axis == -e) {
        body.axis_index = k;
        body.axis_a = (k + 1) % 3;
        body.axis_b = (k + 2) % 3;
        body.axis_sign = body.axis.dot(e);
      }
    }
  }
}

/// Sizes, bodies, total mass, joint limits and the joint torque bounds.
void build_bodies(detail::ModelImpl& m) {
  const RobotDescription& d = m.description;
  const int nb = static_cast<int>(d.bodies.size());
  m.n = nb - 1;
  m.nv = 6 + m.n;
  m.ndx = 12 + 2 * m.n;
  m.nrot = static_cast<int>(d.rotors.size());
  m.nu = m.nrot + m.n;
  m.bodies.resize(static_cast<std::size_t>(nb));
  m.total_mass = 0.0;
  m.r_lower.resize(m.n);
  m.r_upper.resize(m.n);
  m.u_lower.resize(m.nu);
  m.u_upper.resize(m.nu);
  for (int i = 0; i < nb; ++i) {
    const BodyDescription& b = d.bodies[static_cast<std::size_t>(i)];
    detail::Body& body = m.bodies[static_cast<std::size_t>(i)];
    body.parent = b.parent;
    set_inertia(body, b.inertia);
    m.total_mass += b.inertia.mass;
    if (i == 0) continue;
    set_joint(body, b);
    m.r_lower[i - 1] = b.position_lower;
    m.r_upper[i - 1] = b.position_upper;
    m.u_lower[m.nrot + i - 1] = -b.effort_limit;
    m.u_upper[m.nrot + i - 1] = b.effort_limit;
  }
  if (!(m.total_mass > 0.0)) detail::fail(d, "total mass must be positive");
}

/// Constant control matrix B, paper §II: rotor i pushes k_t a_i at c_i and twists s_i k_m a_i;
/// and the rotor bounds (speeds squared).
void build_control_matrix(detail::ModelImpl& m) {
  const RobotDescription& d = m.description;
  m.B = MatrixXd::Zero(m.nv, m.nu);
  for (int i = 0; i < m.nrot; ++i) {
    const RotorDescription& r = d.rotors[static_cast<std::size_t>(i)];
    const Vector3d a = r.axis.normalized();
    m.B.col(i).head<3>() = r.position.cross(r.thrust_constant * a) + r.spin * r.moment_constant * a;
    m.B.col(i).segment<3>(3) = r.thrust_constant * a;
    m.u_lower[i] = r.min_speed * r.min_speed;
    m.u_upper[i] = r.max_speed * r.max_speed;
  }
  m.B.bottomRightCorner(m.n, m.n).setIdentity();
}

/// The rotors' greatest total thrust (all at max_speed, their axes aligned at best) must carry the
/// weight: else no control hovers, and a solver or controller could only fail later, unclearly.
void check_can_hover(const RobotDescription& d, const Vector3d& gravity) {
  double mass = 0.0, thrust = 0.0;
  for (const BodyDescription& b : d.bodies) mass += b.inertia.mass;
  for (const RotorDescription& r : d.rotors) thrust += r.thrust_constant * r.max_speed * r.max_speed;
  const double weight = mass * gravity.norm();
  if (d.rotors.empty() || thrust >= weight) return;
  detail::fail(d,
               "the rotors cannot hover the robot: their greatest total thrust (sum of thrust_constant * "
               "max_speed^2) is " +
                   format_significant(thrust) + " N, below its weight " + format_significant(weight) + " N (" +
                   format_significant(mass) + " kg at " + format_significant(gravity.norm()) +
                   " m/s^2); raise max_speed or thrust_constant");
}

}  // namespace

Model::Model(RobotDescription description, const Vector3d& gravity) {
  auto impl = std::make_shared<detail::ModelImpl>();
  impl->description = std::move(description);
  if (!gravity.allFinite()) detail::fail(impl->description, "gravity must be finite");
  impl->gravity = gravity;
  impl->tip_frame = detail::validate_description(impl->description);
  check_can_hover(impl->description, gravity);
  build_bodies(*impl);
  build_control_matrix(*impl);
  impl_ = std::move(impl);
  // M(r) must be positive definite; it fails only if a joint moves no mass or inertia.
  Data data = create_data();
  const State x = neutral_state();
  compute_mass_matrix(data, x.r);
  const MatrixXd& M = data.mass_matrix();
  for (int j = 0; j < impl_->n; ++j) {
    if (!(M(6 + j, 6 + j) > 1e-12)) {
      detail::fail(impl_->description, "joint '" +
                                           impl_->description.bodies[static_cast<std::size_t>(j) + 1].joint_name +
                                           "' moves no mass or inertia: the mass matrix is singular");
    }
  }
  MatrixXd L = M;
  VectorXd inv_diag(M.rows());
  if (!detail::cholesky_factor(M, L, inv_diag)) {
    detail::fail(impl_->description, "the mass matrix is not positive definite at the neutral configuration");
  }
}

}  // namespace osprey::multibody
