#include "plant.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

#include "osprey/check.hpp"
#include "osprey/format.hpp"
#include "osprey/state_view.hpp"

#include "osprey/multibody/hover.hpp"

namespace osprey::sim_mujoco {

namespace {

// MuJoCo reports errors through a global handler that by default prints and exits the process,
// and warnings through one that writes MUJOCO_LOG.TXT. Ours throw (errors) and collect the text
// (warnings) for the step that caused them. Unwinding through MuJoCo's C frames is safe on this
// platform (it is built with unwind tables); the plant is not used after an error.
thread_local std::string* t_warning_sink = nullptr;

void on_mujoco_error(const char* message) { throw PlantError(std::string("MuJoCo error: ") + message); }
void on_mujoco_warning(const char* message) {
  if (t_warning_sink) {
    if (!t_warning_sink->empty()) *t_warning_sink += "; ";
    *t_warning_sink += message;
  }
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = &on_mujoco_error;
    mju_user_warning = &on_mujoco_warning;
  });
}

/// Routes MuJoCo warnings raised in this scope into `sink`.
class WarningScope {
 public:
  explicit WarningScope(std::string& sink) : previous_(t_warning_sink) { t_warning_sink = &sink; }
  ~WarningScope() { t_warning_sink = previous_; }
  WarningScope(const WarningScope&) = delete;
  WarningScope& operator=(const WarningScope&) = delete;

 private:
  std::string* previous_;
};

const char* warning_name(int w) {
  switch (w) {
    case mjWARN_INERTIA: return "(near) singular inertia matrix";
    case mjWARN_CONTACTFULL: return "too many contacts";
    case mjWARN_CNSTRFULL: return "too many constraints";
    case mjWARN_VGEOMFULL: return "too many visual geoms";
    case mjWARN_BADQPOS: return "bad number in qpos";
    case mjWARN_BADQVEL: return "bad number in qvel";
    case mjWARN_BADQACC: return "bad number in qacc";
    case mjWARN_BADCTRL: return "bad number in ctrl";
    default: return "unknown warning";
  }
}

using RowMajor3 = Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>;

Eigen::Matrix3d rotation_of(const mjtNum* xmat) { return Eigen::Map<const RowMajor3>(xmat); }

}  // namespace

struct Plant::Impl {
  PlantConfig config;
  Mjcf mjcf;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  mjData* scratch = nullptr;  // for hover()

  int n_rotors = 0, n_joints = 0;
  int base_body = -1, base_qpos = -1, base_dof = -1;
  std::vector<int> joint_qpos, joint_dof, joint_act, rotor_act;
  int tip_site = -1, tip_body = -1;
  int object_body = -1, object_qpos = -1, grasp_site = -1, weld = -1;

  Eigen::VectorXd thrust_constant;  // k_t after the mismatch scaling, per rotor
  Eigen::VectorXd rotor_min, rotor_max;
  Eigen::VectorXd rotor_speeds, servo_integral, applied_torque;
  std::vector<bool> servo_damped;  // per joint: the servo's damping acted in the last step
  double rotor_alpha = 1.0;        // exact discretization of the first-order lag over one timestep
  double opening = 1.0;
  int grasps = 0;
  StepStart last;
  std::array<int, mjNWARNING> warnings{};
  std::string warning_text;
  std::string error;

  ~Impl() {
    if (scratch) mj_deleteData(scratch);
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  int id(int type, const std::string& name) const {
    const int i = mj_name2id(m, type, name.c_str());
    OSPREY_DEMAND(i >= 0, "sim_mujoco: generated model has no element '" + name + "'");
    return i;
  }

  void load() {
    install_handlers();
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* file = "osprey_plant.xml";
    const std::string& xml = mjcf.xml;
    if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
      throw PlantError("MuJoCo's virtual file system refused the generated model");
    const int index = mj_findFileVFS(vfs.get(), file);
    if (index < 0 || !vfs->filedata[index]) throw PlantError("MuJoCo's virtual file system lost the generated model");
    std::memcpy(vfs->filedata[index], xml.data(), xml.size());
    std::array<char, 2048> message{};
    {
      WarningScope scope(warning_text);
      m = mj_loadXML(file, vfs.get(), message.data(), static_cast<int>(message.size()));
    }
    mj_deleteVFS(vfs.get());
    if (!m) {
      std::string text(message.data());
      std::replace(text.begin(), text.end(), '\n', ' ');
      if (text.rfind("Error: ", 0) == 0) text.erase(0, 7);
      throw PlantError("MuJoCo could not compile the plant generated from " + config.robot.source + ": " + text +
                       " (line numbers refer to the generated MJCF)");
    }
    d = mj_makeData(m);
    scratch = mj_makeData(m);
    if (!d || !scratch) throw PlantError("MuJoCo could not allocate its data");
    lookup();
  }

  void lookup() {
    const multibody::RobotDescription& robot = config.robot;
    n_rotors = static_cast<int>(robot.rotors.size());
    n_joints = static_cast<int>(robot.bodies.size()) - 1;
    base_body = id(mjOBJ_BODY, robot.bodies[0].name);
    const int base_joint = id(mjOBJ_JOINT, kBaseJoint);
    base_qpos = m->jnt_qposadr[base_joint];
    base_dof = m->jnt_dofadr[base_joint];
    for (std::size_t i = 1; i < robot.bodies.size(); ++i) {
      const int j = id(mjOBJ_JOINT, robot.bodies[i].joint_name);
      joint_qpos.push_back(m->jnt_qposadr[j]);
      joint_dof.push_back(m->jnt_dofadr[j]);
      joint_act.push_back(id(mjOBJ_ACTUATOR, joint_actuator(robot.bodies[i].joint_name)));
    }
    thrust_constant.resize(n_rotors);
    rotor_min.resize(n_rotors);
    rotor_max.resize(n_rotors);
    for (int k = 0; k < n_rotors; ++k) {
      const multibody::RotorDescription& r = robot.rotors[static_cast<std::size_t>(k)];
      rotor_act.push_back(id(mjOBJ_ACTUATOR, rotor_actuator(static_cast<std::size_t>(k))));
      thrust_constant[k] = r.thrust_constant * config.mjcf.mismatch.thrust_scale;
      rotor_min[k] = r.min_speed;
      rotor_max[k] = r.max_speed;
    }
    tip_site = id(mjOBJ_SITE, kTipSite);
    tip_body = m->site_bodyid[tip_site];
    if (config.mjcf.scene.object) {
      object_body = id(mjOBJ_BODY, kObjectBody);
      object_qpos = m->jnt_qposadr[id(mjOBJ_JOINT, kObjectJoint)];
      grasp_site = id(mjOBJ_SITE, kGraspSite);
      weld = id(mjOBJ_EQUALITY, kGraspWeld);
    }
    rotor_speeds.setZero(n_rotors);
    servo_integral.setZero(n_joints);
    servo_damped.assign(static_cast<std::size_t>(n_joints), false);
    applied_torque.setZero(n_joints);
    const double tau = config.motor_time_constant;
    rotor_alpha = tau > 0 ? 1.0 - std::exp(-m->opt.timestep / tau) : 1.0;
  }

  Eigen::Vector3d site_position(int site) const { return Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * site); }

  double tip_to_grasp() const {
    if (grasp_site < 0) return std::numeric_limits<double>::infinity();
    return (site_position(tip_site) - site_position(grasp_site)).norm();
  }

  bool weld_active() const { return weld >= 0 && m->eq_active[weld] != 0; }

  /// Activates the weld so that it holds the object with its grasp point at the tip, in the
  /// object's current orientation relative to the gripper: the closing fingers centre it.
  void grasp() {
    const Eigen::Matrix3d R1 = rotation_of(d->xmat + 9 * tip_body);
    const Eigen::Matrix3d R2 = rotation_of(d->xmat + 9 * object_body);
    const Eigen::Matrix3d R_rel = R1.transpose() * R2;
    const Eigen::Vector3d tip_local = Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * tip_site);
    const Eigen::Vector3d grasp_local = Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * grasp_site);
    // MuJoCo 2.2's weld data: anchor[3], relpose = pose of body2 in body1 (pos[3], quat wxyz[4]), torquescale.
    const Eigen::Vector3d p_rel = tip_local - R_rel * grasp_local;
    const Eigen::Quaterniond q(R_rel);
    mjtNum* data = m->eq_data + mjNEQDATA * weld;
    for (int i = 0; i < 3; ++i) data[i] = 0.0;
    for (int i = 0; i < 3; ++i) data[3 + i] = p_rel[i];
    data[6] = q.w();
    data[7] = q.x();
    data[8] = q.y();
    data[9] = q.z();
    data[10] = 1.0;
    m->eq_active[weld] = 1;
    ++grasps;
  }

  void update_gripper(bool close) {
    const double travel = config.gripper_travel_time;
    const double delta = travel > 0 ? m->opt.timestep / travel : 1.0;
    if (close) {
      if (opening > 0) {
        opening = std::max(0.0, opening - delta);
        if (opening == 0.0 && grasp_site >= 0 && tip_to_grasp() <= config.grasp_tolerance) grasp();
      }
    } else {
      if (weld_active()) m->eq_active[weld] = 0;
      opening = std::min(1.0, opening + delta);
    }
  }

  void reset_warnings() {
    for (int w = 0; w < mjNWARNING; ++w) warnings[static_cast<std::size_t>(w)] = d->warning[w].number;
  }

  std::string dof_name(int dof) const {
    const int joint = m->dof_jntid[dof];
    const char* name = mj_id2name(m, mjOBJ_JOINT, joint);
    return "dof " + std::to_string(dof) + " (joint '" + (name ? name : "?") + "')";
  }

  bool check() {
    const std::string when = "physics diverged at t = " + osprey::format_significant(d->time) + " s: ";
    for (int w = 0; w < mjNWARNING; ++w) {
      if (w == mjWARN_VGEOMFULL) continue;
      if (d->warning[w].number > warnings[static_cast<std::size_t>(w)]) {
        error = when + "MuJoCo warning '" + warning_name(w) + "'";
        const int info = d->warning[w].lastinfo;
        if ((w == mjWARN_BADQVEL || w == mjWARN_BADQACC) && info >= 0 && info < m->nv) error += " at " + dof_name(info);
        if (!warning_text.empty()) error += ": " + warning_text;
        return false;
      }
    }
    for (int i = 0; i < m->nq; ++i) {
      if (!std::isfinite(d->qpos[i])) {
        error = when + "qpos[" + std::to_string(i) + "] is not finite";
        return false;
      }
    }
    for (int i = 0; i < m->nv; ++i) {
      if (!std::isfinite(d->qvel[i]) || std::abs(d->qvel[i]) > config.max_velocity) {
        error = when + "velocity of " + dof_name(i) + " is " + osprey::format_significant(d->qvel[i]) +
                " (max_velocity " + osprey::format_significant(config.max_velocity) + ")";
        return false;
      }
    }
    return true;
  }
};

Plant::Plant(PlantConfig config) : impl_(std::make_unique<Impl>()) {
  impl_->config = std::move(config);
  try {
    impl_->mjcf = generate_mjcf(impl_->config.robot, impl_->config.mjcf);
  } catch (const std::invalid_argument& e) {
    throw PlantError(e.what());
  }
  impl_->load();
  const Eigen::VectorXd zero_r = Eigen::VectorXd::Zero(impl_->n_joints);
  set_state(geometry::Pose::Identity(), zero_r, Eigen::VectorXd::Zero(impl_->n_rotors));
}

Plant::~Plant() = default;

const std::string& Plant::mjcf() const { return impl_->mjcf.xml; }
const Mjcf& Plant::mjcf_info() const { return impl_->mjcf; }
int Plant::num_rotors() const { return impl_->n_rotors; }
int Plant::num_joints() const { return impl_->n_joints; }
double Plant::timestep() const { return impl_->m->opt.timestep; }

void Plant::set_state(const geometry::Pose& base, const Eigen::VectorXd& r, const Eigen::VectorXd& rotor_speeds) {
  Impl& s = *impl_;
  OSPREY_DEMAND(r.size() == s.n_joints && rotor_speeds.size() == s.n_rotors, "Plant::set_state: wrong sizes");
  mj_resetData(s.m, s.d);
  const Eigen::Vector4d q = geometry::wxyz_from_rotation(base.R);
  for (int i = 0; i < 3; ++i) s.d->qpos[s.base_qpos + i] = base.p[i];
  for (int i = 0; i < 4; ++i) s.d->qpos[s.base_qpos + 3 + i] = q[i];
  for (int j = 0; j < s.n_joints; ++j) s.d->qpos[s.joint_qpos[static_cast<std::size_t>(j)]] = r[j];
  s.rotor_speeds = rotor_speeds.cwiseMax(s.rotor_min).cwiseMin(s.rotor_max);
  s.servo_integral.setZero();
  s.applied_torque.setZero();
  s.opening = 1.0;
  s.grasps = 0;
  if (s.weld >= 0) s.m->eq_active[s.weld] = 0;
  s.error.clear();
  s.warning_text.clear();
  WarningScope scope(s.warning_text);
  mj_forward(s.m, s.d);
  s.last.R = base.R;
  s.last.omega_body.setZero();
  s.last.acceleration_world = Eigen::Map<const Eigen::Vector3d>(s.d->qacc + s.base_dof);
  s.reset_warnings();
}

HoverSolution Plant::hover() const {
  const Impl& s = *impl_;
  mjData* h = s.scratch;
  mju_copy(h->qpos, s.d->qpos, s.m->nq);
  mju_zero(h->qvel, s.m->nv);
  mju_zero(h->qacc, s.m->nv);
  {
    std::string ignored;
    WarningScope scope(ignored);
    mj_inverse(s.m, h);
  }
  const int nv = s.m->nv;
  Eigen::MatrixXd A(6, s.n_rotors);
  Eigen::VectorXd b(6);
  for (int i = 0; i < 6; ++i) {
    b[i] = h->qfrc_inverse[s.base_dof + i];
    for (int k = 0; k < s.n_rotors; ++k)
      A(i, k) = h->actuator_moment[s.rotor_act[static_cast<std::size_t>(k)] * nv + s.base_dof + i];
  }
  const multibody::RotorHover rotors = multibody::hover_rotor_inputs(A, b);
  const Eigen::VectorXd& thrust = rotors.inputs;
  const double residual = rotors.residual;
  if (!(residual <= 1e-6 * (1.0 + b.norm())))
    throw PlantError("the rotors cannot hold the initial state still (wrench residual " +
                     osprey::format_significant(residual) + "): is the base level?");
  HoverSolution out;
  out.rotor_speeds.resize(s.n_rotors);
  for (int k = 0; k < s.n_rotors; ++k) {
    if (thrust[k] < 0)
      throw PlantError("holding the initial state still needs a negative thrust on rotor '" +
                       s.config.robot.rotors[static_cast<std::size_t>(k)].name + "'");
    out.rotor_speeds[k] = std::sqrt(thrust[k] / s.thrust_constant[k]);
    if (out.rotor_speeds[k] > s.rotor_max[k])
      throw PlantError("holding the initial state still needs rotor '" +
                       s.config.robot.rotors[static_cast<std::size_t>(k)].name + "' at " +
                       osprey::format_significant(out.rotor_speeds[k]) + " rad/s, above its max_speed " +
                       osprey::format_significant(s.rotor_max[k]));
  }
  out.joint_torques.resize(s.n_joints);
  for (int j = 0; j < s.n_joints; ++j) out.joint_torques[j] = h->qfrc_inverse[s.joint_dof[static_cast<std::size_t>(j)]];
  return out;
}

bool Plant::step(const PlantInputs& in) {
  Impl& s = *impl_;
  mjModel* m = s.m;
  mjData* d = s.d;
  const double dt = m->opt.timestep;
  const ServoGains& g = s.config.servos;

  // The servos' own loops, at the physics rate. The derivative term's -kd r_dot acts through
  // MuJoCo's joint damping, which the Euler integrator treats implicitly: light links behind a
  // free-floating base have tiny effective inertias, and an explicit kd would go unstable
  // (kd h / I > 2). A servo that saturates applies exactly its torque limit, undamped.
  for (int j = 0; j < s.n_joints; ++j) {
    const std::size_t ju = static_cast<std::size_t>(j);
    const int dof = s.joint_dof[ju];
    const double limit = g.torque_limit[j];
    const double v = d->qvel[dof];
    s.servo_damped[ju] = false;
    double command = 0.0;
    if (in.joint_mode == msg::JointControlMode::kTorque) {
      command = std::clamp(in.joint_torque[j], -limit, limit);
    } else {
      const double e = in.joint_position[j] - d->qpos[s.joint_qpos[ju]];
      const double explicit_part = g.kp[j] * e + g.kd[j] * in.joint_velocity[j] + in.joint_torque[j];
      // Anti-windup: the integral does not grow while the output saturates in its direction.
      const double integral = std::clamp(s.servo_integral[j] + g.ki[j] * e * dt, -limit, limit);
      const double total = explicit_part + integral - g.kd[j] * v;
      if (std::abs(total) <= limit || total * e < 0) s.servo_integral[j] = integral;
      const double servo = explicit_part + s.servo_integral[j];
      if (std::abs(servo - g.kd[j] * v) <= limit) {
        command = servo;
        s.servo_damped[ju] = true;
      } else {
        command = servo - g.kd[j] * v > 0 ? limit : -limit;
      }
    }
    m->dof_damping[dof] = s.config.mjcf.joint_damping + (s.servo_damped[ju] ? g.kd[j] : 0.0);
    d->ctrl[s.joint_act[ju]] = command;
  }
  // Rotors: first-order motor lag, exact over the step (the speed reached at its end drives the
  // step, so that a zero time constant responds within the step), then thrust k_t Omega^2 (the
  // actuator's gear adds the drag moment).
  s.rotor_speeds += s.rotor_alpha * (in.rotor_speed_command - s.rotor_speeds);
  for (int k = 0; k < s.n_rotors; ++k)
    d->ctrl[s.rotor_act[static_cast<std::size_t>(k)]] =
        s.thrust_constant[k] * s.rotor_speeds[k] * s.rotor_speeds[k] * in.rotor_gain[k];
  mju_zero(d->xfrc_applied, 6 * m->nbody);
  for (int i = 0; i < 3; ++i) d->xfrc_applied[6 * s.base_body + i] = in.base_force[i];

  s.last.R = rotation_of(d->xmat + 9 * s.base_body);
  s.last.omega_body = Eigen::Map<const Eigen::Vector3d>(d->qvel + s.base_dof + 3);
  s.warning_text.clear();
  {
    WarningScope scope(s.warning_text);
    mj_step(m, d);
    s.last.acceleration_world = Eigen::Map<const Eigen::Vector3d>(d->qacc + s.base_dof);
    mj_kinematics(m, d);  // positions of bodies and sites at the new state, for the gripper and observers
  }
  for (int j = 0; j < s.n_joints; ++j) {
    const std::size_t ju = static_cast<std::size_t>(j);
    // What the servo applied over the step: implicit damping acts on the velocity at its end.
    s.applied_torque[j] = d->ctrl[s.joint_act[ju]] - (s.servo_damped[ju] ? g.kd[j] * d->qvel[s.joint_dof[ju]] : 0.0);
  }
  s.update_gripper(in.gripper_close);
  return s.check();
}

const std::string& Plant::error() const { return impl_->error; }
double Plant::time() const { return impl_->d->time; }

geometry::Pose Plant::base_pose() const {
  const Impl& s = *impl_;
  geometry::Pose g;
  const mjtNum* q = s.d->qpos + s.base_qpos;
  g.p = Eigen::Vector3d(q[0], q[1], q[2]);
  g.R = geometry::rotation_from_wxyz(q[3], q[4], q[5], q[6]);
  return g;
}

Eigen::Vector3d Plant::base_velocity_world() const {
  return Eigen::Map<const Eigen::Vector3d>(impl_->d->qvel + impl_->base_dof);
}

Eigen::Vector3d Plant::base_angular_velocity_body() const {
  return Eigen::Map<const Eigen::Vector3d>(impl_->d->qvel + impl_->base_dof + 3);
}

void Plant::flat_state(Eigen::Ref<Eigen::VectorXd> x) const {
  const Impl& s = *impl_;
  const int n = s.n_joints;
  OSPREY_DEMAND(x.size() == flat_state_size(n), "Plant::flat_state: wrong size");
  const geometry::Pose g = base_pose();
  StateView out(x);
  out.position() = g.p;
  out.quaternion() = geometry::wxyz_from_rotation(g.R);
  joint_positions(out.joints());
  out.angular_velocity() = base_angular_velocity_body();
  out.linear_velocity() = g.R.transpose() * base_velocity_world();
  joint_velocities(out.joint_velocities());
}

void Plant::joint_positions(Eigen::Ref<Eigen::VectorXd> r) const {
  for (int j = 0; j < impl_->n_joints; ++j) r[j] = impl_->d->qpos[impl_->joint_qpos[static_cast<std::size_t>(j)]];
}

void Plant::joint_velocities(Eigen::Ref<Eigen::VectorXd> rdot) const {
  for (int j = 0; j < impl_->n_joints; ++j) rdot[j] = impl_->d->qvel[impl_->joint_dof[static_cast<std::size_t>(j)]];
}

const Eigen::VectorXd& Plant::joint_torques() const { return impl_->applied_torque; }
const Eigen::VectorXd& Plant::rotor_speeds() const { return impl_->rotor_speeds; }
Eigen::Vector3d Plant::tip_position() const { return impl_->site_position(impl_->tip_site); }
const Plant::StepStart& Plant::last_step_start() const { return impl_->last; }

bool Plant::has_object() const { return impl_->object_body >= 0; }
double Plant::gripper_opening() const { return impl_->opening; }
bool Plant::gripper_closed() const { return impl_->opening == 0.0; }
bool Plant::weld_active() const { return impl_->weld_active(); }
bool Plant::object_held() const {
  return impl_->weld_active() && impl_->tip_to_grasp() <= impl_->config.grasp_tolerance;
}
int Plant::grasps() const { return impl_->grasps; }

geometry::Pose Plant::object_pose() const {
  const Impl& s = *impl_;
  geometry::Pose g;
  if (s.object_body < 0) return g;
  const mjtNum* q = s.d->qpos + s.object_qpos;
  g.p = Eigen::Vector3d(q[0], q[1], q[2]);
  g.R = geometry::rotation_from_wxyz(q[3], q[4], q[5], q[6]);
  return g;
}

Eigen::Vector3d Plant::grasp_point() const {
  if (impl_->grasp_site < 0) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return impl_->site_position(impl_->grasp_site);
}

}  // namespace osprey::sim_mujoco
