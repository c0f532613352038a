#include "error_state_ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "osprey/geometry/lie.hpp"

namespace osprey::mocap_ekf {

namespace {

using geometry::hat;
using geometry::so3_exp;
using geometry::so3_log;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

Matrix3 orthonormalized(const Matrix3& R) { return Eigen::Quaterniond(R).normalized().toRotationMatrix(); }

}  // namespace

ErrorStateEkf::ErrorStateEkf(const FilterParameters& parameters) : params_(parameters) {
  const double sp = params_.mocap_attitude_std * params_.mocap_attitude_std;
  const double sq = params_.mocap_position_std * params_.mocap_position_std;
  measurement_covariance_.setZero();
  measurement_covariance_.diagonal() << sp, sp, sp, sq, sq, sq;
  initial_covariance_.setZero();
  const double sv = params_.initial_velocity_std * params_.initial_velocity_std;
  const double sg = params_.initial_gyro_bias_std * params_.initial_gyro_bias_std;
  const double sa = params_.initial_accel_bias_std * params_.initial_accel_bias_std;
  for (int i = 0; i < 3; ++i) {
    initial_covariance_(block::kAttitude + i, block::kAttitude + i) = sp;
    initial_covariance_(block::kPosition + i, block::kPosition + i) = sq;
    initial_covariance_(block::kVelocity + i, block::kVelocity + i) = sv;
    initial_covariance_(block::kGyroBias + i, block::kGyroBias + i) = sg;
    initial_covariance_(block::kAccelBias + i, block::kAccelBias + i) = sa;
  }
  ring_.resize(static_cast<std::size_t>(std::max(2, params_.history_length)));
  pending_.reserve(static_cast<std::size_t>(std::max(1, params_.max_pending)));
}

bool ErrorStateEkf::add_imu(Time t, const Vector3& angular_velocity, const Vector3& specific_force) {
  ++counters_.imu_received;
  if (!angular_velocity.allFinite() || !specific_force.allFinite() || (has_imu_ && t <= latest_imu_time_)) {
    ++counters_.imu_rejected;
    return false;
  }
  if (count_ == ring_.size()) drop_oldest();
  ++count_;
  Entry& e = at(count_ - 1);
  e.t = t;
  e.kind = Kind::Imu;
  e.gyro = angular_velocity;
  e.accel = specific_force;
  e.has_state = false;
  if (count_ >= 2 && at(count_ - 2).has_state) {
    propagate(at(count_ - 2), e);
    e.has_state = true;
  }
  has_imu_ = true;
  latest_imu_time_ = t;
  latest_gyro_ = angular_velocity;
  latest_accel_ = specific_force;
  return true;
}

void ErrorStateEkf::add_mocap(Time t, const Vector3& position, const Matrix3& rotation) {
  ++counters_.mocap_received;
  auto it = std::upper_bound(pending_.begin(), pending_.end(), t, [](Time a, const Pending& b) { return a < b.t; });
  if (pending_.size() == pending_.capacity()) {
    ++counters_.mocap_overflow;
    if (it == pending_.begin()) return;  // the new pose is the oldest: it is the one dropped
    pending_.erase(pending_.begin());
    it = std::upper_bound(pending_.begin(), pending_.end(), t, [](Time a, const Pending& b) { return a < b.t; });
  }
  Pending p;
  p.t = t;
  p.p = position;
  p.R = orthonormalized(rotation);
  pending_.insert(it, p);  // within capacity: no allocation
}

void ErrorStateEkf::process() {
  std::size_t used = 0;
  for (; used < pending_.size() && has_imu_ && pending_[used].t <= latest_imu_time_; ++used) {
    const Pending& m = pending_[used];
    // Insertion point: after every entry with t <= m.t (the newest entries are searched first).
    std::size_t i = count_;
    while (i > 0 && at(i - 1).t > m.t) --i;
    if (initialized_ && (i == 0 || !at(i - 1).has_state)) {
      ++counters_.mocap_too_old;
      continue;
    }
    // IMU measurement at m.t, linear between the neighbours.
    Vector3 gyro = latest_gyro_, accel = latest_accel_;
    if (i > 0 && i < count_) {
      const Entry& a = at(i - 1);
      const Entry& b = at(i);
      const double span = to_seconds(b.t - a.t);
      const double s = span > 0 ? to_seconds(m.t - a.t) / span : 0.0;
      gyro = a.gyro + s * (b.gyro - a.gyro);
      accel = a.accel + s * (b.accel - a.accel);
    } else if (i < count_) {
      gyro = at(i).gyro;
      accel = at(i).accel;
    } else if (i > 0) {
      gyro = at(i - 1).gyro;
      accel = at(i - 1).accel;
    }
    const std::size_t slot = insert_slot(i);
    if (slot == kNone) {
      ++counters_.mocap_too_old;
      continue;
    }
    Entry& e = at(slot);
    e.t = m.t;
    e.gyro = gyro;
    e.accel = accel;
    e.pose_p = m.p;
    e.pose_R = m.R;
    e.has_state = false;
    if (!initialized_) {
      e.kind = Kind::PoseInitialize;
      initialized_ = true;
      ++counters_.mocap_fused;
      last_fused_ = m.t;
    } else {
      e.kind = Kind::PosePending;
    }
    replay(slot);
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
}

void ErrorStateEkf::drop_oldest() {
  head_ = (head_ + 1) % ring_.size();
  --count_;
}

std::size_t ErrorStateEkf::insert_slot(std::size_t i) {
  if (count_ == ring_.size()) {
    drop_oldest();
    if (i == 0) return kNone;
    --i;
  }
  ++count_;
  for (std::size_t k = count_ - 1; k > i; --k) at(k) = at(k - 1);
  return i;
}

void ErrorStateEkf::replay(std::size_t from) {
  Vector6 residual;
  Matrix6 S;
  for (std::size_t j = from; j < count_; ++j) {
    Entry& e = at(j);
    if (e.kind == Kind::PoseInitialize) {
      e.x = neutral_;
      initialize_at(e, false);
      continue;
    }
    if (j == 0 || !at(j - 1).has_state) {
      e.has_state = false;
      continue;
    }
    propagate(at(j - 1), e);
    e.has_state = true;
    switch (e.kind) {
      case Kind::PosePending: {
        last_nis_ = innovation(e, residual, S);
        if (last_nis_ <= params_.gate_chi2) {
          e.kind = Kind::PoseAccepted;
          fuse(e, residual, S);
          consecutive_rejections_ = 0;
          ++counters_.mocap_fused;
          last_fused_ = std::max(last_fused_, e.t);
        } else if (++consecutive_rejections_ >= params_.reinit_after_rejections) {
          e.kind = Kind::PoseReinitialize;
          initialize_at(e, true);
          consecutive_rejections_ = 0;
          ++counters_.reinitializations;
          ++counters_.mocap_fused;
          last_fused_ = std::max(last_fused_, e.t);
        } else {
          e.kind = Kind::PoseRejected;
          ++counters_.mocap_outliers;
        }
        break;
      }
      case Kind::PoseAccepted:
        innovation(e, residual, S);
        fuse(e, residual, S);
        break;
      case Kind::PoseReinitialize: initialize_at(e, true); break;
      case Kind::Imu:
      case Kind::PoseRejected:
      case Kind::PoseInitialize: break;
    }
  }
}

void ErrorStateEkf::initialize_at(Entry& e, bool keep_velocity_and_biases) {
  e.x.R = e.pose_R;
  e.x.p = e.pose_p;
  if (!keep_velocity_and_biases) {
    e.x.v.setZero();
    e.x.gyro_bias.setZero();
    e.x.accel_bias.setZero();
  }
  e.P = initial_covariance_;
  e.has_state = true;
}

void ErrorStateEkf::propagate(const Entry& from, Entry& to) const {
  const double dt = to_seconds(to.t - from.t);
  to.x = from.x;
  to.P = from.P;
  if (!(dt > 0)) return;
  const NominalState& x = from.x;
  const Vector3 w = 0.5 * (from.gyro + to.gyro) - x.gyro_bias;
  const Vector3 f = 0.5 * (from.accel + to.accel) - x.accel_bias;
  const Matrix3 dR = so3_exp(w * dt);
  const Matrix3 R_mid = x.R * so3_exp(w * (0.5 * dt));
  const Vector3 gravity(0.0, 0.0, -params_.gravity);
  const Vector3 a = R_mid * f + gravity;
  to.x.R = orthonormalized(x.R * dR);
  to.x.p = x.p + dt * x.v + (0.5 * dt * dt) * a;
  to.x.v = x.v + dt * a;

  // Error transition, first order in dt (dtheta' = -hat(w) dtheta - db_g, dv' = -R hat(f) dtheta - R db_a).
  Covariance F = Covariance::Identity();
  const Matrix3 I = Matrix3::Identity();
  const Matrix3 RF = R_mid * hat(f);
  F.block<3, 3>(block::kAttitude, block::kAttitude) = dR.transpose();
  F.block<3, 3>(block::kAttitude, block::kGyroBias) = -dt * I;
  F.block<3, 3>(block::kPosition, block::kAttitude) = (-0.5 * dt * dt) * RF;
  F.block<3, 3>(block::kPosition, block::kVelocity) = dt * I;
  F.block<3, 3>(block::kPosition, block::kAccelBias) = (-0.5 * dt * dt) * R_mid;
  F.block<3, 3>(block::kVelocity, block::kAttitude) = -dt * RF;
  F.block<3, 3>(block::kVelocity, block::kAccelBias) = -dt * R_mid;
  to.P = F * from.P * F.transpose();
  // Discrete process noise of white rate / acceleration noise and bias random walks.
  const double qg = params_.gyro_noise_density * params_.gyro_noise_density;
  const double qa = params_.accel_noise_density * params_.accel_noise_density;
  const double qbg = params_.gyro_bias_random_walk * params_.gyro_bias_random_walk;
  const double qba = params_.accel_bias_random_walk * params_.accel_bias_random_walk;
  for (int i = 0; i < 3; ++i) {
    to.P(block::kAttitude + i, block::kAttitude + i) += qg * dt;
    to.P(block::kPosition + i, block::kPosition + i) += qa * dt * dt * dt / 3.0;
    to.P(block::kPosition + i, block::kVelocity + i) += qa * dt * dt / 2.0;
    to.P(block::kVelocity + i, block::kPosition + i) += qa * dt * dt / 2.0;
    to.P(block::kVelocity + i, block::kVelocity + i) += qa * dt;
    to.P(block::kGyroBias + i, block::kGyroBias + i) += qbg * dt;
    to.P(block::kAccelBias + i, block::kAccelBias + i) += qba * dt;
  }
}

double ErrorStateEkf::innovation(const Entry& e, Vector6& residual, Matrix6& S) const {
  residual.head<3>() = so3_log(e.x.R.transpose() * e.pose_R);
  residual.tail<3>() = e.pose_p - e.x.p;
  S = e.P.topLeftCorner<6, 6>() + measurement_covariance_;
  const Eigen::LLT<Matrix6> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return residual.dot(llt.solve(residual));
}

void ErrorStateEkf::fuse(Entry& e, const Vector6& residual, const Matrix6& S) const {
  const Eigen::LLT<Matrix6> llt(S);
  if (llt.info() != Eigen::Success) return;
  // K = P H^T S^-1 with H = [I_6 0]: K^T = S^-1 (P H^T)^T, S symmetric.
  const Eigen::Matrix<double, 6, kErrorSize> Kt = llt.solve(e.P.topRows<6>());
  const Eigen::Matrix<double, kErrorSize, 6> K = Kt.transpose();
  const Eigen::Matrix<double, kErrorSize, 1> dx = K * residual;
  Covariance IKH = Covariance::Identity();
  IKH.leftCols<6>() -= K;
  Covariance P = IKH * e.P * IKH.transpose();
  P.noalias() += K * measurement_covariance_ * K.transpose();  // Joseph form
  // Inject the error into the nominal state and reset it (attitude reset Jacobian I - hat(dtheta)/2).
  const Vector3 dtheta = dx.segment<3>(block::kAttitude);
  e.x.R = orthonormalized(e.x.R * so3_exp(dtheta));
  e.x.p += dx.segment<3>(block::kPosition);
  e.x.v += dx.segment<3>(block::kVelocity);
  e.x.gyro_bias += dx.segment<3>(block::kGyroBias);
  e.x.accel_bias += dx.segment<3>(block::kAccelBias);
  Covariance G = Covariance::Identity();
  G.block<3, 3>(block::kAttitude, block::kAttitude) -= 0.5 * hat(dtheta);
  e.P = G * P * G.transpose();
  e.P = 0.5 * (e.P + e.P.transpose()).eval();
}

Time ErrorStateEkf::time() const { return count_ > 0 && at(count_ - 1).has_state ? at(count_ - 1).t : 0; }

const NominalState& ErrorStateEkf::state() const {
  return count_ > 0 && at(count_ - 1).has_state ? at(count_ - 1).x : neutral_;
}

const Covariance& ErrorStateEkf::covariance() const {
  return count_ > 0 && at(count_ - 1).has_state ? at(count_ - 1).P : zero_covariance_;
}

void ErrorStateEkf::extrapolate(const NominalState& x, const Vector3& angular_velocity, const Vector3& specific_force,
                                double dt, NominalState& out) const {
  out = x;
  if (!(dt > 0)) return;
  const Vector3 w = angular_velocity - x.gyro_bias;
  const Vector3 f = specific_force - x.accel_bias;
  const Vector3 a = x.R * so3_exp(w * (0.5 * dt)) * f + Vector3(0.0, 0.0, -params_.gravity);
  out.R = orthonormalized(x.R * so3_exp(w * dt));
  out.p = x.p + dt * x.v + (0.5 * dt * dt) * a;
  out.v = x.v + dt * a;
}

}  // namespace osprey::mocap_ekf
