// The mocap_ekf estimator plugin, driven by hand with synthetic sensors: an IMU (1 kHz, white
// noise and constant biases) and motion capture (120 Hz, noise, latency, stamped at measurement
// time) generated from a known smooth motion of the base link. Convergence of pose, velocities
// and biases; delayed measurements; dropouts (prediction, stale flag, recovery); outliers;
// re-initialization; joint pass-through and filtering; parameter validation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "node_harness.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kG = 9.81;
constexpr Time kMs = 1'000'000;

std::string model_path() { return source_path("configs/models/quadrotor_arm.yaml").string(); }

/// A smooth motion of the base link: position sines, ZYX Euler angles sines.
struct Truth {
  Vector3d p, v, a;  // world
  Matrix3d R;
  Vector3d omega;  // body
  Vector3d nu() const { return R.transpose() * v; }
  Vector3d specific_force() const { return R.transpose() * (a + Vector3d(0, 0, kG)); }
};

Truth truth_at(double t) {
  Truth s;
  s.p << 0.8 * std::sin(0.7 * t), 0.6 * std::sin(0.9 * t + 0.5), 1.0 + 0.3 * std::sin(1.1 * t);
  s.v << 0.8 * 0.7 * std::cos(0.7 * t), 0.6 * 0.9 * std::cos(0.9 * t + 0.5), 0.3 * 1.1 * std::cos(1.1 * t);
  s.a << -0.8 * 0.49 * std::sin(0.7 * t), -0.6 * 0.81 * std::sin(0.9 * t + 0.5), -0.3 * 1.21 * std::sin(1.1 * t);
  const double psi = 0.4 * std::sin(0.3 * t), psi_d = 0.4 * 0.3 * std::cos(0.3 * t);
  const double th = 0.25 * std::sin(0.8 * t + 0.3), th_d = 0.25 * 0.8 * std::cos(0.8 * t + 0.3);
  const double ph = 0.2 * std::sin(1.0 * t + 1.0), ph_d = 0.2 * std::cos(1.0 * t + 1.0);
  s.R = (Eigen::AngleAxisd(psi, Vector3d::UnitZ()) * Eigen::AngleAxisd(th, Vector3d::UnitY()) *
         Eigen::AngleAxisd(ph, Vector3d::UnitX()))
            .toRotationMatrix();
  s.omega << ph_d - psi_d * std::sin(th), th_d * std::cos(ph) + psi_d * std::sin(ph) * std::cos(th),
      -th_d * std::sin(ph) + psi_d * std::cos(ph) * std::cos(th);
  return s;
}

struct Scenario {
  double duration = 8.0;
  Time latency = 25 * kMs;
  double mocap_rate = 120.0;
  double gyro_std = 3e-3, accel_std = 3e-2;  // per sample at 1 kHz
  double mocap_position_std = 5e-4, mocap_attitude_std = 2e-3;
  Vector3d gyro_bias{0.01, -0.02, 0.015};
  Vector3d accel_bias{0.1, -0.05, 0.08};
  std::function<bool(double)> mocap_present = [](double) { return true; };
  /// Added to the mocap position of the sample stamped at t (outliers, jumps).
  std::function<Vector3d(double)> mocap_offset = [](double) { return Vector3d::Zero(); };
  /// Stamp poses with their arrival time instead of their measurement time (what a filter that
  /// ignores the latency would see).
  bool stamp_at_arrival = false;
  std::string extra_params;
};

struct Record {
  double t = 0;
  bool valid = false;
  VectorXd x;
  Truth truth;
  std::vector<double> diagnostics;
};

struct EkfRun {
  std::vector<Record> records;
  Value reports;
};

std::string ekf_params(const Scenario& s) {
  // Densities of the generated white noise: per-sample std / sqrt(rate).
  return "{model: " + model_path() + ", gyro_noise_density: " + std::to_string(s.gyro_std / std::sqrt(1000.0)) +
         ", accel_noise_density: " + std::to_string(s.accel_std / std::sqrt(1000.0)) +
         ", mocap_position_std: " + std::to_string(s.mocap_position_std) +
         ", mocap_attitude_std: " + std::to_string(s.mocap_attitude_std) + s.extra_params + "}";
}

EkfRun simulate(const Scenario& s) {
  NodeHarness node("mocap_ekf", ekf_params(s));
  auto& imu = node.writer<msg::Imu>("imu");
  auto& mocap = node.writer<msg::Pose>("mocap");
  auto& state = node.reader<msg::MultibodyState>("state");
  auto& diagnostics = node.reader<msg::Vector>("diagnostics");
  node.activate();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal;
  auto noise3 = [&](double std) { return Vector3d(std * normal(rng), std * normal(rng), std * normal(rng)); };

  std::deque<msg::Pose> in_flight;  // mocap samples waiting out their latency
  std::int64_t next_mocap = 0;
  EkfRun out;
  const Time end = from_seconds(s.duration);
  for (Time t = 0; t <= end; t += kMs) {
    const Truth truth = truth_at(to_seconds(t));
    msg::Imu m;
    m.stamp = t;
    m.angular_velocity = truth.omega + s.gyro_bias + noise3(s.gyro_std);
    m.linear_acceleration = truth.specific_force() + s.accel_bias + noise3(s.accel_std);
    imu.publish(m);
    for (Time stamp = static_cast<Time>(static_cast<double>(next_mocap) * 1e9 / s.mocap_rate + 0.5); stamp <= t;
         stamp = static_cast<Time>(static_cast<double>(++next_mocap) * 1e9 / s.mocap_rate + 0.5)) {
      const double ts = to_seconds(stamp);
      if (!s.mocap_present(ts)) continue;
      const Truth at = truth_at(ts);
      msg::Pose pose;
      pose.stamp = stamp;
      pose.position = at.p + noise3(s.mocap_position_std) + s.mocap_offset(ts);
      pose.orientation = geometry::wxyz_from_rotation(at.R * geometry::so3_exp(noise3(s.mocap_attitude_std)));
      in_flight.push_back(pose);
    }
    while (!in_flight.empty() && in_flight.front().stamp + s.latency <= t) {
      if (s.stamp_at_arrival) in_flight.front().stamp = t;
      mocap.publish(in_flight.front());
      in_flight.pop_front();
    }
    if (t % (4 * kMs) == 0) {
      node.step(t);
      while (auto x = state.take()) {
        Record r;
        r.t = to_seconds(x->stamp);
        r.valid = x->valid;
        r.x = x->x;
        r.truth = truth_at(r.t);
        if (auto d = diagnostics.take()) r.diagnostics = d->data;
        out.records.push_back(std::move(r));
      }
    }
  }
  node.deactivate();
  out.reports = node.reports();
  return out;
}

// Errors of one record (n = 2 joints in quadrotor_arm: x = p, q, r[2], omega, nu, r_dot[2]).
double position_error(const Record& r) { return (r.x.head<3>() - r.truth.p).norm(); }
double attitude_error(const Record& r) {
  const Matrix3d R = geometry::rotation_from_wxyz(r.x[3], r.x[4], r.x[5], r.x[6]);
  return geometry::so3_log(r.truth.R.transpose() * R).norm();
}
double velocity_error(const Record& r) { return (r.x.segment<3>(12) - r.truth.nu()).norm(); }
double rate_error(const Record& r) { return (r.x.segment<3>(9) - r.truth.omega).norm(); }

template <class F>
double rms(const EkfRun& run, double from, double to, F&& error) {
  double sum = 0;
  int count = 0;
  for (const Record& r : run.records)
    if (r.t >= from && r.t <= to) {
      sum += error(r) * error(r);
      ++count;
    }
  return count ? std::sqrt(sum / count) : std::numeric_limits<double>::infinity();
}
template <class F>
double worst(const EkfRun& run, double from, double to, F&& error) {
  double m = 0;
  for (const Record& r : run.records)
    if (r.t >= from && r.t <= to) m = std::max(m, error(r));
  return m;
}
std::int64_t report(const EkfRun& r, const char* key) {
  const Value* v = r.reports.find(key);
  return v ? v->as_int() : -1;
}

TEST(MocapEkf, ConvergesToTheTrueMotionWithDelayedMocap) {
  const Scenario s;
  const EkfRun r = simulate(s);
  ASSERT_FALSE(r.records.empty());
  // Initialized from the first pose (stamp 0, arriving after the 25 ms latency) at rest: the
  // true motion starts at 0.8 m/s, so the first outputs are off by up to |v| (latency + step).
  EXPECT_LE(r.records.front().t, 0.032);
  EXPECT_LT(position_error(r.records.front()), 0.03);
  EXPECT_LT(worst(r, 0.5, 8.0, position_error), 5e-3);
  for (const Record& rec : r.records) EXPECT_EQ(rec.x.size(), 13 + 2 * 2);
  EXPECT_LT(rms(r, 3.0, 8.0, position_error), 1e-3);
  EXPECT_LT(rms(r, 3.0, 8.0, velocity_error), 0.01);
  EXPECT_LT(worst(r, 3.0, 8.0, velocity_error), 0.03);
  EXPECT_LT(worst(r, 3.0, 8.0, attitude_error), 6e-3);
  EXPECT_LT(rms(r, 3.0, 8.0, rate_error), 8e-3);  // the gyro noise floor: 3e-3 per axis (5.2e-3 norm), bias removed
  for (const Record& rec : r.records)
    if (rec.t > 0.1) {
      EXPECT_TRUE(rec.valid) << "at " << rec.t;
    }
  // Biases estimated (diagnostics 15..17 gyro, 18..20 accelerometer).
  const Record& last = r.records.back();
  ASSERT_EQ(last.diagnostics.size(), 23u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(last.diagnostics[15 + i], s.gyro_bias[i], 2e-3) << "gyro bias " << i;
    EXPECT_NEAR(last.diagnostics[18 + i], s.accel_bias[i], 0.03) << "accelerometer bias " << i;
  }
  EXPECT_EQ(report(r, "mocap_outliers"), 0);
  EXPECT_EQ(report(r, "mocap_too_old"), 0);
  EXPECT_GT(report(r, "mocap_fused"), 900);
}

TEST(MocapEkf, FusingAtTheStampBeatsIgnoringTheLatency) {
  // 60 ms of latency (15 filter steps): fused at their stamps the poses still give sub-mm
  // accuracy; the same poses fused as if measured on arrival lag the motion by centimetres.
  Scenario s;
  s.latency = 60 * kMs;
  const EkfRun stamped = simulate(s);
  EXPECT_LT(rms(stamped, 3.0, 8.0, position_error), 1e-3);
  EXPECT_LT(rms(stamped, 3.0, 8.0, velocity_error), 0.01);
  EXPECT_EQ(report(stamped, "mocap_too_old"), 0);
  s.stamp_at_arrival = true;
  s.extra_params = ", gate_chi2: 1e12";  // keep every pose: compare estimates, not the gate
  const EkfRun naive = simulate(s);
  EXPECT_GT(rms(naive, 3.0, 8.0, position_error), 10 * rms(stamped, 3.0, 8.0, position_error));
}

TEST(MocapEkf, DropoutPredictsThenFlagsStaleThenRecovers) {
  Scenario s;
  s.duration = 7.0;
  s.mocap_present = [](double t) { return t < 4.0 || t >= 5.5; };
  const EkfRun r = simulate(s);
  double sigma_before = 0, sigma_end = 0;
  bool published_during = false;
  for (const Record& rec : r.records) {
    if (rec.t > 0.1 && rec.t < 4.2) {
      EXPECT_TRUE(rec.valid) << "at " << rec.t;
    }
    // Last pose stamped < 4.0 s; stale_timeout_s 0.25 (default) counts from that stamp.
    if (rec.t > 4.26 && rec.t < 5.5) {
      EXPECT_FALSE(rec.valid) << "at " << rec.t;
      published_during = true;
    }
    if (rec.t > 5.7) {
      EXPECT_TRUE(rec.valid) << "at " << rec.t;
    }
    if (std::abs(rec.t - 3.9) < 2e-3) sigma_before = rec.diagnostics[3];
    if (std::abs(rec.t - 5.5) < 2e-3) sigma_end = rec.diagnostics[3];
  }
  EXPECT_TRUE(published_during);
  // The covariance grows while predicting; the prediction itself stays close (biases estimated).
  EXPECT_GT(sigma_end, 20 * sigma_before);
  EXPECT_LT(worst(r, 4.0, 5.5, position_error), 0.1);
  EXPECT_LT(worst(r, 4.0, 5.5, attitude_error), 0.02);
  // Recovered: the first poses after the gap pass the gate (the covariance grew with the gap).
  EXPECT_LT(rms(r, 6.0, 7.0, position_error), 2e-3);
  EXPECT_LT(rms(r, 6.0, 7.0, velocity_error), 0.03);
  EXPECT_EQ(report(r, "mocap_outliers"), 0);
  EXPECT_GT(report(r, "stale_steps"), 250);
}

TEST(MocapEkf, RejectsAnOutlierByTheChiSquareGate) {
  Scenario s;
  s.duration = 5.0;
  // One sample 30 cm off: the one stamped at 3.0 s (samples are 8.3 ms apart).
  s.mocap_offset = [](double t) { return std::abs(t - 3.0) < 1e-3 ? Vector3d(0.3, 0, 0) : Vector3d::Zero(); };
  const EkfRun r = simulate(s);
  EXPECT_EQ(report(r, "mocap_outliers"), 1);
  EXPECT_EQ(report(r, "reinitializations"), 0);
  EXPECT_LT(worst(r, 2.9, 3.5, position_error), 4e-3);
}

TEST(MocapEkf, ReinitializesAfterConsecutiveRejections) {
  // The motion-capture frame jumps by 0.5 m for good: after reinit_after_rejections (5)
  // consecutive rejections the filter takes the new pose instead of predicting forever.
  Scenario s;
  s.duration = 5.0;
  s.extra_params = ", reinit_after_rejections: 5";
  s.mocap_offset = [](double t) { return t >= 3.0 ? Vector3d(0, 0.5, 0) : Vector3d::Zero(); };
  const EkfRun r = simulate(s);
  EXPECT_EQ(report(r, "reinitializations"), 1);
  EXPECT_EQ(report(r, "mocap_outliers"), 4);
  for (const Record& rec : r.records)
    if (rec.t > 4.0) {
      EXPECT_LT((rec.x.head<3>() - rec.truth.p - Vector3d(0, 0.5, 0)).norm(), 5e-3) << rec.t;
    }
}

TEST(MocapEkf, IsDeterministic) {
  Scenario s;
  s.duration = 2.0;
  const EkfRun a = simulate(s), b = simulate(s);
  ASSERT_EQ(a.records.size(), b.records.size());
  for (std::size_t i = 0; i < a.records.size(); ++i) ASSERT_EQ(a.records[i].x, b.records[i].x) << i;
}

TEST(MocapEkf, PublishesNothingBeforeTheFirstPose) {
  NodeHarness node("mocap_ekf", "{model: " + model_path() + "}");
  auto& imu = node.writer<msg::Imu>("imu");
  auto& state = node.reader<msg::MultibodyState>("state");
  node.activate();
  for (Time t = 0; t < 100 * kMs; t += 4 * kMs) {
    msg::Imu m;
    m.stamp = t;
    m.linear_acceleration = Vector3d(0, 0, kG);
    imu.publish(m);
    node.step(t);
  }
  EXPECT_EQ(state.received(), 0u);
}

TEST(MocapEkf, PassesJointStatesThroughAndFiltersThemOnRequest) {
  for (const double cutoff : {0.0, 5.0}) {
    NodeHarness node("mocap_ekf", "{model: " + model_path() + ", joint_lowpass_hz: " + std::to_string(cutoff) + "}");
    auto& imu = node.writer<msg::Imu>("imu");
    auto& mocap = node.writer<msg::Pose>("mocap");
    auto& joints = node.writer<msg::JointState>("joints");
    auto& state = node.reader<msg::MultibodyState>("state");
    node.activate();
    std::vector<std::shared_ptr<const msg::MultibodyState>> out;
    for (Time t = 0; t <= 1000 * kMs; t += 4 * kMs) {
      msg::Imu m;
      m.stamp = t;
      m.linear_acceleration = Vector3d(0, 0, kG);
      imu.publish(m);
      msg::Pose pose;
      pose.stamp = t;
      pose.position = Vector3d(0, 0, 1);
      mocap.publish(pose);
      msg::JointState j;
      j.stamp = t;
      // A step of the joint angles at 0.5 s; rates constant.
      j.position = t < 500 * kMs ? Eigen::Vector2d(1.5, 0.2) : Eigen::Vector2d(2.0, -0.3);
      j.velocity = Eigen::Vector2d(0.1, -0.2);
      joints.publish(j);
      node.step(t);
      while (auto x = state.take()) out.push_back(x);
    }
    ASSERT_FALSE(out.empty());
    const auto at = [&](Time t) {
      for (const auto& x : out)
        if (x->stamp == t) return x;
      return out.front();
    };
    EXPECT_TRUE(at(400 * kMs)->valid);
    EXPECT_NEAR(at(400 * kMs)->x[7], 1.5, 1e-12);
    EXPECT_NEAR(at(400 * kMs)->x[16], -0.2, 1e-12);  // r_dot[1] = x[13 + n + 1]
    if (cutoff == 0.0) {
      EXPECT_DOUBLE_EQ(at(504 * kMs)->x[7], 2.0);
      EXPECT_DOUBLE_EQ(at(504 * kMs)->x[8], -0.3);
    } else {
      // First-order response, time constant 1 / (2 pi 5 Hz) = 32 ms: 4 ms after the step about 12 %,
      // 200 ms after it done.
      const double early = (at(504 * kMs)->x[7] - 1.5) / 0.5;
      EXPECT_GT(early, 0.05);
      EXPECT_LT(early, 0.3);
      EXPECT_NEAR(at(700 * kMs)->x[7], 2.0, 1e-2);
    }
  }
}

TEST(MocapEkf, StaleWhileConnectedJointsAreMissingAndRejectsMalformedJointStates) {
  NodeHarness node("mocap_ekf", "{model: " + model_path() + "}");
  auto& imu = node.writer<msg::Imu>("imu");
  auto& mocap = node.writer<msg::Pose>("mocap");
  auto& joints = node.writer<msg::JointState>("joints");
  auto& state = node.reader<msg::MultibodyState>("state");
  node.activate();
  for (Time t = 0; t <= 200 * kMs; t += 4 * kMs) {
    msg::Imu m;
    m.stamp = t;
    m.linear_acceleration = Vector3d(0, 0, kG);
    imu.publish(m);
    msg::Pose pose;
    pose.stamp = t;
    mocap.publish(pose);
    msg::JointState j;  // three joints for a two-joint model
    j.stamp = t;
    j.position = Eigen::Vector3d(1, 2, 3);
    joints.publish(j);
    node.step(t);
  }
  ASSERT_GT(state.received(), 0u);
  while (auto x = state.take()) EXPECT_FALSE(x->valid);
  node.deactivate();
  EXPECT_EQ(node.report_int("joints_rejected"), 51);
  ASSERT_FALSE(node.warnings().empty());
}

TEST(MocapEkf, RejectsBadParametersNamingTheField) {
  const std::string model = "model: " + model_path();
  EXPECT_NE(configure_error("mocap_ekf", "{" + model + ", gate_chi2: 0.5}").find("gate_chi2"), std::string::npos);
  EXPECT_NE(configure_error("mocap_ekf", "{" + model + ", history_length: 2}").find("history_length"),
            std::string::npos);
  EXPECT_NE(configure_error("mocap_ekf", "{" + model + ", mocap_position_std: -1}").find("mocap_position_std"),
            std::string::npos);
  EXPECT_NE(configure_error("mocap_ekf", "{" + model + ", stale_timeout_s: 0}").find("stale_timeout_s"),
            std::string::npos);
  EXPECT_NE(configure_error("mocap_ekf", "{" + model + ", gyro_noise_densty: 1e-3}").find("gyro_noise_densty"),
            std::string::npos);
  EXPECT_NE(configure_error("mocap_ekf", "{}").find("model"), std::string::npos);
  const std::string missing = configure_error("mocap_ekf", "{model: /nonexistent/model.yaml}");
  EXPECT_NE(missing.find("model"), std::string::npos) << missing;
  EXPECT_EQ(configure_error("mocap_ekf", "{" + model + "}"), "");
}

}  // namespace
}  // namespace osprey::test
