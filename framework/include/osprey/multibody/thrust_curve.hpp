// PX4's thrust curve: how a normalised collective thrust (SET_ATTITUDE_TARGET.thrust, an
// autopilot's per-motor throttle) maps to force, for the vehicle of a model YAML.
//
// PX4 (THR_MDL_FAC, the mixer's thrust model) assumes a rotor commanded to u in [0, 1] gives
//   F / F_max = (1 - f) u + f u^2,     f = THR_MDL_FAC in [0, 1],
// and inverts it per motor. osprey's rotors give k_t Omega^2 with Omega <= max_speed, so the full
// throttle u = 1 is max_speed: F_max = sum_i k_t,i (a_i . e_z) max_speed_i^2 for the collective
// (thrust along the base z axis; n k_t max_speed^2 for n rotors along z), k_t max_speed^2 for one
// rotor, and a rotor at throttle u turns at Omega^2 = max_speed^2 ((1 - f) u + f u^2).
// The factor comes from the model YAML's thrust_curve.thr_mdl_fac. Compensate the curve on one side
// only: with a non-zero factor here PX4's own THR_MDL_FAC stays 0 (docs/frames.md).
// Allocation-free; use it in control steps.
#pragma once

#include "osprey/multibody/model.hpp"

namespace osprey::multibody {

class ThrustCurve {
 public:
  /// @throws std::invalid_argument unless 0 <= factor <= 1 and max_thrust > 0, both finite.
  ThrustCurve(double factor, double max_thrust);
  /// The model's collective curve: its thrust_curve_factor, and F_max the thrust along the base z
  /// axis with every rotor at max_speed.
  static ThrustCurve collective(const Model& model);

  double factor() const { return factor_; }
  double max_thrust() const { return max_thrust_; }  ///< F_max [N]

  /// (1 - f) u + f u^2 with u clamped into [0, 1].
  double fraction(double u) const;
  /// The u in [0, 1] with fraction(u) = r (r clamped into [0, 1]); the root of f u^2 + (1 - f) u - r
  /// in the form that stays exact at f = 0.
  double command_from_fraction(double r) const;
  /// F = F_max fraction(u) [N].
  double force(double u) const { return max_thrust_ * fraction(u); }
  /// The normalised command u in [0, 1] for the force F [N] (clamped into [0, F_max]).
  double command(double force) const { return command_from_fraction(force / max_thrust_); }

 private:
  double factor_;
  double max_thrust_;
};

}  // namespace osprey::multibody
