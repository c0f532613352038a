// FieldKinds of the message types the framework is built with (osprey/mcap/json_rows.hpp), from
// their field lists (OSPREY_FIELDS): the same visit that writes the CSV header, with the C++ types.
#include <array>
#include <map>
#include <type_traits>

#include "osprey/mcap/json_rows.hpp"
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

namespace osprey::mcap {
namespace {

template <class T>
concept EigenFixed = requires {
  std::remove_cvref_t<T>::SizeAtCompileTime;
}
&&(std::remove_cvref_t<T>::SizeAtCompileTime > 0);
template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

template <class E>
FieldKind::Kind kind_of() {
  if constexpr (std::is_same_v<E, bool>) return FieldKind::boolean;
  if constexpr (std::is_integral_v<E> || std::is_enum_v<E>) return FieldKind::integer;
  if constexpr (std::is_convertible_v<E, std::string_view>) return FieldKind::string;
  return FieldKind::number;
}

struct KindVisitor {
  FieldKinds& out;
  std::string prefix;
  template <class F>
  void operator()(std::string_view name, const F& f) {
    const std::string full = prefix.empty() ? std::string(name) : prefix + "." + std::string(name);
    using T = std::remove_cvref_t<F>;
    if constexpr (HasFields<T>) {
      KindVisitor inner{out, full};
      T::fields(f, inner);
    } else if constexpr (ContiguousNumbers<T>) {
      FieldKind k;
      k.array = true;
      k.kind = kind_of<std::remove_cvref_t<decltype(*f.data())>>();
      if constexpr (EigenFixed<T>) k.fixed_size = static_cast<std::size_t>(T::SizeAtCompileTime);
      if constexpr (IsStdArray<T>::value) k.fixed_size = std::tuple_size_v<T>;
      out.emplace_back(full, k);
    } else {
      FieldKind k;
      k.kind = kind_of<T>();
      out.emplace_back(full, k);
    }
  }
};

template <class T>
void add(std::map<std::string, FieldKinds, std::less<>>& to) {
  const T sample{};
  FieldKinds kinds;
  KindVisitor v{kinds, {}};
  T::fields(sample, v);
  to.emplace(std::string(T::kTypeName), std::move(kinds));
}

}  // namespace

const FieldKinds* field_kinds(std::string_view type_name) {
  static const auto table = [] {
    std::map<std::string, FieldKinds, std::less<>> t;
    add<msg::RotorCommand>(t);
    add<msg::RotorState>(t);
    add<msg::JointCommand>(t);
    add<msg::VehicleAttitudeSetpoint>(t);
    add<msg::VehicleStatus>(t);
    add<msg::VehicleCommand>(t);
    add<msg::VehicleBattery>(t);
    add<msg::Detection>(t);
    add<msg::FailsafeStatus>(t);
    add<msg::GripperCommand>(t);
    add<msg::GripperState>(t);
    add<msg::Imu>(t);
    add<msg::JointState>(t);
    add<msg::MissionStatus>(t);
    add<msg::MissionCommand>(t);
    add<msg::ManipulationGoal>(t);
    add<msg::PlannerStatus>(t);
    add<msg::Pose>(t);
    add<msg::MultibodyState>(t);
    add<msg::ReferenceTrajectory>(t);
    add<msg::Vector>(t);
    add<msg::Scalar>(t);
    return t;
  }();
  const auto it = table.find(type_name);
  return it == table.end() ? nullptr : &it->second;
}

}  // namespace osprey::mcap
