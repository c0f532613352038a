// One codec per IDL type (interfaces/idl/osprey/*.idl). Writing borrows the C++ message's arrays
// into a stack C struct (no copy before Cyclone serializes); reading copies a loaned C sample into
// a new C++ message and rejects what a C++ consumer could not trust.
#include "osprey/dds/codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "idl/osprey/actuators.h"
#include "idl/osprey/attitude_setpoint.h"
#include "idl/osprey/autopilot.h"
#include "idl/osprey/failsafe.h"
#include "idl/osprey/gripper.h"
#include "idl/osprey/heartbeat.h"
#include "idl/osprey/imu.h"
#include "idl/osprey/joint_state.h"
#include "idl/osprey/mission.h"
#include "idl/osprey/planning.h"
#include "idl/osprey/pose.h"
#include "idl/osprey/state.h"
#include "idl/osprey/vector.h"
#include "osprey/dds/error.hpp"
#include "osprey/dds/heartbeat.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/planning.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/value.hpp"

namespace osprey::dds {
namespace {

// ---- Field helpers. ----

template <class V>
dds_sequence_double borrow(const V& v, const char* field) {
  const auto n = static_cast<std::size_t>(v.size());
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw DdsError(
        std::string("field '") + field + "' has " + std::to_string(n) + " elements, more than a DDS sequence holds", 0);
  dds_sequence_double s;
  s._maximum = static_cast<std::uint32_t>(n);
  s._length = static_cast<std::uint32_t>(n);
  s._buffer = const_cast<double*>(v.data());  // read only: Cyclone serializes from it
  s._release = false;
  return s;
}

const double* sequence_data(const dds_sequence_double& s, std::string_view type, const char* field) {
  if (s._length > 0 && !s._buffer)
    throw InputError(std::string(type) + "." + field + ": sequence of " + std::to_string(s._length) + " without data");
  return s._buffer;
}

void read_sequence(const dds_sequence_double& s, Eigen::VectorXd& out, std::string_view type, const char* field) {
  const double* data = sequence_data(s, type, field);
  out.resize(static_cast<Eigen::Index>(s._length));
  if (s._length > 0) std::memcpy(out.data(), data, s._length * sizeof(double));
}

void read_sequence(const dds_sequence_double& s, std::vector<double>& out, std::string_view type, const char* field) {
  const double* data = sequence_data(s, type, field);
  out.assign(data, data + s._length);
}

int checked_choice(std::int32_t value, std::int32_t lo, std::int32_t hi, std::string_view type, const char* field) {
  if (value < lo || value > hi)
    throw InputError(std::string(type) + "." + field + " = " + std::to_string(value) + " is not in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return value;
}

// ---- One field map per IDL struct, walked in both directions. ----
//
// bind(b, m, c) names each field of the C++ message m next to its C field in c, in IDL order;
// ToC copies (or borrows) m's fields into c, FromC reads c's into m and checks them. ToC never
// writes m and FromC never writes c, so the codec may pass a const message or sample through the
// non-const references (the const_casts in Codec below).

/// C++ message -> C sample: scalars copied, arrays and strings borrowed (no copy).
struct ToC {
  template <class M, class C>
  void value(const M& m, C& c) const {
    c = static_cast<C>(m);
  }
  template <class V>
  void sequence(const V& m, dds_sequence_double& c, const char* field) const {
    c = borrow(m, field);
  }
  template <int N, class E>
  void array(const E& m, double (&c)[N]) const {
    for (int i = 0; i < N; ++i) c[i] = m[i];
  }
  template <class E>
  void choice(const E& m, std::int32_t& c, std::int32_t, std::int32_t, const char*) const {
    c = static_cast<std::int32_t>(m);
  }
  void string(const std::string& m, char*& c) const {
    c = const_cast<char*>(m.c_str());
  }  // read only: Cyclone serializes it
};

/// C sample (from the network) -> C++ message; throws InputError naming the field if it is invalid.
struct FromC {
  std::string_view type;  ///< "JointCommand", for the errors
  template <class M, class C>
  void value(M& m, const C& c) const {
    m = static_cast<M>(c);
  }
  template <class V>
  void sequence(V& m, const dds_sequence_double& c, const char* field) const {
    read_sequence(c, m, type, field);
  }
  template <int N, class E>
  void array(E& m, const double (&c)[N]) const {
    for (int i = 0; i < N; ++i) m[i] = c[i];
  }
  template <class E>
  void choice(E& m, const std::int32_t& c, std::int32_t lo, std::int32_t hi, const char* field) const {
    m = static_cast<E>(checked_choice(c, lo, hi, type, field));
  }
  void string(std::string& m, const char* c) const { m = c ? c : ""; }
};

template <class B>
void bind(const B& b, msg::Pose& m, osprey_msg_Pose& c) {
  b.value(m.stamp, c.stamp);
  b.array(m.position, c.position);
  b.array(m.orientation, c.orientation);
}

template <class B>
void bind(const B& b, msg::Imu& m, osprey_msg_Imu& c) {
  b.value(m.stamp, c.stamp);
  b.array(m.angular_velocity, c.angular_velocity);
  b.array(m.linear_acceleration, c.linear_acceleration);
}

template <class B>
void bind(const B& b, msg::RotorCommand& m, osprey_msg_RotorCommand& c) {
  b.value(m.stamp, c.stamp);
  b.sequence(m.speeds_squared, c.speeds_squared, "speeds_squared");
}

template <class B>
void bind(const B& b, msg::RotorState& m, osprey_msg_RotorState& c) {
  b.value(m.stamp, c.stamp);
  b.sequence(m.speeds, c.speeds, "speeds");
}

template <class B>
void bind(const B& b, msg::JointCommand& m, osprey_msg_JointCommand& c) {
  b.value(m.stamp, c.stamp);
  b.choice(m.mode, c.mode, 0, 1, "mode");
  b.sequence(m.position, c.position, "position");
  b.sequence(m.velocity, c.velocity, "velocity");
  b.sequence(m.torque, c.torque, "torque");
}

template <class B>
void bind(const B& b, msg::JointState& m, osprey_msg_JointState& c) {
  b.value(m.stamp, c.stamp);
  b.sequence(m.position, c.position, "position");
  b.sequence(m.velocity, c.velocity, "velocity");
  b.sequence(m.torque, c.torque, "torque");
}

template <class B>
void bind(const B& b, msg::GripperCommand& m, osprey_msg_GripperCommand& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.close, c.close);
}

template <class B>
void bind(const B& b, msg::GripperState& m, osprey_msg_GripperState& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.closed, c.closed);
  b.value(m.held, c.held);
  b.value(m.opening, c.opening);
}

template <class B>
void bind(const B& b, msg::MultibodyState& m, osprey_msg_MultibodyState& c) {
  b.value(m.stamp, c.stamp);
  b.sequence(m.x, c.x, "x");
  b.value(m.valid, c.valid);
}

template <class B>
void bind(const B& b, msg::ReferenceTrajectory& m, osprey_msg_ReferenceTrajectory& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.start, c.start);
  b.value(m.dt, c.dt);
  b.value(m.nx, c.nx);
  b.value(m.nu, c.nu);
  b.value(m.sequence, c.sequence_number);
  b.sequence(m.states, c.states, "states");
  b.sequence(m.controls, c.controls, "controls");
}

template <class B>
void bind(const B& b, msg::ManipulationGoal& m, osprey_msg_ManipulationGoal& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.sequence, c.sequence_number);
  b.choice(m.kind, c.kind, msg::ManipulationGoal::kTip, msg::ManipulationGoal::kHold, "kind");
  b.array(m.target, c.target);
  b.value(m.duration_s, c.duration_s);
  b.value(m.holding, c.holding);
}

template <class B>
void bind(const B& b, msg::PlannerStatus& m, osprey_msg_PlannerStatus& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.goal_sequence, c.goal_sequence);
  b.choice(m.state, c.state, msg::PlannerStatus::kIdle, msg::PlannerStatus::kFailed, "state");
  b.value(m.time_to_go_s, c.time_to_go_s);
  b.value(m.solves, c.solves);
  b.value(m.iterations, c.iterations);
  b.value(m.solver_status, c.solver_status);
  b.value(m.cost, c.cost);
  b.array(m.planned_tip, c.planned_tip);
}

template <class B>
void bind(const B& b, msg::MissionStatus& m, osprey_msg_MissionStatus& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.phase, c.phase);
  b.value(m.phase_time_s, c.phase_time_s);
  b.value(m.tip_error_m, c.tip_error_m);
  b.value(m.tilt_deg, c.tilt_deg);
  b.array(m.tip, c.tip);
  b.array(m.object, c.object);
  b.value(m.holding, c.holding);
  b.value(m.aborted, c.aborted);
}

template <class B>
void bind(const B& b, msg::MissionCommand& m, osprey_msg_MissionCommand& c) {
  b.value(m.stamp, c.stamp);
  b.choice(m.command, c.command, msg::MissionCommand::kResume, msg::MissionCommand::kFinished, "command");
}

template <class B>
void bind(const B& b, msg::FailsafeStatus& m, osprey_msg_FailsafeStatus& c) {
  b.value(m.stamp, c.stamp);
  b.choice(m.mode, c.mode, msg::FailsafeStatus::kStartup, msg::FailsafeStatus::kLand, "mode");
  b.value(m.heartbeat_age_s, c.heartbeat_age_s);
  b.value(m.reference_age_s, c.reference_age_s);
}

template <class B>
void bind(const B& b, msg::VehicleAttitudeSetpoint& m, osprey_msg_VehicleAttitudeSetpoint& c) {
  b.value(m.stamp, c.stamp);
  b.array(m.orientation, c.orientation);
  b.array(m.body_rates, c.body_rates);
  b.value(m.thrust, c.thrust);
  b.value(m.thrust_n, c.thrust_n);
}

template <class B>
void bind(const B& b, msg::VehicleStatus& m, osprey_msg_VehicleStatus& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.connected, c.connected);
  b.value(m.armed, c.armed);
  b.value(m.offboard, c.offboard);
  b.value(m.custom_mode, c.custom_mode);
  b.value(m.system_status, c.system_status);
  b.value(m.landed_state, c.landed_state);
  b.choice(m.engage_state, c.engage_state, msg::VehicleStatus::kIdle, msg::VehicleStatus::kDisengaged, "engage_state");
  b.value(m.last_command, c.last_command);
  b.value(m.last_result, c.last_result);
  b.value(m.commands_refused, c.commands_refused);
  b.value(m.link_losses, c.link_losses);
  b.value(m.clock_synced, c.clock_synced);
  b.value(m.clock_offset_s, c.clock_offset_s);
  b.value(m.heartbeat_age_s, c.heartbeat_age_s);
}

template <class B>
void bind(const B& b, msg::VehicleCommand& m, osprey_msg_VehicleCommand& c) {
  b.value(m.stamp, c.stamp);
  b.choice(m.command, c.command, msg::VehicleCommand::kEngage, msg::VehicleCommand::kLand, "command");
}

template <class B>
void bind(const B& b, msg::VehicleBattery& m, osprey_msg_VehicleBattery& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.voltage_v, c.voltage_v);
  b.value(m.current_a, c.current_a);
  b.value(m.remaining, c.remaining);
  b.value(m.consumed_mah, c.consumed_mah);
}

template <class B>
void bind(const B& b, msg::Vector& m, osprey_msg_Vector& c) {
  b.value(m.stamp, c.stamp);
  b.sequence(m.data, c.data, "data");
}

template <class B>
void bind(const B& b, msg::Scalar& m, osprey_msg_Scalar& c) {
  b.value(m.stamp, c.stamp);
  b.value(m.value, c.value);
}

template <class B>
void bind(const B& b, Heartbeat& m, osprey_msg_Heartbeat& c) {
  b.value(m.stamp, c.stamp);
  b.string(m.process, c.process);
  b.value(m.count, c.count);
  b.choice(m.mode, c.mode, Heartbeat::kNormal, Heartbeat::kHold, "mode");
  b.value(m.epoch, c.epoch);
}

// ---- JSON through the messages' field lists. ----

void append_json_number(std::string& out, double x) {
  if (std::isfinite(x)) {
    append_number(out, x);
  } else {
    out += "null";
  }
}

void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      static const char* hex = "0123456789abcdef";
      out += "\\u00";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += ch;
    }
  }
  out += '"';
}

struct JsonVisitor {
  std::string& out;
  bool first = true;
  template <class F>
  void operator()(std::string_view name, const F& f) {
    if (!first) out += ',';
    first = false;
    append_json_string(out, name);
    out += ':';
    if constexpr (HasFields<F>) {
      out += '{';
      JsonVisitor inner{out};
      F::fields(f, inner);
      out += '}';
    } else if constexpr (ContiguousNumbers<F>) {
      out += '[';
      const auto* p = f.data();
      for (std::size_t i = 0; i < static_cast<std::size_t>(f.size()); ++i) {
        if (i) out += ',';
        append_json_number(out, static_cast<double>(p[i]));
      }
      out += ']';
    } else if constexpr (std::is_same_v<F, bool>) {
      out += f ? "true" : "false";
    } else if constexpr (std::is_integral_v<F> || std::is_enum_v<F>) {
      append_number(out, static_cast<std::int64_t>(f));
    } else if constexpr (std::is_floating_point_v<F>) {
      append_json_number(out, static_cast<double>(f));
    } else if constexpr (std::is_convertible_v<F, std::string_view>) {
      append_json_string(out, f);
    } else {
      static_assert(sizeof(F) == 0, "field type not supported in JSON");
    }
  }
};

template <class T, class C>
class Codec final : public MessageCodec {
 public:
  explicit Codec(const dds_topic_descriptor_t& descriptor) : descriptor_(descriptor) {}
  std::string_view type_name() const override { return T::kTypeName; }
  const dds_topic_descriptor_t& descriptor() const override { return descriptor_; }
  /// "osprey.msg.JointCommand" -> "JointCommand".
  static constexpr std::string_view short_name() { return T::kTypeName.substr(T::kTypeName.rfind('.') + 1); }
  void with_sample(const void* message, const std::function<void(const void*)>& use) const override {
    C c{};
    bind(ToC{}, const_cast<T&>(*static_cast<const T*>(message)), c);  // ToC only reads the message
    use(&c);
  }
  std::shared_ptr<const void> from_sample(const void* sample) const override {
    auto m = std::make_shared<T>();
    bind(FromC{short_name()}, *m, const_cast<C&>(*static_cast<const C*>(sample)));  // FromC only reads the sample
    return m;
  }
  std::string to_json(const void* message) const override {
    const T& m = *static_cast<const T*>(message);
    std::string out = "{\"stamp\":";
    append_number(out, static_cast<std::int64_t>(m.stamp));
    JsonVisitor v{out, false};
    T::fields(m, v);
    out += '}';
    return out;
  }

 private:
  const dds_topic_descriptor_t& descriptor_;
};

using Registry = std::map<std::string, std::unique_ptr<MessageCodec>, std::less<>>;

template <class T, class C>
void add(Registry& r, const dds_topic_descriptor_t& descriptor) {
  r.emplace(std::string(T::kTypeName), std::make_unique<Codec<T, C>>(descriptor));
}

const Registry& registry() {
  static const Registry r = [] {
    Registry out;
    add<msg::Pose, osprey_msg_Pose>(out, osprey_msg_Pose_desc);
    add<msg::Imu, osprey_msg_Imu>(out, osprey_msg_Imu_desc);
    add<msg::RotorCommand, osprey_msg_RotorCommand>(out, osprey_msg_RotorCommand_desc);
    add<msg::RotorState, osprey_msg_RotorState>(out, osprey_msg_RotorState_desc);
    add<msg::JointCommand, osprey_msg_JointCommand>(out, osprey_msg_JointCommand_desc);
    add<msg::JointState, osprey_msg_JointState>(out, osprey_msg_JointState_desc);
    add<msg::GripperCommand, osprey_msg_GripperCommand>(out, osprey_msg_GripperCommand_desc);
    add<msg::GripperState, osprey_msg_GripperState>(out, osprey_msg_GripperState_desc);
    add<msg::MultibodyState, osprey_msg_MultibodyState>(out, osprey_msg_MultibodyState_desc);
    add<msg::ReferenceTrajectory, osprey_msg_ReferenceTrajectory>(out, osprey_msg_ReferenceTrajectory_desc);
    add<msg::ManipulationGoal, osprey_msg_ManipulationGoal>(out, osprey_msg_ManipulationGoal_desc);
    add<msg::PlannerStatus, osprey_msg_PlannerStatus>(out, osprey_msg_PlannerStatus_desc);
    add<msg::MissionStatus, osprey_msg_MissionStatus>(out, osprey_msg_MissionStatus_desc);
    add<msg::MissionCommand, osprey_msg_MissionCommand>(out, osprey_msg_MissionCommand_desc);
    add<msg::FailsafeStatus, osprey_msg_FailsafeStatus>(out, osprey_msg_FailsafeStatus_desc);
    add<msg::Vector, osprey_msg_Vector>(out, osprey_msg_Vector_desc);
    add<msg::VehicleAttitudeSetpoint, osprey_msg_VehicleAttitudeSetpoint>(out, osprey_msg_VehicleAttitudeSetpoint_desc);
    add<msg::Scalar, osprey_msg_Scalar>(out, osprey_msg_Scalar_desc);
    add<msg::VehicleStatus, osprey_msg_VehicleStatus>(out, osprey_msg_VehicleStatus_desc);
    add<msg::VehicleCommand, osprey_msg_VehicleCommand>(out, osprey_msg_VehicleCommand_desc);
    add<msg::VehicleBattery, osprey_msg_VehicleBattery>(out, osprey_msg_VehicleBattery_desc);
    add<Heartbeat, osprey_msg_Heartbeat>(out, osprey_msg_Heartbeat_desc);
    return out;
  }();
  return r;
}

}  // namespace

const MessageCodec* find_codec(std::string_view type_name) {
  const auto& r = registry();
  auto it = r.find(type_name);
  return it == r.end() ? nullptr : it->second.get();
}

std::vector<std::string> codec_type_names() {
  std::vector<std::string> names;
  for (const auto& [name, codec] : registry()) names.push_back(name);
  return names;
}

std::string dds_type_name(std::string_view type_name) {
  std::string out;
  for (char c : type_name) {
    if (c == '.') {
      out += "::";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace osprey::dds
