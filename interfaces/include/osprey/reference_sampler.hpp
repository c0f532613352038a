// Following a msg::ReferenceTrajectory (flat floating-base layout of DynamicsModel): checking it
// against a model's sizes, switching to a newer one at its start, and sampling it at a time t.
// Part of the SDK: every tracking controller (feedback_linearization, joint_pid, third-party
// ones) consumes references the same way.
//
// Stage k is valid at start + k dt. Between stages: positions, joint angles and velocities are
// linear, the quaternion is slerped (shortest arc); the controls are u_k (zero-order hold, as the
// discrete dynamics (7) apply u_k over [t_k, t_k+1)); the velocity derivative is the stage's
// (v_k+1 - v_k) / dt, again as in (7). Before the start the reference is stage 0; after the end it
// holds x_N at rest (zero velocities and accelerations) with u_N-1 (the message's contract).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "osprey/messages/state.hpp"
#include "osprey/time.hpp"

namespace osprey {

/// Checks a reference against the model's sizes (nu must be the model's, N >= 1, see
/// ReferenceTrajectory::horizon()); returns an empty string when it is usable, else what is wrong.
inline std::string check_reference(const msg::ReferenceTrajectory& ref, int nx, int nu) {
  if (ref.nx != nx) return "nx is " + std::to_string(ref.nx) + ", the model has nx = " + std::to_string(nx);
  if (ref.nu != nu) return "nu is " + std::to_string(ref.nu) + ", the model has nu = " + std::to_string(nu);
  const std::int64_t N = ref.horizon();
  if (N < 1)
    return "inconsistent sizes: " + std::to_string(ref.states.size()) + " state values and " +
           std::to_string(ref.controls.size()) + " control values are not (N + 1) nx and N nu with N >= 1";
  if (!(ref.dt > 0 && std::isfinite(ref.dt))) return "dt must be positive";
  if (!ref.states.allFinite()) return "states are not finite";
  if (!ref.controls.allFinite()) return "controls are not finite";
  for (std::int64_t k = 0; k <= N; ++k)
    if (!(ref.states.segment<4>(k * nx + 3).squaredNorm() > 1e-18))
      return "stage " + std::to_string(k) + " has a zero quaternion";
  return {};
}

/// Where t falls on a reference's grid: stage k and the fraction alpha in [0, 1) towards k + 1.
/// Before the start: stage 0; from the end on: stage N with alpha 0.
struct ReferenceStage {
  Eigen::Index k = 0;
  double alpha = 0.0;
};

inline ReferenceStage locate(const msg::ReferenceTrajectory& ref, Time t) {
  const auto N = static_cast<Eigen::Index>(ref.horizon());
  const double s = to_seconds(t - ref.start) / ref.dt;
  ReferenceStage st;
  if (s >= static_cast<double>(N)) {
    st.k = N;
  } else if (s > 0) {
    // A time within 1e-9 stage of a stage boundary is on it (t - start is in integer ns, dt not).
    st.k = static_cast<Eigen::Index>(std::floor(s + 1e-9));
    st.alpha = std::max(0.0, s - static_cast<double>(st.k));
  }
  return st;
}

/// The reference in force: a newer one replaces the current one from its start on (until then
/// the current one stays in force), one that has started replaces it at once.
class ReferenceQueue {
 public:
  void push(std::shared_ptr<const msg::ReferenceTrajectory> m, Time t) {
    if (m->start <= t) {
      current_ = std::move(m);
      next_.reset();
    } else {
      next_ = std::move(m);
    }
  }
  /// Promotes a pending reference whose start has come.
  void advance(Time t) {
    if (next_ && t >= next_->start) {
      current_ = std::move(next_);
      next_.reset();
    }
  }
  /// The current reference, else the pending one (before the first has started), else null.
  const msg::ReferenceTrajectory* active() const { return current_ ? current_.get() : next_.get(); }

  /// Takes every reference waiting on `input` (an InputPort<msg::ReferenceTrajectory>), queues
  /// those that pass check_reference(nx, nu) and then advances to t. `warn` gets the reason of the
  /// first rejected one (later ones are only counted).
  template <class Input, class Warn>
  void take_all(Input& input, int nx, int nu, Time t, Warn&& warn) {
    while (auto m = input.take()) {
      ++received_;
      const std::string problem = check_reference(*m, nx, nu);
      if (!problem.empty()) {
        if (rejected_++ == 0) warn(problem);
        continue;
      }
      push(std::move(m), t);
    }
    advance(t);
  }
  std::int64_t received() const { return received_; }
  std::int64_t rejected() const { return rejected_; }

 private:
  std::shared_ptr<const msg::ReferenceTrajectory> current_, next_;
  std::int64_t received_ = 0, rejected_ = 0;
};

/// The reference at one instant. Vectors are sized once by resize().
struct ReferenceSample {
  Eigen::VectorXd x;     ///< nx, flat state (quaternion normalized)
  Eigen::VectorXd u;     ///< nu
  Eigen::VectorXd vdot;  ///< 6 + n, derivative of (omega, nu, r_dot)

  void resize(int nx, int nu, int nv) {
    x.setZero(nx);
    u.setZero(nu);
    vdot.setZero(nv);
  }
};

/// Samples a checked reference at time t into `out` (no allocation). n = joint count.
inline void sample_reference(const msg::ReferenceTrajectory& ref, Time t, int n, ReferenceSample& out) {
  const Eigen::Index nx = static_cast<Eigen::Index>(ref.nx);
  const Eigen::Index nv = 6 + n;
  const Eigen::Index N = static_cast<Eigen::Index>(ref.horizon());
  const auto [k, alpha] = locate(ref, t);
  const bool between = alpha > 0.0;
  const auto xa = ref.states.segment(k * nx, nx);
  if (!between) {
    out.x = xa;
  } else {
    const auto xb = ref.states.segment((k + 1) * nx, nx);
    out.x = (1.0 - alpha) * xa + alpha * xb;
    Eigen::Quaterniond qa(xa[3], xa[4], xa[5], xa[6]), qb(xb[3], xb[4], xb[5], xb[6]);
    qa.normalize();
    qb.normalize();
    const Eigen::Quaterniond q = qa.slerp(alpha, qb);  // Eigen's slerp takes the shortest arc
    out.x[3] = q.w();
    out.x[4] = q.x();
    out.x[5] = q.y();
    out.x[6] = q.z();
  }
  out.x.segment<4>(3).normalize();
  if (k < N) {
    out.vdot = (ref.states.segment((k + 1) * nx + 7 + n, nv) - ref.states.segment(k * nx + 7 + n, nv)) / ref.dt;
  } else {
    out.x.tail(nv).setZero();  // after the end: x_N at rest
    out.vdot.setZero();
  }
  out.u = ref.controls.segment(std::min(k, N - 1) * ref.nu, static_cast<Eigen::Index>(ref.nu));
}

}  // namespace osprey
