#include "fault_messages.hpp"

#include <limits>
#include <string>
#include <type_traits>

#include "osprey/check.hpp"
#include "osprey/message.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/detection.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"

namespace osprey::fault {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Sets every floating-point field (and every number of a floating-point array) to NaN; counts them.
struct PoisonVisitor {
  int poisoned = 0;
  template <class F>
  void operator()(std::string_view, F& f) {
    if constexpr (HasFields<F>) {
      F::fields(f, *this);
    } else if constexpr (ContiguousNumbers<F>) {
      using Element = std::remove_cvref_t<decltype(*f.data())>;
      if constexpr (std::is_floating_point_v<Element>) {
        Element* p = f.data();
        for (std::size_t i = 0; i < static_cast<std::size_t>(f.size()); ++i) p[i] = static_cast<Element>(kNaN);
        ++poisoned;
      }
    } else if constexpr (std::is_floating_point_v<F>) {
      f = static_cast<F>(kNaN);
      ++poisoned;
    }
  }
};

template <class T>
std::shared_ptr<const void> poison(const void* message) {
  auto copy = std::make_shared<T>(*static_cast<const T*>(message));
  PoisonVisitor v;
  T::fields(*copy, v);
  return copy;
}

template <class T>
bool has_float_field() {
  T sample{};
  PoisonVisitor v;
  T::fields(sample, v);
  return v.poisoned > 0;
}

using Poison = std::shared_ptr<const void> (*)(const void*);

template <class... T>
Poison find_poison(std::string_view type_name) {
  Poison found = nullptr;
  ((found = (!found && T::kTypeName == type_name && has_float_field<T>()) ? &poison<T> : found), ...);
  return found;
}

Poison poison_of(std::string_view type_name) {
  return find_poison<msg::RotorCommand, msg::RotorState, msg::JointCommand, msg::Detection, msg::FailsafeStatus,
                     msg::GripperCommand, msg::GripperState, msg::Imu, msg::JointState, msg::MissionStatus,
                     msg::MissionCommand, msg::ManipulationGoal, msg::PlannerStatus, msg::Pose, msg::MultibodyState,
                     msg::ReferenceTrajectory, msg::Vector, msg::Scalar, msg::VehicleAttitudeSetpoint,
                     msg::VehicleStatus, msg::VehicleBattery>(type_name);
}

}  // namespace

bool can_poison(std::string_view type_name) { return poison_of(type_name) != nullptr; }

std::shared_ptr<const void> poisoned_copy(std::string_view type_name, const void* message) {
  const Poison p = poison_of(type_name);
  OSPREY_DEMAND(p != nullptr, "nan_output on a type the validation refused: " + std::string(type_name));
  return p(message);
}

}  // namespace osprey::fault
