// PX4's thrust curve (osprey/multibody/thrust_curve.hpp).
#include "osprey/multibody/thrust_curve.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace osprey::multibody {

ThrustCurve::ThrustCurve(double factor, double max_thrust) : factor_(factor), max_thrust_(max_thrust) {
  if (!(factor >= 0.0 && factor <= 1.0))
    throw std::invalid_argument("thrust curve: THR_MDL_FAC must be in [0, 1], got " + std::to_string(factor));
  if (!(max_thrust > 0.0) || !std::isfinite(max_thrust))
    throw std::invalid_argument("thrust curve: the maximum thrust must be finite and > 0, got " +
                                std::to_string(max_thrust));
}

ThrustCurve ThrustCurve::collective(const Model& model) {
  const int nr = model.num_rotors();
  // Row 5 of B is the force along the base z axis per unit speed squared (k_t a_i . e_z).
  const double max_thrust = model.control_matrix().row(5).head(nr).dot(model.control_upper_bound().head(nr));
  return ThrustCurve(model.description().thrust_curve_factor, max_thrust);
}

double ThrustCurve::fraction(double u) const {
  const double c = std::clamp(u, 0.0, 1.0);
  return (1.0 - factor_) * c + factor_ * c * c;
}

double ThrustCurve::command_from_fraction(double r) const {
  const double c = std::clamp(r, 0.0, 1.0);
  if (c == 0.0) return 0.0;
  // u = (-(1 - f) + sqrt((1 - f)^2 + 4 f r)) / (2 f), rationalised: no cancellation, and f = 0 is u = r.
  const double a = 1.0 - factor_;
  return std::min(1.0, 2.0 * c / (a + std::sqrt(a * a + 4.0 * factor_ * c)));
}

}  // namespace osprey::multibody
