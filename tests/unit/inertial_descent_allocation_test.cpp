// feedback_linearization's inertial descent (plugins/feedback_linearization/inertial_descent.*)
// on a synthetic IMU: a level vehicle that follows the commanded acceleration exactly, sensed by
// a gyro and an accelerometer with constant biases. Checks the dead reckoning, the phases, each
// touchdown condition, the idle latch, and that nothing allocates once it runs.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "../../plugins/feedback_linearization/inertial_descent.hpp"
#include "allocation_counter.hpp"

namespace osprey::feedback_linearization {
namespace {

using Eigen::Vector3d;

constexpr double kGravity = 9.81;
constexpr Time kImuPeriod = 2'000'000;  // 500 Hz
const Vector3d kGyroBias(0.002, -0.003, 0.001);
const Vector3d kAccelBias(0.04, -0.03, 0.05);

/// How the simulated ground meets the vehicle.
enum class Ground { Hard, Soft, None };

/// A point-mass vehicle, level, whose acceleration is the descent's command, above a ground at
/// z = ground_z: a hard ground stops it within one IMU period (the accelerometer sees the whole
/// deceleration, tens of g), a soft one at 2.5 m/s^2 (below the impact threshold); with None the
/// vehicle does not respond to commands (it stays where it is).
struct Flight {
  InertialDescent descent{InertialDescentParameters{}};
  Ground ground = Ground::Hard;
  double ground_z = 0.1;
  Time t = 0;
  Vector3d p = Vector3d(0.3, -0.2, 1.0), v = Vector3d::Zero(), a = Vector3d::Zero();
  bool on_ground = false;
  long allocations = 0;  ///< heap allocations inside the descent's calls

  void physics(double dt) {
    if (on_ground) {
      if (ground == Ground::Soft && v.z() < 0) {
        a = Vector3d(0, 0, std::min(2.5, -v.z() / dt));
        v.z() += dt * a.z();
        return;
      }
      a.setZero();
      return;
    }
    p += dt * v + 0.5 * dt * dt * a;
    v += dt * a;
    if (p.z() <= ground_z && ground == Ground::Hard) {
      a = -v / dt;  // what the accelerometer sees over this sample
      v.setZero();
      on_ground = true;
    } else if (p.z() <= ground_z && ground == Ground::Soft) {
      on_ground = true;
    }
  }
  /// 4 ms: two IMU samples, then the valid estimate (anchor) or the descent's step.
  void step(bool estimate_valid) {
    const long before = ::osprey::test::allocation_count();
    for (int i = 0; i < 2; ++i) {
      t += kImuPeriod;
      physics(1e-9 * static_cast<double>(kImuPeriod));
      descent.add_imu(t, kGyroBias, a + Vector3d(0, 0, kGravity) + kAccelBias);
    }
    if (estimate_valid) {
      descent.anchor(t, t, Eigen::Matrix3d::Identity(), p, v, Vector3d::Zero());
      allocations += ::osprey::test::allocation_count() - before;
      return;
    }
    const InertialDescent::Command& c = descent.step(t, 0.0);
    allocations += ::osprey::test::allocation_count() - before;
    if (on_ground || c.idle) {
      a.setZero();
    } else if (ground != Ground::None) {
      a = c.acceleration;
    }
  }
  double seconds() const { return 1e-9 * static_cast<double>(t); }
};

TEST(InertialDescent, DeadReckonsFromTheLastEstimateHoldsDescendsAtTheSetSpeedAndIdlesOnTheImpact) {
  Flight f;
  for (int k = 0; k < 750; ++k) f.step(true);  // 3 s of valid estimates: the biases are learned
  EXPECT_EQ(f.descent.phase(), InertialDescent::Phase::Off);
  const double lost = f.seconds();
  double max_down = 0, descend_at = -1;
  while (f.descent.phase() != InertialDescent::Phase::Idle && f.seconds() < lost + 10) {
    f.step(false);
    max_down = std::max(max_down, -f.v.z());
    if (descend_at < 0 && f.descent.phase() == InertialDescent::Phase::Descend) descend_at = f.seconds();
    // The dead reckoning follows the truth (the biases were learned from the estimate).
    if (f.on_ground) continue;
    EXPECT_NEAR(f.descent.velocity().z(), f.v.z(), 0.02) << "t = " << f.seconds();
    EXPECT_NEAR(f.descent.position().z(), f.p.z(), 0.02) << "t = " << f.seconds();
    if (f.descent.phase() == InertialDescent::Phase::Descend && f.seconds() > descend_at + 1.5 && !f.on_ground) {
      EXPECT_NEAR(f.v.z(), -0.5, 0.02) << "t = " << f.seconds();
    }
  }
  EXPECT_EQ(f.allocations, 0);
  EXPECT_GT(descend_at, lost + 0.5);  // held the height for hold_s at least
  EXPECT_EQ(f.descent.touchdown(), InertialDescent::Touchdown::Impact);
  EXPECT_LT(max_down, 0.55);
  EXPECT_NEAR(f.seconds(), descend_at + 0.9 / 0.5 + 0.5, 0.7);  // 0.9 m at 0.5 m/s, plus the ramp
  // It backed off 0.5 m against its heading (x: yaw 0), on its dead reckoning.
  EXPECT_NEAR(f.p.x(), 0.3 - 0.5, 0.05);
  EXPECT_NEAR(f.p.y(), -0.2, 0.05);
  // Idle is latched: a valid estimate after touchdown does not bring the descent back.
  f.step(true);
  EXPECT_EQ(f.descent.phase(), InertialDescent::Phase::Idle);
  EXPECT_TRUE(f.descent.step(f.t, 0.0).idle);
  EXPECT_TRUE(f.descent.available(f.t + 1'000'000'000));
}

TEST(InertialDescent, ASoftTouchdownIsDetectedWhenTheVerticalSpeedStops) {
  Flight f;
  f.ground = Ground::Soft;
  for (int k = 0; k < 750; ++k) f.step(true);
  while (f.descent.phase() != InertialDescent::Phase::Idle && f.seconds() < 20) f.step(false);
  EXPECT_EQ(f.descent.touchdown(), InertialDescent::Touchdown::Stop);
  ASSERT_TRUE(f.on_ground);
}

TEST(InertialDescent, WithoutTouchdownTheRotorsIdleAtTheExpectedTime) {
  Flight f;
  f.ground = Ground::None;  // the vehicle does not come down (a stuck motor, a wrong mass model)
  for (int k = 0; k < 750; ++k) f.step(true);
  double descend_at = -1;
  while (f.descent.phase() != InertialDescent::Phase::Idle && f.seconds() < 30) {
    f.step(false);
    if (descend_at < 0 && f.descent.phase() == InertialDescent::Phase::Descend) descend_at = f.seconds();
  }
  EXPECT_EQ(f.descent.touchdown(), InertialDescent::Touchdown::Timeout);
  // 1.5 x (1.0 m / 0.5 m/s) + 1 s after the descent began.
  EXPECT_NEAR(f.seconds(), descend_at + 4.0, 0.05);
}

TEST(InertialDescent, AValidEstimateBeforeTouchdownEndsTheDescentAndAStoppedImuMakesItUnavailable) {
  Flight f;
  for (int k = 0; k < 750; ++k) f.step(true);
  EXPECT_TRUE(f.descent.available(f.t));
  for (int k = 0; k < 2000 && f.descent.phase() != InertialDescent::Phase::Descend; ++k) f.step(false);
  EXPECT_EQ(f.descent.phase(), InertialDescent::Phase::Descend);
  f.step(true);
  EXPECT_EQ(f.descent.phase(), InertialDescent::Phase::Off);
  EXPECT_TRUE(f.descent.available(f.t + 50'000'000));
  EXPECT_FALSE(f.descent.available(f.t + 50'000'001));  // imu_timeout_s without a sample
  InertialDescent never_anchored{InertialDescentParameters{}};
  never_anchored.add_imu(0, kGyroBias, Vector3d(0, 0, kGravity));
  EXPECT_FALSE(never_anchored.available(0));
}

}  // namespace
}  // namespace osprey::feedback_linearization
