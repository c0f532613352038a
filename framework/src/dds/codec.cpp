// One codec per IDL type (interfaces/idl/osprey/*.idl). Writing borrows the C++ message's arrays
// into a stack C struct (no copy before Cyclone serializes); reading copies a loaned C sample into
// a new C++ message and rejects what a C++ consumer could not trust.
#include "osprey/framework/dds/codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "idl/osprey/actuators.h"
#include "idl/osprey/gripper.h"
#include "idl/osprey/heartbeat.h"
#include "idl/osprey/imu.h"
#include "idl/osprey/joint_state.h"
#include "idl/osprey/mission.h"
#include "idl/osprey/planning.h"
#include "idl/osprey/pose.h"
#include "idl/osprey/state.h"
#include "idl/osprey/vector.h"
#include "osprey/framework/dds/error.hpp"
#include "osprey/framework/dds/heartbeat.hpp"
#include "osprey/messages/actuators.hpp"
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
    throw DdsError(std::string("field '") + field + "' has " + std::to_string(n) + " elements, more than a DDS sequence holds", 0);
  dds_sequence_double s;
  s._maximum = static_cast<std::uint32_t>(n);
  s._length = static_cast<std::uint32_t>(n);
  s._buffer = const_cast<double*>(v.data());  // read only: Cyclone serializes from it
  s._release = false;
  return s;
}

const double* sequence_data(const dds_sequence_double& s, const char* type, const char* field) {
  if (s._length > 0 && !s._buffer)
    throw InputError(std::string(type) + "." + field + ": sequence of " + std::to_string(s._length) + " without data");
  return s._buffer;
}

void read_sequence(const dds_sequence_double& s, Eigen::VectorXd& out, const char* type, const char* field) {
  const double* data = sequence_data(s, type, field);
  out.resize(static_cast<Eigen::Index>(s._length));
  if (s._length > 0) std::memcpy(out.data(), data, s._length * sizeof(double));
}

void read_sequence(const dds_sequence_double& s, std::vector<double>& out, const char* type, const char* field) {
  const double* data = sequence_data(s, type, field);
  out.assign(data, data + s._length);
}

template <int N, class Eigen>
void write_array(const Eigen& v, double (&out)[N]) {
  for (int i = 0; i < N; ++i) out[i] = v[i];
}
template <int N, class Eigen>
void read_array(const double (&in)[N], Eigen& v) {
  for (int i = 0; i < N; ++i) v[i] = in[i];
}

int checked_choice(std::int32_t value, std::int32_t lo, std::int32_t hi, const char* type, const char* field) {
  if (value < lo || value > hi)
    throw InputError(std::string(type) + "." + field + " = " + std::to_string(value) + " is not in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return value;
}

// ---- Conversions, one pair per IDL struct. Field order as in the IDL. ----

void to_c(const msg::Pose& m, osprey_msg_Pose& c) {
  c.stamp = m.stamp;
  write_array(m.position, c.position);
  write_array(m.orientation, c.orientation);
}
void from_c(const osprey_msg_Pose& c, msg::Pose& m) {
  m.stamp = c.stamp;
  read_array(c.position, m.position);
  read_array(c.orientation, m.orientation);
}

void to_c(const msg::Imu& m, osprey_msg_Imu& c) {
  c.stamp = m.stamp;
  write_array(m.angular_velocity, c.angular_velocity);
  write_array(m.linear_acceleration, c.linear_acceleration);
}
void from_c(const osprey_msg_Imu& c, msg::Imu& m) {
  m.stamp = c.stamp;
  read_array(c.angular_velocity, m.angular_velocity);
  read_array(c.linear_acceleration, m.linear_acceleration);
}

void to_c(const msg::RotorCommand& m, osprey_msg_RotorCommand& c) {
  c.stamp = m.stamp;
  c.speeds_squared = borrow(m.speeds_squared, "speeds_squared");
}
void from_c(const osprey_msg_RotorCommand& c, msg::RotorCommand& m) {
  m.stamp = c.stamp;
  read_sequence(c.speeds_squared, m.speeds_squared, "RotorCommand", "speeds_squared");
}

void to_c(const msg::RotorState& m, osprey_msg_RotorState& c) {
  c.stamp = m.stamp;
  c.speeds = borrow(m.speeds, "speeds");
}
void from_c(const osprey_msg_RotorState& c, msg::RotorState& m) {
  m.stamp = c.stamp;
  read_sequence(c.speeds, m.speeds, "RotorState", "speeds");
}

void to_c(const msg::JointCommand& m, osprey_msg_JointCommand& c) {
  c.stamp = m.stamp;
  c.mode = static_cast<std::int32_t>(m.mode);
  c.position = borrow(m.position, "position");
  c.velocity = borrow(m.velocity, "velocity");
  c.torque = borrow(m.torque, "torque");
}
void from_c(const osprey_msg_JointCommand& c, msg::JointCommand& m) {
  m.stamp = c.stamp;
  m.mode = static_cast<msg::JointControlMode>(checked_choice(c.mode, 0, 1, "JointCommand", "mode"));
  read_sequence(c.position, m.position, "JointCommand", "position");
  read_sequence(c.velocity, m.velocity, "JointCommand", "velocity");
  read_sequence(c.torque, m.torque, "JointCommand", "torque");
}

void to_c(const msg::JointState& m, osprey_msg_JointState& c) {
  c.stamp = m.stamp;
  c.position = borrow(m.position, "position");
  c.velocity = borrow(m.velocity, "velocity");
  c.torque = borrow(m.torque, "torque");
}
void from_c(const osprey_msg_JointState& c, msg::JointState& m) {
  m.stamp = c.stamp;
  read_sequence(c.position, m.position, "JointState", "position");
  read_sequence(c.velocity, m.velocity, "JointState", "velocity");
  read_sequence(c.torque, m.torque, "JointState", "torque");
}

void to_c(const msg::GripperCommand& m, osprey_msg_GripperCommand& c) {
  c.stamp = m.stamp;
  c.close = m.close;
}
void from_c(const osprey_msg_GripperCommand& c, msg::GripperCommand& m) {
  m.stamp = c.stamp;
  m.close = c.close;
}

void to_c(const msg::GripperState& m, osprey_msg_GripperState& c) {
  c.stamp = m.stamp;
  c.closed = m.closed;
  c.held = m.held;
  c.opening = m.opening;
}
void from_c(const osprey_msg_GripperState& c, msg::GripperState& m) {
  m.stamp = c.stamp;
  m.closed = c.closed;
  m.held = c.held;
  m.opening = c.opening;
}

void to_c(const msg::MultibodyState& m, osprey_msg_MultibodyState& c) {
  c.stamp = m.stamp;
  c.x = borrow(m.x, "x");
  c.valid = m.valid;
}
void from_c(const osprey_msg_MultibodyState& c, msg::MultibodyState& m) {
  m.stamp = c.stamp;
  read_sequence(c.x, m.x, "MultibodyState", "x");
  m.valid = c.valid;
}

void to_c(const msg::ReferenceTrajectory& m, osprey_msg_ReferenceTrajectory& c) {
  c.stamp = m.stamp;
  c.start = m.start;
  c.dt = m.dt;
  c.nx = m.nx;
  c.nu = m.nu;
  c.sequence_number = m.sequence;
  c.states = borrow(m.states, "states");
  c.controls = borrow(m.controls, "controls");
}
void from_c(const osprey_msg_ReferenceTrajectory& c, msg::ReferenceTrajectory& m) {
  m.stamp = c.stamp;
  m.start = c.start;
  m.dt = c.dt;
  m.nx = c.nx;
  m.nu = c.nu;
  m.sequence = c.sequence_number;
  read_sequence(c.states, m.states, "ReferenceTrajectory", "states");
  read_sequence(c.controls, m.controls, "ReferenceTrajectory", "controls");
}

void to_c(const msg::ManipulationGoal& m, osprey_msg_ManipulationGoal& c) {
  c.stamp = m.stamp;
  c.sequence_number = m.sequence;
  c.kind = m.kind;
  write_array(m.target, c.target);
  c.duration_s = m.duration_s;
  c.holding = m.holding;
}
void from_c(const osprey_msg_ManipulationGoal& c, msg::ManipulationGoal& m) {
  m.stamp = c.stamp;
  m.sequence = c.sequence_number;
  m.kind = checked_choice(c.kind, msg::ManipulationGoal::kTip, msg::ManipulationGoal::kHold, "ManipulationGoal", "kind");
  read_array(c.target, m.target);
  m.duration_s = c.duration_s;
  m.holding = c.holding;
}

void to_c(const msg::PlannerStatus& m, osprey_msg_PlannerStatus& c) {
  c.stamp = m.stamp;
  c.goal_sequence = m.goal_sequence;
  c.state = m.state;
  c.time_to_go_s = m.time_to_go_s;
  c.solves = m.solves;
  c.iterations = m.iterations;
  c.solver_status = m.solver_status;
  c.cost = m.cost;
  write_array(m.planned_tip, c.planned_tip);
}
void from_c(const osprey_msg_PlannerStatus& c, msg::PlannerStatus& m) {
  m.stamp = c.stamp;
  m.goal_sequence = c.goal_sequence;
  m.state = checked_choice(c.state, msg::PlannerStatus::kIdle, msg::PlannerStatus::kFailed, "PlannerStatus", "state");
  m.time_to_go_s = c.time_to_go_s;
  m.solves = c.solves;
  m.iterations = c.iterations;
  m.solver_status = c.solver_status;
  m.cost = c.cost;
  read_array(c.planned_tip, m.planned_tip);
}

void to_c(const msg::MissionStatus& m, osprey_msg_MissionStatus& c) {
  c.stamp = m.stamp;
  c.phase = m.phase;
  c.phase_time_s = m.phase_time_s;
  c.tip_error_m = m.tip_error_m;
  c.tilt_deg = m.tilt_deg;
  write_array(m.tip, c.tip);
  write_array(m.object, c.object);
  c.holding = m.holding;
  c.aborted = m.aborted;
}
void from_c(const osprey_msg_MissionStatus& c, msg::MissionStatus& m) {
  m.stamp = c.stamp;
  m.phase = c.phase;
  m.phase_time_s = c.phase_time_s;
  m.tip_error_m = c.tip_error_m;
  m.tilt_deg = c.tilt_deg;
  read_array(c.tip, m.tip);
  read_array(c.object, m.object);
  m.holding = c.holding;
  m.aborted = c.aborted;
}

void to_c(const msg::Vector& m, osprey_msg_Vector& c) {
  c.stamp = m.stamp;
  c.data = borrow(m.data, "data");
}
void from_c(const osprey_msg_Vector& c, msg::Vector& m) {
  m.stamp = c.stamp;
  read_sequence(c.data, m.data, "Vector", "data");
}

void to_c(const msg::Scalar& m, osprey_msg_Scalar& c) {
  c.stamp = m.stamp;
  c.value = m.value;
}
void from_c(const osprey_msg_Scalar& c, msg::Scalar& m) {
  m.stamp = c.stamp;
  m.value = c.value;
}

void to_c(const Heartbeat& m, osprey_msg_Heartbeat& c) {
  c.stamp = m.stamp;
  c.process = const_cast<char*>(m.process.c_str());  // read only: Cyclone serializes from it
  c.count = m.count;
  c.mode = m.mode;
  c.epoch = m.epoch;
}
void from_c(const osprey_msg_Heartbeat& c, Heartbeat& m) {
  m.stamp = c.stamp;
  m.process = c.process ? c.process : "";
  m.count = c.count;
  m.mode = checked_choice(c.mode, Heartbeat::kNormal, Heartbeat::kHold, "Heartbeat", "mode");
  m.epoch = c.epoch;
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
  void with_sample(const void* message, const std::function<void(const void*)>& use) const override {
    C c{};
    to_c(*static_cast<const T*>(message), c);
    use(&c);
  }
  std::shared_ptr<const void> from_sample(const void* sample) const override {
    auto m = std::make_shared<T>();
    from_c(*static_cast<const C*>(sample), *m);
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
    add<msg::Vector, osprey_msg_Vector>(out, osprey_msg_Vector_desc);
    add<msg::Scalar, osprey_msg_Scalar>(out, osprey_msg_Scalar_desc);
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
