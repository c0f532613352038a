// Model construction, kinematics, mass matrix (CRBA), bias (RNEA), forward dynamics and the
// discrete step of paper (5)-(7).
#include "osprey/multibody/model.hpp"

#include <cmath>
#include <cstring>
#include <sstream>
#include <type_traits>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "model_impl.hpp"
#include "osprey/multibody/loader.hpp"
#include "rnea.hpp"
#include "validation.hpp"

namespace osprey::multibody {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using geometry::hat;
using geometry::Pose;

namespace {

/// Always-on check of a caller's argument (cheap; the message is built only on failure).
inline void require(bool ok, const char* function, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("osprey::multibody::Model::") + function + ": " + what);
}

std::string where(const RobotDescription& d) {
  if (!d.source.empty()) return d.source + ": ";
  return "robot description '" + d.name + "': ";
}

[[noreturn]] void fail(const RobotDescription& d, const std::string& message) { throw ModelError(where(d) + message); }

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

void validate_and_build(detail::ModelImpl& m) {
  const RobotDescription& d = m.description;
  if (d.bodies.empty()) fail(d, "expected at least one body (the floating base)");
  if (d.bodies[0].parent != -1) fail(d, "bodies[0] must be the floating base (parent -1)");
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    const BodyDescription& b = d.bodies[i];
    const std::string body = "body '" + b.name + "': ";
    if (const std::string p = detail::inertia_problem(b.inertia); !p.empty()) fail(d, body + p);
    if (i == 0) continue;
    if (b.parent < 0 || b.parent >= static_cast<int>(i)) {
      fail(d, body + "parent index must refer to an earlier body (tree in topological order)");
    }
    if (const std::string p = detail::rotation_problem(b.joint_origin.R); !p.empty()) {
      fail(d, body + "joint origin: " + p);
    }
    if (!b.joint_origin.p.allFinite()) fail(d, body + "joint origin position must be finite");
    if (!b.joint_axis.allFinite() || b.joint_axis.norm() < 1e-9) {
      fail(d, body + "joint '" + b.joint_name + "' needs a non-zero axis");
    }
    if (!(b.position_lower <= b.position_upper)) {
      fail(d, body + "joint '" + b.joint_name + "' needs lower limit <= upper limit");
    }
    if (!(b.effort_limit > 0.0) || !std::isfinite(b.effort_limit)) {
      fail(d, body + "joint '" + b.joint_name +
                  "' needs a finite positive torque/force limit (URDF <limit effort> or YAML "
                  "joint_torque_limits)");
    }
  }
  for (std::size_t i = 0; i < d.rotors.size(); ++i) {
    const RotorDescription& r = d.rotors[i];
    const std::string rotor = "rotor '" + r.name + "': ";
    if (!r.position.allFinite()) fail(d, rotor + "position must be finite");
    if (!r.axis.allFinite() || r.axis.norm() < 1e-9) fail(d, rotor + "axis must be non-zero");
    if (r.spin != 1 && r.spin != -1) fail(d, rotor + "spin must be +1 or -1");
    if (!(r.thrust_constant > 0.0) || !std::isfinite(r.thrust_constant)) {
      fail(d, rotor + "thrust_constant must be > 0");
    }
    if (!(r.moment_constant >= 0.0) || !std::isfinite(r.moment_constant)) {
      fail(d, rotor + "moment_constant must be >= 0");
    }
    if (!(r.min_speed >= 0.0 && r.min_speed < r.max_speed && std::isfinite(r.max_speed))) {
      fail(d, rotor + "speeds must satisfy 0 <= min_speed < max_speed < inf");
    }
  }
  std::vector<std::string> frame_names;
  for (const FrameDescription& f : d.frames) {
    if (f.body < 0 || f.body >= static_cast<int>(d.bodies.size())) {
      fail(d, "frame '" + f.name + "': body index out of range");
    }
    for (const std::string& other : frame_names) {
      if (other == f.name) fail(d, "frame name '" + f.name + "' is used twice");
    }
    frame_names.push_back(f.name);
  }
  m.tip_frame = -1;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    if (d.frames[i].name == d.tip_frame) m.tip_frame = static_cast<int>(i);
  }
  if (m.tip_frame < 0) {
    std::string message = "tip link '" + d.tip_frame + "' is not a link of the model";
    if (const std::string near = nearest_name(d.tip_frame, frame_names); !near.empty()) {
      message += "; did you mean '" + near + "'?";
    }
    fail(d, message);
  }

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
    m.r_lower[i - 1] = b.position_lower;
    m.r_upper[i - 1] = b.position_upper;
    m.u_lower[m.nrot + i - 1] = -b.effort_limit;
    m.u_upper[m.nrot + i - 1] = b.effort_limit;
  }
  if (!(m.total_mass > 0.0)) fail(d, "total mass must be positive");

  // Constant control matrix B, paper §II: rotor i pushes k_t a_i at c_i and twists s_i k_m a_i.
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

}  // namespace

// ---- Model: construction and parameters ----------------------------------------------------------

Model::Model(RobotDescription description, const Vector3d& gravity) {
  auto impl = std::make_shared<detail::ModelImpl>();
  impl->description = std::move(description);
  if (!gravity.allFinite()) fail(impl->description, "gravity must be finite");
  impl->gravity = gravity;
  validate_and_build(*impl);
  impl_ = std::move(impl);
  // M(r) must be positive definite; it fails only if a joint moves no mass or inertia.
  Data data = create_data();
  const State x = neutral_state();
  compute_mass_matrix(data, x.r);
  const MatrixXd& M = data.mass_matrix();
  for (int j = 0; j < impl_->n; ++j) {
    if (!(M(6 + j, 6 + j) > 1e-12)) {
      fail(impl_->description, "joint '" + impl_->description.bodies[static_cast<std::size_t>(j + 1)].joint_name +
                                   "' moves no mass or inertia: the mass matrix is singular");
    }
  }
  MatrixXd L = M;
  VectorXd inv_diag(M.rows());
  if (!detail::cholesky_factor(M, L, inv_diag)) {
    fail(impl_->description, "the mass matrix is not positive definite at the neutral configuration");
  }
}

int Model::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }
int Model::num_joints() const { return impl_->n; }
int Model::num_velocities() const { return impl_->nv; }
int Model::num_tangent() const { return impl_->ndx; }
int Model::num_rotors() const { return impl_->nrot; }
int Model::num_controls() const { return impl_->nu; }
const RobotDescription& Model::description() const { return impl_->description; }
const Vector3d& Model::gravity() const { return impl_->gravity; }
double Model::total_mass() const { return impl_->total_mass; }
const MatrixXd& Model::control_matrix() const { return impl_->B; }
const VectorXd& Model::control_lower_bound() const { return impl_->u_lower; }
const VectorXd& Model::control_upper_bound() const { return impl_->u_upper; }
const VectorXd& Model::joint_lower_limit() const { return impl_->r_lower; }
const VectorXd& Model::joint_upper_limit() const { return impl_->r_upper; }
int Model::tip_frame_id() const { return impl_->tip_frame; }

int Model::joint_index(const std::string& name) const {
  std::vector<std::string> names;
  const auto& bodies = impl_->description.bodies;
  for (std::size_t i = 1; i < bodies.size(); ++i) {
    if (bodies[i].joint_name == name) return static_cast<int>(i) - 1;
    names.push_back(bodies[i].joint_name);
  }
  std::string message = where(impl_->description) + "no joint named '" + name + "'";
  if (const std::string near = nearest_name(name, names); !near.empty()) {
    message += "; did you mean '" + near + "'?";
  }
  throw ModelError(message);
}

int Model::frame_id(const std::string& name) const {
  std::vector<std::string> names;
  const auto& frames = impl_->description.frames;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].name == name) return static_cast<int>(i);
    names.push_back(frames[i].name);
  }
  std::string message = where(impl_->description) + "no frame named '" + name + "'";
  if (const std::string near = nearest_name(name, names); !near.empty()) {
    message += "; did you mean '" + near + "'?";
  }
  throw ModelError(message);
}

State Model::neutral_state() const {
  State x;
  x.r = VectorXd::Zero(impl_->n).cwiseMax(impl_->r_lower).cwiseMin(impl_->r_upper);
  x.v = VectorXd::Zero(impl_->nv);
  return x;
}

Data Model::create_data() const {
  const detail::ModelImpl& m = *impl_;
  auto d = std::make_unique<detail::DataImpl>();
  const auto nb = m.bodies.size();
  d->owner = &m;
  d->world.assign(nb, Pose::Identity());
  d->in_base.assign(nb, Pose::Identity());
  d->work.resize(nb);
  d->composite.resize(nb);
  d->M = MatrixXd::Zero(m.nv, m.nv);
  d->L = MatrixXd::Identity(m.nv, m.nv);
  d->L_inv_diag = VectorXd::Ones(m.nv);
  d->b = VectorXd::Zero(m.nv);
  d->tau = VectorXd::Zero(m.nv);
  d->vdot = VectorXd::Zero(m.nv);
  d->zero_nv = VectorXd::Zero(m.nv);
  d->rhs = VectorXd::Zero(m.nv);
  d->v_next = VectorXd::Zero(m.nv);
  d->ad = detail::make_inverse_dynamics_derivatives(m);
  // Rows: r, v, u directions, padded with zero rows to a multiple of 8 for the row solve.
  d->GT = MatrixXd::Zero((m.n + m.nv + m.nu + 7) / 8 * 8, m.nv);
  const State x = neutral_state();
  d->x_plus = x;
  d->x_minus = x;
  d->y_plus = x;
  d->y_minus = x;
  d->dx = VectorXd::Zero(m.ndx);
  d->dy = VectorXd::Zero(m.ndx);
  d->u_pert = VectorXd::Zero(m.nu);
  return Data(std::move(d));
}

// ---- kinematics ------------------------------------------------------------------------------------

void Model::forward_kinematics(Data& data, const Pose& g, const Eigen::Ref<const VectorXd>& r) const {
  detail::DataImpl& d = *data.impl_;
  const detail::ModelImpl& m = *impl_;
  require(d.owner == &m, "forward_kinematics", "data was created by another model");
  require(r.size() == m.n, "forward_kinematics", "r has the wrong size");
  d.in_base[0] = Pose::Identity();
  d.world[0] = g;
  for (std::size_t i = 1; i < m.bodies.size(); ++i) {
    const detail::Body& body = m.bodies[i];
    detail::RneaBody<double>& w = d.work[i];
    detail::joint_transform(body, r[static_cast<Eigen::Index>(i) - 1], w);
    const Pose& parent = d.in_base[static_cast<std::size_t>(body.parent)];
    Pose& x = d.in_base[i];
    x.R.noalias() = parent.R * w.E;
    x.p = parent.p;
    x.p.noalias() += parent.R * w.p;
    d.world[i].R.noalias() = g.R * x.R;
    d.world[i].p = g.p;
    d.world[i].p.noalias() += g.R * x.p;
  }
}

Pose Model::frame_pose(const Data& data, int frame) const {
  const detail::DataImpl& d = *data.impl_;
  require(d.owner == impl_.get(), "frame_pose", "data was created by another model");
  require(frame >= 0 && frame < static_cast<int>(impl_->description.frames.size()), "frame_pose",
          "frame id out of range");
  const FrameDescription& f = impl_->description.frames[static_cast<std::size_t>(frame)];
  return d.world[static_cast<std::size_t>(f.body)] * f.placement;
}

Vector3d Model::center_of_mass(Data& data, const Pose& g, const Eigen::Ref<const VectorXd>& r) const {
  forward_kinematics(data, g, r);
  Vector3d sum = Vector3d::Zero();
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) {
    const detail::Body& body = impl_->bodies[i];
    const Pose& x = data.impl_->world[i];
    sum += body.mass * x.p + x.R * body.h;
  }
  return sum / impl_->total_mass;
}

// ---- dynamics ----------------------------------------------------------------------------------------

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

/// Composite rigid body algorithm: M(r) of paper (4), using the joint transforms in d.work.
void crba(const detail::ModelImpl& m, detail::DataImpl& d) {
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

/// Double-precision RNEA using the generic template on a scratch RneaBody array built over d.work.
void rnea_double(const detail::ModelImpl& m, detail::DataImpl& d, const Matrix3d& R,
                 const Eigen::Ref<const VectorXd>& r, const Eigen::Ref<const VectorXd>& v, const double* a,
                 VectorXd& tau);

}  // namespace

void Model::compute_mass_matrix(Data& data, const Eigen::Ref<const VectorXd>& r) const {
  detail::DataImpl& d = *data.impl_;
  require(d.owner == impl_.get(), "compute_mass_matrix", "data was created by another model");
  require(r.size() == impl_->n, "compute_mass_matrix", "r has the wrong size");
  update_joint_transforms(*impl_, d, r);
  crba(*impl_, d);
}

void Model::compute_bias(Data& data, const Matrix3d& R, const Eigen::Ref<const VectorXd>& r,
                         const Eigen::Ref<const VectorXd>& v) const {
  detail::DataImpl& d = *data.impl_;
  require(d.owner == impl_.get(), "compute_bias", "data was created by another model");
  require(r.size() == impl_->n && v.size() == impl_->nv, "compute_bias", "r or v has the wrong size");
  update_joint_transforms(*impl_, d, r);
  rnea_double(*impl_, d, R, r, v, d.zero_nv.data(), d.b);
}

void Model::inverse_dynamics(Data& data, const Matrix3d& R, const Eigen::Ref<const VectorXd>& r,
                             const Eigen::Ref<const VectorXd>& v, const Eigen::Ref<const VectorXd>& a) const {
  detail::DataImpl& d = *data.impl_;
  require(d.owner == impl_.get(), "inverse_dynamics", "data was created by another model");
  require(r.size() == impl_->n && v.size() == impl_->nv && a.size() == impl_->nv, "inverse_dynamics",
          "r, v or a has the wrong size");
  update_joint_transforms(*impl_, d, r);
  d.rhs = a;  // a may not be contiguous-double-backed in general; copy (no allocation, same size)
  rnea_double(*impl_, d, R, r, v, d.rhs.data(), d.tau);
}

void Model::forward_dynamics(Data& data, const Matrix3d& R, const Eigen::Ref<const VectorXd>& r,
                             const Eigen::Ref<const VectorXd>& v, const Eigen::Ref<const VectorXd>& u) const {
  detail::DataImpl& d = *data.impl_;
  const detail::ModelImpl& m = *impl_;
  require(d.owner == &m, "forward_dynamics", "data was created by another model");
  require(r.size() == m.n && v.size() == m.nv && u.size() == m.nu, "forward_dynamics", "r, v or u has the wrong size");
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
  require(x_next.r.size() == m.n && x_next.v.size() == m.nv, "step", "x_next has the wrong size");
  forward_dynamics(data, x.g.R, x.r, x.v, u);
  detail::DataImpl& d = *data.impl_;
  d.v_next = x.v + dt * d.vdot;              // (7)
  x_next.r = x.r + dt * d.v_next.tail(m.n);  // (6)
  const geometry::Vector6 xi = dt * d.v_next.head<6>();
  x_next.g = x.g * geometry::cay(xi);  // (5)
  x_next.v = d.v_next;
}

void Model::integrate(const State& x, const Eigen::Ref<const VectorXd>& dx, State& out) const {
  const detail::ModelImpl& m = *impl_;
  require(dx.size() == m.ndx && x.r.size() == m.n && out.r.size() == m.n && out.v.size() == m.nv, "integrate",
          "size mismatch");
  out.g = x.g * geometry::cay(dx.head<6>());
  out.r = x.r + dx.segment(6, m.n);
  out.v = x.v + dx.tail(m.nv);
}

void Model::difference(const State& x0, const State& x1, Eigen::Ref<VectorXd> dx) const {
  const detail::ModelImpl& m = *impl_;
  require(dx.size() == m.ndx && x0.r.size() == m.n && x1.r.size() == m.n, "difference", "size mismatch");
  dx.head<6>() = geometry::lift(x1.g, x0.g);
  dx.segment(6, m.n) = x1.r - x0.r;
  dx.tail(m.nv) = x1.v - x0.v;
}

VectorXd Model::hover_controls(Data& data, const Eigen::Ref<const VectorXd>& r) const {
  const detail::ModelImpl& m = *impl_;
  const VectorXd v = VectorXd::Zero(m.nv);
  compute_bias(data, Matrix3d::Identity(), r, v);
  const VectorXd& b = data.bias();
  VectorXd u(m.nu);
  const MatrixXd Bb = m.B.topLeftCorner(6, m.nrot);
  u.head(m.nrot) = Bb.completeOrthogonalDecomposition().solve(b.head<6>());
  u.tail(m.n) = b.tail(m.n);
  const double residual = (Bb * u.head(m.nrot) - b.head<6>()).norm();
  if (!(residual <= 1e-9 * std::max(1.0, b.head<6>().norm()))) {
    std::ostringstream out;
    out << "the rotors cannot hold the base still at this joint configuration (wrench residual " << residual << ")";
    fail(m.description, out.str());
  }
  return u;
}

namespace {

void rnea_double(const detail::ModelImpl& m, detail::DataImpl& d, const Matrix3d& R,
                 const Eigen::Ref<const VectorXd>& r, const Eigen::Ref<const VectorXd>& v, const double* a,
                 VectorXd& tau) {
  // Gravity in base link axes: R^T g.
  const Vector3d gravity_in_base = R.transpose() * m.gravity;
  detail::rnea<false>(m, gravity_in_base, r.data(), v.data(), a, d.work.data(), tau.data());
}

}  // namespace

// ---- Cholesky ----------------------------------------------------------------------------------

// Right-looking / axpy forms: the inner loops are independent updates over contiguous columns, not
// one long dependency chain. The sizes of the shipped models (6 + n <= 14) get instantiations with
// a compile-time size, completely unrolled by unroll<> below (straight-line code, constant
// offsets); larger models use plain loops with run-time n. The factor keeps 1 / L_jj so that the
// solves multiply instead of divide. Multi-column solves work on two columns at a time in one
// SSE2 register (GCC/Clang vector extension; SSE2 is part of x86-64, no -march needed).
namespace {

/// f(integral_constant<int, B>), ..., f(integral_constant<int, E - 1>), inlined.
template <int B, int E, class F>
OSPREY_MB_INLINE void unroll(F&& f) {
  if constexpr (B < E) {
    f(std::integral_constant<int, B>{});
    unroll<B + 1, E>(f);
  }
}

template <int kN>
bool cholesky_factor_fixed(const double* M, double* L, double* inv_diag) {
  constexpr int n = kN;
  bool ok = true;
  std::memcpy(L, M, sizeof(double) * n * n);
  unroll<0, n>([&](auto J) OSPREY_MB_LAMBDA_INLINE {
    constexpr int j = decltype(J)::value;
    double* col_j = L + j * n;
    const double d = col_j[j];
    if (!(d > 0.0)) ok = false;
    const double ljj = std::sqrt(d);
    const double inv = 1.0 / ljj;
    col_j[j] = ljj;
    inv_diag[j] = inv;
    unroll<j + 1, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE { col_j[decltype(I)::value] *= inv; });
    unroll<j + 1, n>([&](auto K) OSPREY_MB_LAMBDA_INLINE {
      constexpr int k = decltype(K)::value;
      double* col_k = L + k * n;
      const double f = col_j[k];
      unroll<k, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE {
        constexpr int i = decltype(I)::value;
        col_k[i] -= col_j[i] * f;
      });
    });
  });
  return ok;
}

bool cholesky_factor_dynamic(const double* M, double* L, double* inv_diag, Eigen::Index n) {
  for (Eigen::Index k = 0; k < n * n; ++k) L[k] = M[k];
  for (Eigen::Index j = 0; j < n; ++j) {
    double* col_j = L + j * n;
    const double d = col_j[j];
    if (!(d > 0.0)) return false;
    const double ljj = std::sqrt(d);
    const double inv = 1.0 / ljj;
    col_j[j] = ljj;
    inv_diag[j] = inv;
    for (Eigen::Index i = j + 1; i < n; ++i) col_j[i] *= inv;
    for (Eigen::Index k = j + 1; k < n; ++k) {  // trailing update, lower triangle only
      double* col_k = L + k * n;
      const double f = col_j[k];
      for (Eigen::Index i = k; i < n; ++i) col_k[i] -= col_j[i] * f;
    }
  }
  return true;
}

/// Solves L L^T x = b in place; T is double (one column) or a two-column SIMD pair.
template <int kN, class T>
OSPREY_MB_INLINE void cholesky_solve_fixed(const double* L, const double* inv_diag, T* x) {
  constexpr int n = kN;
  unroll<0, n>([&](auto J) OSPREY_MB_LAMBDA_INLINE {  // L y = b, column by column
    constexpr int j = decltype(J)::value;
    const double* col = L + j * n;
    const T xj = x[j] * inv_diag[j];
    x[j] = xj;
    unroll<j + 1, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE {
      constexpr int i = decltype(I)::value;
      x[i] -= col[i] * xj;
    });
  });
  unroll<0, n>([&](auto JR) OSPREY_MB_LAMBDA_INLINE {  // L^T x = y: column j of L is row j of L^T
    constexpr int j = n - 1 - decltype(JR)::value;
    const double* col = L + j * n;
    T s = x[j];
    unroll<j + 1, n>([&](auto I) OSPREY_MB_LAMBDA_INLINE {
      constexpr int i = decltype(I)::value;
      s -= col[i] * x[i];
    });
    x[j] = s * inv_diag[j];
  });
}

void cholesky_solve_dynamic(const double* L, const double* inv_diag, double* x, Eigen::Index n) {
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* col = L + j * n;
    x[j] *= inv_diag[j];
    const double xj = x[j];
    for (Eigen::Index i = j + 1; i < n; ++i) x[i] -= col[i] * xj;
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* col = L + j * n;
    double s = x[j];
    for (Eigen::Index i = j + 1; i < n; ++i) s -= col[i] * x[i];
    x[j] = s * inv_diag[j];
  }
}

#if defined(__GNUC__)
using Pair = double __attribute__((vector_size(16)));
#endif

template <int kN>
void cholesky_solve_columns(const double* L, const double* inv_diag, double* B, Eigen::Index cols,
                            Eigen::Index stride) {
  Eigen::Index c = 0;
#if defined(__GNUC__)
  for (; c + 1 < cols; c += 2) {
    double* b0 = B + c * stride;
    double* b1 = b0 + stride;
    Pair x[kN];
    for (int i = 0; i < kN; ++i) x[i] = Pair{b0[i], b1[i]};
    cholesky_solve_fixed<kN>(L, inv_diag, x);
    for (int i = 0; i < kN; ++i) {
      b0[i] = x[i][0];
      b1[i] = x[i][1];
    }
  }
#endif
  for (; c < cols; ++c) cholesky_solve_fixed<kN>(L, inv_diag, B + c * stride);
}

template <class F>
decltype(auto) dispatch_size(Eigen::Index n, F&& f) {
  switch (n) {
    case 6: return f(std::integral_constant<int, 6>{});
    case 7: return f(std::integral_constant<int, 7>{});
    case 8: return f(std::integral_constant<int, 8>{});
    case 9: return f(std::integral_constant<int, 9>{});
    case 10: return f(std::integral_constant<int, 10>{});
    case 11: return f(std::integral_constant<int, 11>{});
    case 12: return f(std::integral_constant<int, 12>{});
    case 13: return f(std::integral_constant<int, 13>{});
    case 14: return f(std::integral_constant<int, 14>{});
    default: return f(std::integral_constant<int, 0>{});
  }
}

}  // namespace

bool detail::cholesky_factor(const MatrixXd& M, MatrixXd& L, VectorXd& inv_diag) {
  return dispatch_size(M.rows(), [&](auto size) {
    constexpr int k = decltype(size)::value;
    if constexpr (k > 0) {
      return cholesky_factor_fixed<k>(M.data(), L.data(), inv_diag.data());
    } else {
      return cholesky_factor_dynamic(M.data(), L.data(), inv_diag.data(), M.rows());
    }
  });
}

void detail::cholesky_solve(const MatrixXd& L, const VectorXd& inv_diag, Eigen::Ref<MatrixXd> B) {
  dispatch_size(L.rows(), [&](auto size) {
    constexpr int k = decltype(size)::value;
    if constexpr (k > 0) {
      cholesky_solve_columns<k>(L.data(), inv_diag.data(), B.data(), B.cols(), B.outerStride());
    } else {
      for (Eigen::Index c = 0; c < B.cols(); ++c) {
        cholesky_solve_dynamic(L.data(), inv_diag.data(), B.col(c).data(), L.rows());
      }
    }
  });
}

namespace {

#if defined(__GNUC__)
/// Unaligned loads and stores of a Pair (compile to movupd).
inline Pair load_pair(const double* p) {
  Pair x;
  std::memcpy(&x, p, sizeof(Pair));
  return x;
}
inline void store_pair(double* p, Pair x) { std::memcpy(p, &x, sizeof(Pair)); }
#endif

/// The row solve on rows [r0, r0 + 8) of BT: the 8 entries of the column being solved stay in
/// four registers while the earlier columns are subtracted.
void cholesky_solve_rows_block8(const double* l, const double* inv_diag, double* X, Eigen::Index n, Eigen::Index ld) {
#if defined(__GNUC__)
  for (Eigen::Index j = 0; j < n; ++j) {  // Y L^T = BT
    double* xj = X + j * ld;
    Pair a0 = load_pair(xj), a1 = load_pair(xj + 2), a2 = load_pair(xj + 4), a3 = load_pair(xj + 6);
    for (Eigen::Index i = 0; i < j; ++i) {
      const double f = l[i * n + j];
      const double* xi = X + i * ld;
      a0 -= f * load_pair(xi);
      a1 -= f * load_pair(xi + 2);
      a2 -= f * load_pair(xi + 4);
      a3 -= f * load_pair(xi + 6);
    }
    const double s = inv_diag[j];
    store_pair(xj, a0 * s);
    store_pair(xj + 2, a1 * s);
    store_pair(xj + 4, a2 * s);
    store_pair(xj + 6, a3 * s);
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {  // X L = Y
    double* xj = X + j * ld;
    const double* col = l + j * n;
    Pair a0 = load_pair(xj), a1 = load_pair(xj + 2), a2 = load_pair(xj + 4), a3 = load_pair(xj + 6);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double f = col[i];
      const double* xi = X + i * ld;
      a0 -= f * load_pair(xi);
      a1 -= f * load_pair(xi + 2);
      a2 -= f * load_pair(xi + 4);
      a3 -= f * load_pair(xi + 6);
    }
    const double s = inv_diag[j];
    store_pair(xj, a0 * s);
    store_pair(xj + 2, a1 * s);
    store_pair(xj + 4, a2 * s);
    store_pair(xj + 6, a3 * s);
  }
#else
  for (Eigen::Index j = 0; j < n; ++j) {
    double* xj = X + j * ld;
    for (Eigen::Index i = 0; i < j; ++i) {
      const double f = l[i * n + j];
      for (int k = 0; k < 8; ++k) xj[k] -= f * X[i * ld + k];
    }
    for (int k = 0; k < 8; ++k) xj[k] *= inv_diag[j];
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    double* xj = X + j * ld;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double f = l[j * n + i];
      for (int k = 0; k < 8; ++k) xj[k] -= f * X[i * ld + k];
    }
    for (int k = 0; k < 8; ++k) xj[k] *= inv_diag[j];
  }
#endif
}

}  // namespace

void detail::cholesky_solve_rows(const MatrixXd& L, const VectorXd& inv_diag, MatrixXd& BT) {
  const Eigen::Index n = L.rows(), rows = BT.rows();
  // Rows come in blocks of 8 (the caller pads BT); a remainder, if any, row by row.
  Eigen::Index r0 = 0;
  for (; r0 + 8 <= rows; r0 += 8) cholesky_solve_rows_block8(L.data(), inv_diag.data(), BT.data() + r0, n, rows);
  for (; r0 < rows; ++r0) {
    double* X = BT.data() + r0;
    for (Eigen::Index j = 0; j < n; ++j) {
      double s = X[j * rows];
      for (Eigen::Index i = 0; i < j; ++i) s -= L(j, i) * X[i * rows];
      X[j * rows] = s * inv_diag[j];
    }
    for (Eigen::Index j = n - 1; j >= 0; --j) {
      double s = X[j * rows];
      for (Eigen::Index i = j + 1; i < n; ++i) s -= L(i, j) * X[i * rows];
      X[j * rows] = s * inv_diag[j];
    }
  }
}

// ---- Data ------------------------------------------------------------------------------------------

Data::Data(std::unique_ptr<detail::DataImpl> impl) : impl_(std::move(impl)) {}
Data::Data(Data&&) noexcept = default;
Data& Data::operator=(Data&&) noexcept = default;
Data::~Data() = default;

const Pose& Data::body_pose(int body) const { return impl_->world.at(static_cast<std::size_t>(body)); }
const Pose& Data::body_pose_in_base(int body) const { return impl_->in_base.at(static_cast<std::size_t>(body)); }
const MatrixXd& Data::mass_matrix() const { return impl_->M; }
const VectorXd& Data::bias() const { return impl_->b; }
const VectorXd& Data::generalized_forces() const { return impl_->tau; }
const VectorXd& Data::acceleration() const { return impl_->vdot; }

}  // namespace osprey::multibody
