// Plugin family 'dynamics_model': state manifold, discrete step, linearization (paper §II, (15)).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/check.hpp"
#include "osprey/configurable.hpp"
#include "osprey/context.hpp"
#include "osprey/descriptor.hpp"
#include "osprey/params.hpp"

namespace osprey {

class DynamicsModel;

/// Preallocated workspace of a DynamicsModel (model / data split): created once by
/// DynamicsModel::create_data(), then passed to every step / linearize call, which never
/// allocate. Models derive from it to add their own buffers. A workspace knows the model that
/// made it, and the model's public methods refuse another model's workspace: so a model's
/// Do* hooks may downcast `data` to its own workspace type.
class DynamicsData {
 public:
  DynamicsData() = default;
  DynamicsData(const DynamicsData&) = delete;
  DynamicsData& operator=(const DynamicsData&) = delete;
  virtual ~DynamicsData() = default;

  /// The model whose create_data() made this workspace (nullptr before that).
  const DynamicsModel* model() const { return model_; }

 private:
  friend class DynamicsModel;
  /// Buffers of the base's finite differences (linearize_finite_difference and the default
  /// Jacobians), sized by create_data().
  struct FiniteDifferenceBuffers {
    Eigen::VectorXd x_plus, x_minus, f0, f_plus, f_minus;  // nx
    Eigen::VectorXd dx, d_plus, d_minus;                   // ndx
    Eigen::VectorXd u_plus, u_minus;                       // nu
  };
  const DynamicsModel* model_ = nullptr;
  FiniteDifferenceBuffers fd_;
};

/// A discrete-time dynamics model on a state manifold.
///
/// For aerial manipulators (floating_base() == true) the state vector is laid out, as the paper's
/// x = (g, r, v) with g = (R, p) the base link frame's pose in the world:
///   x  = (p[3], quaternion (w, x, y, z)[4], r[n], omega[3], nu[3], r_dot[n]),   nx  = 13 + 2n
/// and tangent vectors (trivialized variations dx = (dg, dr, dv), paper §III-D) are ordered
///   dx = (dg_omega[3], dg_nu[3], dr[n], d_omega[3], d_nu[3], d_r_dot[n]),      ndx = 12 + 2n
/// i.e. (omega, nu, r, ...) exactly as the paper orders them; dg = (g^-1 delta g)^vee.
/// V = (omega, nu) are body-fixed at the base link frame's origin, in its axes. Controls are
/// u = (rotor speeds squared..., joint torques...), paper §II.
///
/// Models without a floating base (test models, third-party systems) use any layout with
/// nx == ndx and plain vector addition, and say so by floating_base() == false.
///
/// Public methods check sizes (and that a workspace came from this model) once and call the Do*
/// hooks (non-virtual interface).
class DynamicsModel : public Configurable {
 public:
  static constexpr const char* kInterfaceName = "osprey.DynamicsModel";
  /// 2: DoConfigure(params) with context() and log() from Configurable (was DoConfigure(params, context)).
  static constexpr std::uint32_t kInterfaceVersion = 2;
  static constexpr PluginFamily kFamily = PluginFamily::DynamicsModel;
  using FamilyRoot = DynamicsModel;

  using VectorRef = Eigen::Ref<Eigen::VectorXd>;
  using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
  using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

  virtual ~DynamicsModel() = default;
  DynamicsModel() = default;

  /// Builds the immutable model from validated parameters. After this the model never changes.
  void configure(const Params& params, Context& context) {
    bind_context(context);
    DoConfigure(params);
    OSPREY_DEMAND(nx_ > 0 && ndx_ > 0 && nu_ >= 0 && nv_ >= 0, "dynamics model did not set its sizes in DoConfigure");
    OSPREY_DEMAND(u_min_.size() == nu_ && u_max_.size() == nu_,
                  "dynamics model did not set its control bounds in DoConfigure");
  }

  int nx() const { return nx_; }    ///< size of the state vector
  int ndx() const { return ndx_; }  ///< size of a tangent vector (trivialized variation)
  int nv() const { return nv_; }    ///< size of the velocity v = (V, r_dot); 0 without floating base
  int nu() const { return nu_; }    ///< number of controls
  bool floating_base() const { return floating_base_; }
  /// Control bounds: rotor speeds squared within the rotors' speed limits, joint torque limits.
  const Eigen::VectorXd& u_min() const { return u_min_; }
  const Eigen::VectorXd& u_max() const { return u_max_; }

  /// A preallocated workspace for this model (and only for it: the methods below check).
  std::unique_ptr<DynamicsData> create_data() const {
    std::unique_ptr<DynamicsData> d = DoCreateData();
    OSPREY_DEMAND(d != nullptr && d->model_ == nullptr, "dynamics model: DoCreateData() must return a new workspace");
    d->model_ = this;
    DynamicsData::FiniteDifferenceBuffers& fd = d->fd_;
    for (Eigen::VectorXd* v : {&fd.x_plus, &fd.x_minus, &fd.f0, &fd.f_plus, &fd.f_minus}) v->setZero(nx_);
    for (Eigen::VectorXd* v : {&fd.dx, &fd.d_plus, &fd.d_minus}) v->setZero(ndx_);
    fd.u_plus.setZero(nu_);
    fd.u_minus.setZero(nu_);
    return d;
  }

  /// The neutral state: identity pose, zero joint angles and velocities.
  void neutral(VectorRef x) const {
    check(x, nx_, "x");
    DoNeutral(x);
  }
  /// Retract, the paper's x + dx (14): out = x (+) dx. `out` may alias `x`.
  void integrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const {
    check(x, nx_, "x");
    check(dx, ndx_, "dx");
    check(out, nx_, "out");
    DoIntegrate(x, dx, out);
  }
  /// Lift, the paper's x1 - x0 (13): out = x1 (-) x0, a tangent vector at x0.
  void difference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const {
    check(x0, nx_, "x0");
    check(x1, nx_, "x1");
    check(out, ndx_, "out");
    DoDifference(x0, x1, out);
  }
  /// One discrete step x_next = f(x, u, dt). `x_next` must not alias `x`.
  void step(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef x_next, DynamicsData& data) const {
    check(x, nx_, "x");
    check(u, nu_, "u");
    check(x_next, nx_, "x_next");
    check(data);
    DoStep(x, u, dt, x_next, data);
  }
  /// The linearization (15): dx_next = A dx + B du in trivialized coordinates, by the model's
  /// preferred method (exact where the model provides it, else central finite differences).
  void linearize(ConstVectorRef x, ConstVectorRef u, double dt, MatrixRef A, MatrixRef B, DynamicsData& data) const {
    check_linearize(x, u, A, B);
    check(data);
    DoLinearize(x, u, dt, A, B, data);
  }
  /// The paper's central finite differences with the overloaded operators (§III-D): the
  /// reference, and the fallback for models without derivatives.
  void linearize_finite_difference(ConstVectorRef x, ConstVectorRef u, double dt, MatrixRef A, MatrixRef B,
                                   DynamicsData& data, double eps = 1e-6) const {
    check_linearize(x, u, A, B);
    check(data);
    DynamicsData::FiniteDifferenceBuffers& fd = data.fd_;
    DoStep(x, u, dt, fd.f0, data);
    central_differences_in_state(x, A, data, eps, fd.d_plus, fd.d_minus,
                                 [&](const Eigen::VectorXd& xp, Eigen::VectorXd& out) {
                                   DoStep(xp, u, dt, fd.f_plus, data);
                                   DoDifference(fd.f0, fd.f_plus, out);
                                 });
    for (int j = 0; j < nu_; ++j) {
      fd.u_plus = u;
      fd.u_minus = u;
      const double h = eps * std::max(1.0, std::abs(u[j]));
      fd.u_plus[j] += h;
      fd.u_minus[j] -= h;
      DoStep(x, fd.u_plus, dt, fd.f_plus, data);
      DoStep(x, fd.u_minus, dt, fd.f_minus, data);
      DoDifference(fd.f0, fd.f_plus, fd.d_plus);
      DoDifference(fd.f0, fd.f_minus, fd.d_minus);
      B.col(j) = (fd.d_plus - fd.d_minus) / (2 * h);
    }
  }

  // ---- Kinematics and mass properties (floating-base models; others may return nothing). ----

  /// Names of the frames forward kinematics can report (links, tip).
  const std::vector<std::string>& frame_names() const { return frame_names_; }
  /// Index of a named frame, or -1.
  int frame_index(std::string_view name) const {
    for (std::size_t i = 0; i < frame_names_.size(); ++i)
      if (frame_names_[i] == name) return static_cast<int>(i);
    return -1;
  }
  /// World pose of frame `frame` at state x.
  void frame_pose(ConstVectorRef x, int frame, Eigen::Ref<Eigen::Vector3d> position,
                  Eigen::Ref<Eigen::Matrix3d> rotation, DynamicsData& data) const {
    check(x, nx_, "x");
    if (frame < 0 || frame >= static_cast<int>(frame_names_.size()))
      throw std::out_of_range("frame index out of range");
    check(data);
    DoFramePose(x, frame, position, rotation, data);
  }
  /// Jacobian of the world position of frame `frame` with respect to the state, in trivialized
  /// coordinates: J (3 x ndx) with delta p = J dx. Default: central differences through integrate.
  void frame_position_jacobian(ConstVectorRef x, int frame, Eigen::Ref<Eigen::MatrixXd> J, DynamicsData& data) const {
    check(x, nx_, "x");
    if (J.rows() != 3 || J.cols() != ndx_) throw std::invalid_argument("dynamics model: J must be 3 x ndx");
    if (frame < 0 || frame >= static_cast<int>(frame_names_.size()))
      throw std::out_of_range("frame index out of range");
    check(data);
    DoFramePositionJacobian(x, frame, J, data);
  }
  /// Jacobian of the lift x1 (-) x0 with respect to x1 in trivialized coordinates: J (ndx x ndx)
  /// with d(x1 (-) x0) = J dx1. For the pose block this is dcay^-1(-Delta) (paper (17));
  /// Euclidean blocks are the identity. Default: central differences through integrate.
  void difference_jacobian(ConstVectorRef x0, ConstVectorRef x1, Eigen::Ref<Eigen::MatrixXd> J,
                           DynamicsData& data) const {
    check(x0, nx_, "x0");
    check(x1, nx_, "x1");
    if (J.rows() != ndx_ || J.cols() != ndx_) throw std::invalid_argument("dynamics model: J must be ndx x ndx");
    check(data);
    DoDifferenceJacobian(x0, x1, J, data);
  }
  double total_mass() const { return total_mass_; }
  /// World position of the centre of mass at state x.
  Eigen::Vector3d center_of_mass(ConstVectorRef x, DynamicsData& data) const {
    check(x, nx_, "x");
    check(data);
    return DoCenterOfMass(x, data);
  }

 protected:
  virtual void DoConfigure(const Params& params) = 0;
  virtual std::unique_ptr<DynamicsData> DoCreateData() const { return std::make_unique<DynamicsData>(); }
  virtual void DoNeutral(VectorRef x) const = 0;
  virtual void DoIntegrate(ConstVectorRef x, ConstVectorRef dx, VectorRef out) const = 0;
  virtual void DoDifference(ConstVectorRef x0, ConstVectorRef x1, VectorRef out) const = 0;
  virtual void DoStep(ConstVectorRef x, ConstVectorRef u, double dt, VectorRef x_next, DynamicsData& data) const = 0;
  /// Default: central finite differences.
  virtual void DoLinearize(ConstVectorRef x, ConstVectorRef u, double dt, MatrixRef A, MatrixRef B,
                           DynamicsData& data) const {
    linearize_finite_difference(x, u, dt, A, B, data);
  }
  virtual void DoFramePose(ConstVectorRef, int, Eigen::Ref<Eigen::Vector3d> position,
                           Eigen::Ref<Eigen::Matrix3d> rotation, DynamicsData&) const {
    position.setZero();
    rotation.setIdentity();
  }
  virtual Eigen::Vector3d DoCenterOfMass(ConstVectorRef, DynamicsData&) const { return Eigen::Vector3d::Zero(); }
  virtual void DoFramePositionJacobian(ConstVectorRef x, int frame, Eigen::Ref<Eigen::MatrixXd> J,
                                       DynamicsData& d) const {
    Eigen::Vector3d p_plus, p_minus;
    Eigen::Matrix3d R;
    central_differences_in_state(x, J, d, 1e-6, p_plus, p_minus, [&](const Eigen::VectorXd& xp, Eigen::Vector3d& p) {
      DoFramePose(xp, frame, p, R, d);
    });
  }
  virtual void DoDifferenceJacobian(ConstVectorRef x0, ConstVectorRef x1, Eigen::Ref<Eigen::MatrixXd> J,
                                    DynamicsData& d) const {
    central_differences_in_state(x1, J, d, 1e-6, d.fd_.d_plus, d.fd_.d_minus,
                                 [&](const Eigen::VectorXd& xp, Eigen::VectorXd& out) { DoDifference(x0, xp, out); });
  }

  /// For DoConfigure.
  void set_sizes(int nx, int ndx, int nv, int nu, bool floating_base) {
    nx_ = nx;
    ndx_ = ndx;
    nv_ = nv;
    nu_ = nu;
    floating_base_ = floating_base;
  }
  void set_control_bounds(Eigen::VectorXd u_min, Eigen::VectorXd u_max) {
    u_min_ = std::move(u_min);
    u_max_ = std::move(u_max);
  }
  void set_frames(std::vector<std::string> names) { frame_names_ = std::move(names); }
  void set_total_mass(double m) { total_mass_ = m; }

 private:
  static void check(const Eigen::Ref<const Eigen::VectorXd>& v, int n, const char* what) {
    if (v.size() != n)
      throw std::invalid_argument(std::string("dynamics model: ") + what + " has size " + std::to_string(v.size()) +
                                  ", expected " + std::to_string(n));
  }
  /// A workspace of another model would be downcast to the wrong type by the Do* hooks.
  void check(const DynamicsData& data) const {
    OSPREY_DEMAND(data.model_ == this, "dynamics model: the workspace was created by another model's create_data()");
  }
  void check_linearize(ConstVectorRef x, ConstVectorRef u, const MatrixRef& A, const MatrixRef& B) const {
    check(x, nx_, "x");
    check(u, nu_, "u");
    if (A.rows() != ndx_ || A.cols() != ndx_ || B.rows() != ndx_ || B.cols() != nu_)
      throw std::invalid_argument("dynamics model: A must be ndx x ndx and B ndx x nu");
  }

  /// The paper's central differences along every tangent direction of x (§III-D): column i of J
  /// is (eval(x (+) eps e_i) - eval(x (-) eps e_i)) / (2 eps). Uses d's perturbation buffers.
  template <class Out, class Eval>
  void central_differences_in_state(ConstVectorRef x, Eigen::Ref<Eigen::MatrixXd> J, DynamicsData& d, double eps,
                                    Out& plus, Out& minus, Eval&& eval) const {
    DynamicsData::FiniteDifferenceBuffers& fd = d.fd_;
    for (int i = 0; i < ndx_; ++i) {
      fd.dx.setZero();
      fd.dx[i] = eps;
      DoIntegrate(x, fd.dx, fd.x_plus);
      fd.dx[i] = -eps;
      DoIntegrate(x, fd.dx, fd.x_minus);
      eval(fd.x_plus, plus);
      eval(fd.x_minus, minus);
      J.col(i) = (plus - minus) / (2 * eps);
    }
  }

  int nx_ = 0, ndx_ = 0, nv_ = 0, nu_ = 0;
  bool floating_base_ = false;
  Eigen::VectorXd u_min_, u_max_;
  std::vector<std::string> frame_names_;
  double total_mass_ = 0.0;
};

}  // namespace osprey
