#include "plan_sampling.hpp"

#include <algorithm>
#include <cmath>

namespace osprey::nmpc {

bool plan_state_at(const DynamicsModel& model, const Plan& plan, Time t, Eigen::VectorXd& tangent,
                   Eigen::VectorXd& out) {
  const Trajectory& s = plan.trajectory;
  const int N = static_cast<int>(s.u.size());
  if (N == 0 || s.x.size() != static_cast<std::size_t>(N) + 1 || !(plan.dt > 0.0)) return false;
  const double f = std::clamp(to_seconds(t - plan.start) / plan.dt, 0.0, static_cast<double>(N));
  const int k = std::min(static_cast<int>(std::floor(f)), N - 1);
  tangent.resize(model.ndx());
  out.resize(model.nx());
  model.difference(s.x[static_cast<std::size_t>(k)], s.x[static_cast<std::size_t>(k) + 1], tangent);
  tangent *= f - k;
  model.integrate(s.x[static_cast<std::size_t>(k)], tangent, out);
  return out.allFinite();
}

void resample(const Plan& plan, Time t, double dt, Trajectory& out) {
  const Trajectory& s = plan.trajectory;
  const int N = static_cast<int>(s.u.size());
  out.u.resize(static_cast<std::size_t>(N));
  out.x.resize(static_cast<std::size_t>(N) + 1);
  const auto at = [&](double offset) {  // fractional stage of the old grid
    return std::clamp((to_seconds(t - plan.start) + offset) / plan.dt, 0.0, static_cast<double>(N));
  };
  for (int k = 0; k <= N; ++k) {
    const double f = at(k * dt);
    const int i = std::min(static_cast<int>(std::floor(f)), N);
    out.x[static_cast<std::size_t>(k)] = s.x[static_cast<std::size_t>(std::min(static_cast<int>(std::lround(f)), N))];
    if (k == N) break;
    const int j = std::min(i, N - 1);
    const double w = std::clamp(f - j, 0.0, 1.0);
    const int j1 = std::min(j + 1, N - 1);
    out.u[static_cast<std::size_t>(k)] =
        (1.0 - w) * s.u[static_cast<std::size_t>(j)] + w * s.u[static_cast<std::size_t>(j1)];
  }
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace osprey::nmpc
