// Seeded random processes of the simulated plant: independent Gaussian streams and the wind gust
// (Ornstein-Uhlenbeck) process. Every stream is derived from the node's seed and a fixed stream
// number, so turning one noise source on or off does not change the samples of the others, and
// the same seed gives the same samples on every run.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>

namespace osprey::sim_mujoco {

/// SplitMix64 finalizer: decorrelates the seeds of the streams.
constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Standard normal samples from one seeded stream.
class GaussianStream {
 public:
  GaussianStream(std::uint64_t seed, std::uint64_t stream) : engine_(mix_seed(seed, stream)) {}
  /// One sample of N(0, stddev^2); 0 without drawing when stddev == 0.
  double operator()(double stddev) { return stddev > 0 ? stddev * normal_(engine_) : 0.0; }
  Eigen::Vector3d vector3(double stddev) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = (*this)(stddev);
    return v;
  }

 private:
  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Wind force on the vehicle: mean + a 3-axis Ornstein-Uhlenbeck gust with stationary standard
/// deviation `gust_std` and correlation time `time_constant`, discretized exactly:
///   g' = a g + gust_std sqrt(1 - a^2) n,  a = exp(-dt / time_constant),  n ~ N(0, I).
/// The gust starts from a draw of its stationary distribution.
class WindProcess {
 public:
  WindProcess(std::uint64_t seed, std::uint64_t stream, const Eigen::Vector3d& mean, double gust_std,
              double time_constant, double dt)
      : noise_(seed, stream), mean_(mean), std_(gust_std) {
    a_ = std::exp(-dt / time_constant);
    b_ = gust_std * std::sqrt(1.0 - a_ * a_);
    gust_ = noise_.vector3(gust_std);
  }
  /// The force for the next step [N], world frame.
  Eigen::Vector3d next() {
    if (std_ > 0) gust_ = a_ * gust_ + noise_.vector3(b_);
    return mean_ + gust_;
  }

 private:
  GaussianStream noise_;
  Eigen::Vector3d mean_;
  double std_ = 0, a_ = 0, b_ = 0;
  Eigen::Vector3d gust_ = Eigen::Vector3d::Zero();
};

}  // namespace osprey::sim_mujoco
