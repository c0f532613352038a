// The residuals osprey ships (residuals.hpp). Conventions: weights w >= 0 of 1/2 w e^2, so every
// residual is sqrt(w) e; Jacobians are in trivialized coordinates, dx = (dg_omega, dg_nu, dr, dv)
// with x (+) dx = (g cay(dg), r + dr, v + dv) (paper (14), §III-D). calc / calc_diff write only into
// the ResidualData created by create_data() and fixed-size temporaries: they never allocate.
//
// add_gauss_newton (Residual's dense Rx^T Rx by default) is specialized for every residual here:
// the sums are the same, restricted to the entries of Rx and Ru that can be non-zero (the state
// residual's Rx is diag(sqrt w) blkdiag(dcay^-1, I), the control residual's Ru is diagonal, the
// soft constraints have a few non-zero rows and columns). Only lower triangles are written.
#include "osprey/ocp/residuals.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "osprey/geometry/lie.hpp"
#include "osprey/value.hpp"

namespace osprey::ocp {

namespace {

using ConstVec = Eigen::Ref<const Eigen::VectorXd>;

Eigen::VectorXd sqrt_weights(const Eigen::VectorXd& w, const std::string& what) {
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (!(w[i] >= 0) || !std::isfinite(w[i]))
      throw InputError(what + ": weight " + std::to_string(i) + " is " + std::to_string(w[i]) +
                       ", expected a finite number >= 0");
  return w.cwiseSqrt();
}

double sqrt_weight(double w, const std::string& what) {
  if (!(w >= 0) || !std::isfinite(w))
    throw InputError(what + ": the weight is " + std::to_string(w) + ", expected a finite number >= 0");
  return std::sqrt(w);
}

void require_size(Eigen::Index got, Eigen::Index expected, const std::string& what) {
  if (got != expected)
    throw InputError(what + " has " + std::to_string(got) + " entries, expected " + std::to_string(expected));
}

int require_floating_base(const DynamicsModel& model, const std::string& what) {
  if (!model.floating_base() || model.nv() < 6)
    throw InputError(what + " needs a floating-base model (state x = (p, quaternion, r, omega, nu, r_dot))");
  return model.nv() - 6;  // joints
}

void require_frame(const DynamicsModel& model, int frame, const std::string& what) {
  if (frame < 0 || frame >= static_cast<int>(model.frame_names().size()))
    throw InputError(what + ": frame index " + std::to_string(frame) + " is not one of the model's " +
                     std::to_string(model.frame_names().size()) + " frames");
}

// ---- Gauss-Newton products ---------------------------------------------------------------------

using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;

/// lx += Rx^T r and the lower triangle of lxx += Rx^T Rx, over the rows of Rx that are not zero
/// and its columns [first, last) outside of which Rx is zero: the dense sums without the
/// products that are exactly 0. For residuals with few rows and a few non-zero columns (frame
/// positions, penalties that are mostly inactive).
void add_sparse_rows(const Eigen::MatrixXd& Rx, const Eigen::VectorXd& r, VectorRef lx, MatrixRef lxx) {
  const Eigen::Index nr = Rx.rows(), n = Rx.cols();
  for (Eigen::Index i = 0; i < nr; ++i) {
    Eigen::Index first = 0, last = n;
    while (first < n && Rx(i, first) == 0.0) ++first;
    if (first == n) continue;  // a zero row adds nothing
    while (Rx(i, last - 1) == 0.0) --last;
    const double ri = r[i];
    for (Eigen::Index j = first; j < last; ++j) {
      const double a = Rx(i, j);
      lx[j] += a * ri;
      for (Eigen::Index c = j; c < last; ++c) lxx(c, j) += Rx(i, c) * a;
    }
  }
}

/// Block size p such that Rx = blkdiag(P (p x p), D diagonal), or -1. Rx is square.
Eigen::Index block_diagonal_size(const Eigen::MatrixXd& Rx, Eigen::Index p) {
  const Eigen::Index n = Rx.cols();
  if (Rx.rows() != n || p > n) return -1;
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i == j || (i < p && j < p)) continue;
      if (Rx(i, j) != 0.0) return -1;
    }
  return p;
}

// ---- state -------------------------------------------------------------------------------------

class StateResidual final : public Residual {
 public:
  StateResidual(const DynamicsModel& model, Eigen::VectorXd target, Eigen::VectorXd weights)
      : target_(std::move(target)) {
    require_size(target_.size(), model.nx(), "state residual: the target");
    require_size(weights.size(), model.ndx(), "state residual: the weights (one per tangent component)");
    if (!target_.allFinite()) throw InputError("state residual: the target is not finite");
    sw_ = sqrt_weights(weights, "state residual");
    // The paper's velocity-only Q_k: no weight on the pose. Then r and Rx need only the
    // Euclidean part of the lift, x = (p, quaternion, r, v) -> (r - r_t, v - v_t) (the layout of
    // dynamics_model.hpp), and Rx is the constant diag(sqrt w).
    skip_pose_ = model.floating_base() && model.ndx() >= 6 && model.nx() == model.ndx() + 1 &&
                 (sw_.head(6).array() == 0.0).all();
  }
  int size() const override { return static_cast<int>(sw_.size()); }
  bool uses_control() const override { return false; }
  std::string name() const override { return "state"; }
  void calc(const DynamicsModel& model, DynamicsData&, const ConstVec& x, const ConstVec&,
            ResidualData& d) const override {
    // r = sqrt(w) .* (x (-) x_target), the lift (13) at the target.
    if (skip_pose_) {
      const Eigen::Index n = sw_.size() - 6;
      d.r.head<6>().setZero();
      d.r.tail(n) = sw_.tail(n).cwiseProduct(x.tail(n) - target_.tail(n));
      return;
    }
    model.difference(target_, x, d.r);
    d.r.array() *= sw_.array();
  }
  std::unique_ptr<ResidualData> create_data(const DynamicsModel& model) const override {
    auto d = std::make_unique<StateData>();
    d->r.setZero(size());
    d->Rx.setZero(size(), model.ndx());
    d->Ru.setZero(size(), model.nu());
    d->pose_block = model.floating_base() ? std::min<Eigen::Index>(6, model.ndx()) : 0;
    if (skip_pose_) {
      d->Rx.diagonal() = sw_;  // constant; zero on the pose rows
      d->block = 0;
    }
    return d;
  }
  void calc_diff(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec& u,
                 ResidualData& data) const override {
    auto& d = static_cast<StateData&>(data);
    calc(model, md, x, u, d);
    if (skip_pose_) return;  // Rx was set by create_data
    // Rx = diag(sqrt w) d(x (-) x_target)/dx: dcay^-1(-Delta) on the pose block (paper (17)).
    model.difference_jacobian(target_, x, d.Rx, md);
    for (Eigen::Index j = 0; j < d.Rx.cols(); ++j) d.Rx.col(j).array() *= sw_.array();
    // The lift's Jacobian is the identity outside the pose block (dynamics_model.hpp); checked
    // here, so that a model whose difference_jacobian is only approximately that (finite
    // differences) takes the dense products.
    d.block = block_diagonal_size(d.Rx, d.pose_block);
  }
  void add_gauss_newton(const ResidualData& data, bool with_control, GaussNewtonTerms& out) const override {
    const auto& d = static_cast<const StateData&>(data);
    if (d.block < 0) {
      Residual::add_gauss_newton(data, with_control, out);
      return;
    }
    // Rx = blkdiag(P, D): lxx = blkdiag(P^T P, D^2), lx = (P^T r_P, D r_D); Ru = 0.
    const Eigen::Index p = d.block, n = d.Rx.cols();
    for (Eigen::Index j = 0; j < p; ++j) {
      for (Eigen::Index i = 0; i < p; ++i) out.lx[j] += d.Rx(i, j) * d.r[i];
      for (Eigen::Index c = j; c < p; ++c) {
        double sum = 0.0;
        for (Eigen::Index i = 0; i < p; ++i) sum += d.Rx(i, c) * d.Rx(i, j);
        out.lxx(c, j) += sum;
      }
    }
    for (Eigen::Index i = p; i < n; ++i) {
      const double a = d.Rx(i, i);
      out.lx[i] += a * d.r[i];
      out.lxx(i, i) += a * a;
    }
  }

 private:
  class StateData final : public ResidualData {
   public:
    Eigen::Index pose_block = 0;  ///< 6 for floating-base models, else 0
    Eigen::Index block = -1;      ///< after calc_diff: Rx = blkdiag(P (block x block), diagonal), or -1
  };

  Eigen::VectorXd target_, sw_;
  bool skip_pose_ = false;
};

// ---- control -----------------------------------------------------------------------------------

class ControlResidual final : public Residual {
 public:
  ControlResidual(const DynamicsModel& model, Eigen::VectorXd target, Eigen::VectorXd weights)
      : target_(std::move(target)) {
    require_size(target_.size(), model.nu(), "control residual: the target");
    require_size(weights.size(), model.nu(), "control residual: the weights");
    if (!target_.allFinite()) throw InputError("control residual: the target is not finite");
    sw_ = sqrt_weights(weights, "control residual");
  }
  int size() const override { return static_cast<int>(sw_.size()); }
  bool uses_control() const override { return true; }
  std::string name() const override { return "control"; }
  std::unique_ptr<ResidualData> create_data(const DynamicsModel& model) const override {
    auto d = Residual::create_data(model);
    d->Ru.diagonal() = sw_;  // constant
    return d;
  }
  void calc(const DynamicsModel&, DynamicsData&, const ConstVec&, const ConstVec& u, ResidualData& d) const override {
    d.r = sw_.cwiseProduct(u - target_);
  }
  void calc_diff(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec& u,
                 ResidualData& d) const override {
    calc(model, md, x, u, d);
    // Rx = 0 and Ru = diag(sqrt w) were set once by create_data.
  }
  void add_gauss_newton(const ResidualData& d, bool with_control, GaussNewtonTerms& out) const override {
    // Rx = 0, Ru = diag(sqrt w): only lu and the diagonal of luu.
    if (!with_control) return;
    for (Eigen::Index j = 0; j < sw_.size(); ++j) {
      out.lu[j] += sw_[j] * d.r[j];
      out.luu(j, j) += sw_[j] * sw_[j];
    }
  }

 private:
  Eigen::VectorXd target_, sw_;
};

// ---- frame position ----------------------------------------------------------------------------

class FramePositionResidual final : public Residual {
 public:
  FramePositionResidual(const DynamicsModel& model, int frame, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& weights)
      : frame_(frame), target_(target) {
    require_frame(model, frame, "frame position residual");
    if (!target_.allFinite()) throw InputError("frame position residual: the target is not finite");
    sw_ = sqrt_weights(weights, "frame position residual");
  }
  int size() const override { return 3; }
  bool uses_control() const override { return false; }
  std::string name() const override { return "frame_position"; }
  void calc(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec&,
            ResidualData& d) const override {
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    model.frame_pose(x, frame_, p, R, md);
    d.r = sw_.cwiseProduct(p - target_);
  }
  void calc_diff(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec& u,
                 ResidualData& d) const override {
    calc(model, md, x, u, d);
    // Rx = diag(sqrt w) J_p with delta p = J_p dx, the frame's positional Jacobian.
    model.frame_position_jacobian(x, frame_, d.Rx, md);
    for (int i = 0; i < 3; ++i) d.Rx.row(i) *= sw_[i];
  }
  void add_gauss_newton(const ResidualData& d, bool, GaussNewtonTerms& out) const override {
    // Velocities do not move a frame: the columns past the configuration are zero.
    add_sparse_rows(d.Rx, d.r, out.lx, out.lxx);
  }

 private:
  int frame_;
  Eigen::Vector3d target_;
  Eigen::Vector3d sw_;
};

// ---- joint limits ------------------------------------------------------------------------------

class JointLimitResidual final : public Residual {
 public:
  JointLimitResidual(const DynamicsModel& model, Eigen::VectorXd lower, Eigen::VectorXd upper, double margin,
                     double weight)
      : lower_(std::move(lower)), upper_(std::move(upper)), margin_(margin) {
    n_ = require_floating_base(model, "joint limit residual");
    require_size(lower_.size(), n_, "joint limit residual: the lower limits");
    require_size(upper_.size(), n_, "joint limit residual: the upper limits");
    if (!(margin_ >= 0) || !std::isfinite(margin_))
      throw InputError("joint limit residual: the margin must be a finite number >= 0");
    for (int i = 0; i < n_; ++i)
      if (std::isnan(lower_[i]) || std::isnan(upper_[i]) || !(lower_[i] <= upper_[i]))
        throw InputError("joint limit residual: joint " + std::to_string(i + 1) + " has lower limit " +
                         std::to_string(lower_[i]) + " above its upper limit " + std::to_string(upper_[i]));
    sw_ = sqrt_weight(weight, "joint limit residual");
  }
  int size() const override { return n_; }
  bool uses_control() const override { return false; }
  std::string name() const override { return "joint_limits"; }
  void calc(const DynamicsModel&, DynamicsData&, const ConstVec& x, const ConstVec&, ResidualData& d) const override {
    for (int i = 0; i < n_; ++i) {
      const double q = x[7 + i];
      d.r[i] = sw_ * (std::max(0.0, lower_[i] + margin_ - q) + std::max(0.0, q - upper_[i] + margin_));
    }
  }
  void calc_diff(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec& u,
                 ResidualData& d) const override {
    calc(model, md, x, u, d);
    // Joint i sits at x[7 + i] and is moved by the tangent component 6 + i (r + dr is Euclidean):
    // d/dr_i max(0, lo + m - r_i) = -1 where lo + m > r_i, d/dr_i max(0, r_i - up + m) = +1
    // where r_i > up - m, each 0 elsewhere (the kink takes the inactive side's derivative, 0).
    for (int i = 0; i < n_; ++i) {
      const double q = x[7 + i];
      double g = 0.0;
      if (lower_[i] + margin_ - q > 0) g -= 1.0;
      if (q - upper_[i] + margin_ > 0) g += 1.0;
      d.Rx(i, 6 + i) = sw_ * g;
    }
  }
  void add_gauss_newton(const ResidualData& d, bool, GaussNewtonTerms& out) const override {
    // Row i of Rx has its only entry in column 6 + i.
    for (int i = 0; i < n_; ++i) {
      const double a = d.Rx(i, 6 + i);
      out.lx[6 + i] += a * d.r[i];
      out.lxx(6 + i, 6 + i) += a * a;
    }
  }

 private:
  Eigen::VectorXd lower_, upper_;
  double margin_;
  double sw_ = 0.0;
  int n_ = 0;
};

// ---- ground clearance --------------------------------------------------------------------------

class GroundClearanceData final : public ResidualData {
 public:
  Eigen::MatrixXd J;  ///< 3 x ndx, the positional Jacobian of the current frame
};

class GroundClearanceResidual final : public Residual {
 public:
  GroundClearanceResidual(const DynamicsModel& model, std::vector<int> frames, double height, double weight)
      : frames_(std::move(frames)), height_(height) {
    if (frames_.empty()) throw InputError("ground clearance residual: no frames given");
    for (int f : frames_) require_frame(model, f, "ground clearance residual");
    if (!std::isfinite(height_)) throw InputError("ground clearance residual: the height is not finite");
    sw_ = sqrt_weight(weight, "ground clearance residual");
  }
  int size() const override { return static_cast<int>(frames_.size()); }
  bool uses_control() const override { return false; }
  std::string name() const override { return "ground_clearance"; }
  std::unique_ptr<ResidualData> create_data(const DynamicsModel& model) const override {
    auto d = std::make_unique<GroundClearanceData>();
    d->r.setZero(size());
    d->Rx.setZero(size(), model.ndx());
    d->Ru.setZero(size(), model.nu());
    d->J.setZero(3, model.ndx());
    return d;
  }
  void calc(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec&,
            ResidualData& d) const override {
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    for (std::size_t j = 0; j < frames_.size(); ++j) {
      model.frame_pose(x, frames_[j], p, R, md);
      d.r[static_cast<Eigen::Index>(j)] = sw_ * std::max(0.0, height_ - p.z());
    }
  }
  void calc_diff(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec&,
                 ResidualData& data) const override {
    auto& d = static_cast<GroundClearanceData&>(data);
    // r_j = sqrt(w) max(0, h - z_j): where active (z_j < h), dr_j = -sqrt(w) dz_j = -sqrt(w) e_z^T J_j dx,
    // so the row is -sqrt(w) times the third row of the frame's positional Jacobian; 0 elsewhere.
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    for (std::size_t j = 0; j < frames_.size(); ++j) {
      const auto row = static_cast<Eigen::Index>(j);
      model.frame_pose(x, frames_[j], p, R, md);
      const double violation = height_ - p.z();
      d.r[row] = sw_ * std::max(0.0, violation);
      if (violation > 0) {
        model.frame_position_jacobian(x, frames_[j], d.J, md);
        d.Rx.row(row) = -sw_ * d.J.row(2);
      } else {
        d.Rx.row(row).setZero();
      }
    }
  }
  void add_gauss_newton(const ResidualData& d, bool, GaussNewtonTerms& out) const override {
    // Inactive frames have zero rows; active ones a row of a positional Jacobian.
    add_sparse_rows(d.Rx, d.r, out.lx, out.lxx);
  }

 private:
  std::vector<int> frames_;
  double height_;
  double sw_ = 0.0;
};

// ---- tilt --------------------------------------------------------------------------------------

class TiltResidual final : public Residual {
 public:
  TiltResidual(const DynamicsModel& model, double max_tilt_rad, double weight) {
    require_floating_base(model, "tilt residual");
    if (!(max_tilt_rad >= 0) || !(max_tilt_rad <= std::numbers::pi))
      throw InputError("tilt residual: the maximum tilt must lie in [0, pi] rad, got " + std::to_string(max_tilt_rad));
    cos_max_ = std::cos(max_tilt_rad);
    sw_ = sqrt_weight(weight, "tilt residual");
  }
  int size() const override { return 1; }
  bool uses_control() const override { return false; }
  std::string name() const override { return "tilt"; }
  void calc(const DynamicsModel&, DynamicsData&, const ConstVec& x, const ConstVec&, ResidualData& d) const override {
    const Eigen::Matrix3d R = geometry::rotation_from_wxyz(x[3], x[4], x[5], x[6]);
    d.r[0] = sw_ * std::max(0.0, cos_max_ - R(2, 2));
  }
  void calc_diff(const DynamicsModel& model, DynamicsData& md, const ConstVec& x, const ConstVec& u,
                 ResidualData& d) const override {
    calc(model, md, x, u, d);
    // (R e_z) . e_z = R_22. Under the retraction R' = R cay(dw) = R (I + hat(dw) + O(dw^2)):
    //   d R_22 = e_z^T R hat(dw) e_z = (R^T e_z) . (dw x e_z) = dw . (e_z x a),  a = R^T e_z = (R_20, R_21, R_22),
    //   e_z x a = (-a_y, a_x, 0) = (-R_21, R_20, 0).
    // So where the penalty is active, dr/d(dg_omega) = -sqrt(w) (-R_21, R_20, 0) = sqrt(w) (R_21, -R_20, 0);
    // it does not depend on the position, joints or velocities.
    d.Rx.row(0).head<3>().setZero();
    if (d.r[0] > 0) {
      const Eigen::Matrix3d R = geometry::rotation_from_wxyz(x[3], x[4], x[5], x[6]);
      d.Rx(0, 0) = sw_ * R(2, 1);
      d.Rx(0, 1) = -sw_ * R(2, 0);
    }
  }
  void add_gauss_newton(const ResidualData& d, bool, GaussNewtonTerms& out) const override {
    // The one row of Rx is non-zero in columns 0 and 1 at most.
    const double a = d.Rx(0, 0), b = d.Rx(0, 1), r = d.r[0];
    out.lx[0] += a * r;
    out.lx[1] += b * r;
    out.lxx(0, 0) += a * a;
    out.lxx(1, 0) += b * a;
    out.lxx(1, 1) += b * b;
  }

 private:
  double cos_max_ = 1.0;
  double sw_ = 0.0;
};

}  // namespace

std::shared_ptr<const Residual> make_state_residual(const DynamicsModel& model, Eigen::VectorXd target,
                                                    Eigen::VectorXd weights) {
  return std::make_shared<StateResidual>(model, std::move(target), std::move(weights));
}

std::shared_ptr<const Residual> make_control_residual(const DynamicsModel& model, Eigen::VectorXd target,
                                                      Eigen::VectorXd weights) {
  return std::make_shared<ControlResidual>(model, std::move(target), std::move(weights));
}

std::shared_ptr<const Residual> make_frame_position_residual(const DynamicsModel& model, int frame,
                                                             Eigen::Vector3d target, Eigen::Vector3d weights) {
  return std::make_shared<FramePositionResidual>(model, frame, target, weights);
}

std::shared_ptr<const Residual> make_joint_limit_residual(const DynamicsModel& model, Eigen::VectorXd lower,
                                                          Eigen::VectorXd upper, double margin, double weight) {
  return std::make_shared<JointLimitResidual>(model, std::move(lower), std::move(upper), margin, weight);
}

std::shared_ptr<const Residual> make_ground_clearance_residual(const DynamicsModel& model, std::vector<int> frames,
                                                               double height, double weight) {
  return std::make_shared<GroundClearanceResidual>(model, std::move(frames), height, weight);
}

std::shared_ptr<const Residual> make_tilt_residual(const DynamicsModel& model, double max_tilt_rad, double weight) {
  return std::make_shared<TiltResidual>(model, max_tilt_rad, weight);
}

}  // namespace osprey::ocp
