// The prioritized rotor allocation lives in the framework (osprey/multibody/rotor_allocation.hpp),
// shared with the autopilot emulator's mixer; this name keeps the controller's includes.
#pragma once

#include "osprey/multibody/rotor_allocation.hpp"

namespace osprey::feedback_linearization {
using multibody::RotorAllocation;
}  // namespace osprey::feedback_linearization
