// The Model's parameters and workspace (create_data), kinematics, the state manifold of paper
// (13)-(14). Hover controls: hover.cpp; construction: model_build.cpp; dynamics: dynamics.cpp;
// linearization: linearization.cpp.
#include "osprey/multibody/model.hpp"

#include <utility>

#include "model_impl.hpp"
#include "osprey/check.hpp"
#include "osprey/multibody/loader.hpp"
#include "validation.hpp"

namespace osprey::multibody {

using detail::fail;
using detail::where;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using geometry::Pose;

// ---- Model: parameters ----------------------------------------------------------------------------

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
  d->GT = MatrixXd::Zero(Eigen::Index{(m.n + m.nv + m.nu + 7) / 8} * 8, m.nv);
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
  OSPREY_DEMAND(d.owner == &m, "osprey::multibody::Model::forward_kinematics: data was created by another model");
  OSPREY_DEMAND(r.size() == m.n, "osprey::multibody::Model::forward_kinematics: r has the wrong size");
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
  OSPREY_DEMAND(d.owner == impl_.get(), "osprey::multibody::Model::frame_pose: data was created by another model");
  OSPREY_DEMAND(frame >= 0 && frame < static_cast<int>(impl_->description.frames.size()),
                "osprey::multibody::Model::frame_pose: frame id out of range");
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

// ---- state manifold ----------------------------------------------------------------------------

void Model::integrate(const State& x, const Eigen::Ref<const VectorXd>& dx, State& out) const {
  const detail::ModelImpl& m = *impl_;
  OSPREY_DEMAND(dx.size() == m.ndx && x.r.size() == m.n && out.r.size() == m.n && out.v.size() == m.nv,
                "osprey::multibody::Model::integrate: size mismatch");
  out.g = x.g * geometry::cay(dx.head<6>());
  out.r = x.r + dx.segment(6, m.n);
  out.v = x.v + dx.tail(m.nv);
}

void Model::difference(const State& x0, const State& x1, Eigen::Ref<VectorXd> dx) const {
  const detail::ModelImpl& m = *impl_;
  OSPREY_DEMAND(dx.size() == m.ndx && x0.r.size() == m.n && x1.r.size() == m.n,
                "osprey::multibody::Model::difference: size mismatch");
  dx.head<6>() = geometry::lift(x1.g, x0.g);
  dx.segment(6, m.n) = x1.r - x0.r;
  dx.tail(m.nv) = x1.v - x0.v;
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
