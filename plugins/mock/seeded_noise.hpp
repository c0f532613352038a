// Gaussian noise on a mock's output, drawn from the node's seed so that a run repeats exactly.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "osprey/descriptor.hpp"
#include "osprey/params.hpp"

namespace osprey::mock {

class SeededNoise {
 public:
  /// The `noise_std` parameter (standard deviation, >= 0; 0: no noise), described by `what`.
  static ParamSpec param(std::string what) {
    return ParamSpec::real("noise_std", 0.0).at_least(0).describe(std::move(what));
  }
  void configure(const Params& p, std::uint64_t seed) {
    std_ = p.get_double("noise_std");
    rng_.seed(seed);
  }
  /// Adds independent N(0, noise_std^2) samples to every element.
  void add(std::vector<double>& v) {
    if (std_ <= 0) return;
    std::normal_distribution<double> n(0.0, std_);
    for (double& x : v) x += n(rng_);
  }

 private:
  double std_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace osprey::mock
