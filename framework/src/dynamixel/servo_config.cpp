// The `servos` parameter (osprey/dynamixel/servo_config.hpp).
#include "osprey/dynamixel/servo_config.hpp"

#include <algorithm>
#include <cmath>

#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/format.hpp"
#include "osprey/multibody/model_error.hpp"

namespace osprey::dynamixel {

namespace {

const char* const kFields[] = {"id",     "model", "joint",  "zero_offset", "direction",
                               "limits", "open",  "closed", "grip_current"};

std::string joint_names(const multibody::Model& model) {
  std::string out;
  const auto& bodies = model.description().bodies;
  for (std::size_t i = 1; i < bodies.size(); ++i) out += (out.empty() ? "" : ", ") + bodies[i].joint_name;
  return out.empty() ? "none" : out;
}

double number(const Value& v, const std::string& field) {
  if (!v.is_number() || !std::isfinite(v.as_double()))
    throw InputError(v.where(), field + ": expected a number, got " +
                                    (v.is_string() ? "'" + v.as_string() + "'" : "something else"));
  return v.as_double();
}

}  // namespace

std::vector<ServoConfig> parse_servo_config(const Value& servos, const multibody::Model& model,
                                            const std::string& model_file) {
  if (!servos.is_map() || servos.as_map().empty())
    throw InputError(servos.where(),
                     "servos: expected a map of servos, name -> {id, model, joint, ...}, with a servo for every joint "
                     "of the model (" +
                         joint_names(model) + ")");
  std::vector<ServoConfig> out;
  bool have_gripper = false;
  for (const auto& entry : servos.as_map()) {
    const std::string& name = entry.first;
    const Value& v = entry.second;  // not a structured binding: clang 14 does not capture those
    const std::string at = "servos." + name;
    if (!v.is_map()) throw InputError(v.where(), at + ": expected a map {id, model, joint, ...}");
    for (const auto& [key, field] : v.as_map())
      if (std::find(std::begin(kFields), std::end(kFields), key) == std::end(kFields))
        throw InputError(field.key_where(), at + ": unknown field '" + key +
                                                "' (the fields are id, model, joint, zero_offset, direction, limits, "
                                                "open, closed, grip_current)");
    const auto need = [&](const char* key) -> const Value& {
      const Value* f = v.find(key);
      if (!f) throw InputError(v.where(), at + ": '" + key + "' is missing");
      return *f;
    };
    ServoConfig s;
    s.name = name;
    const Value& id = need("id");
    if (!id.is_int() || id.as_int() < 0 || id.as_int() > kMaxServoId)
      throw InputError(id.where(), at + ".id: expected an integer from 0 to 252 (the bus id set in the servo)");
    s.id = static_cast<std::uint8_t>(id.as_int());
    for (const ServoConfig& other : out)
      if (other.id == s.id)
        throw InputError(id.where(), at + ".id: id " + std::to_string(s.id) + " is servo '" + other.name +
                                         "' too: every servo on a bus needs its own id");
    const Value& m = need("model");
    const auto number_of = m.is_string() ? xm430::model_number(m.as_string()) : std::nullopt;
    if (!number_of) throw InputError(m.where(), at + ".model: expected xm430-w350 or xm430-w210");
    s.model = m.as_string();
    s.model_number = *number_of;
    const Value& joint = need("joint");
    if (!joint.is_string())
      throw InputError(joint.where(), at + ".joint: expected a joint name of the URDF or 'gripper'");
    s.joint = joint.as_string();
    if (const Value* f = v.find("zero_offset")) s.zero_offset = number(*f, at + ".zero_offset");
    if (const Value* f = v.find("direction")) {
      if (!f->is_int() || (f->as_int() != 1 && f->as_int() != -1))
        throw InputError(f->where(), at + ".direction: expected 1 or -1");
      s.direction = static_cast<int>(f->as_int());
    }
    if (s.joint == "gripper") {
      if (have_gripper) throw InputError(joint.where(), at + ".joint: a second gripper servo (one is allowed)");
      have_gripper = true;
      s.open = number(need("open"), at + ".open");
      s.closed = number(need("closed"), at + ".closed");
      if (s.open == s.closed) throw InputError(need("closed").where(), at + ": open and closed are the same angle");
      s.grip_current = number(need("grip_current"), at + ".grip_current");
      const double max_current = xm430::amperes_from_units(xm430::kMaxCurrentUnits);
      if (s.grip_current <= 0 || s.grip_current > max_current)
        throw InputError(need("grip_current").where(), at + ".grip_current: expected a current in (0, " +
                                                           format_significant(max_current, 3) +
                                                           "] A (the XM430's Current Limit)");
      s.lower = std::min(s.open, s.closed);
      s.upper = std::max(s.open, s.closed);
      if (v.find("limits"))
        throw InputError(v.find("limits")->where(), at + ".limits: the gripper's are open and closed");
    } else {
      try {
        s.joint_index = model.joint_index(s.joint);
      } catch (const multibody::ModelError&) {
        throw InputError(joint.where(), at + ".joint: the model (" + model_file + ") has no joint '" + s.joint +
                                            "'; its joints are " + joint_names(model) + ", or 'gripper'");
      }
      for (const ServoConfig& other : out)
        if (other.joint_index == s.joint_index)
          throw InputError(joint.where(),
                           at + ".joint: joint '" + s.joint + "' has servo '" + other.name + "' already");
      const auto j = static_cast<Eigen::Index>(s.joint_index);
      const double lo = model.joint_lower_limit()[j], hi = model.joint_upper_limit()[j];
      s.lower = lo;
      s.upper = hi;
      if (const Value* f = v.find("limits")) {
        if (!f->is_list() || f->as_list().size() != 2)
          throw InputError(f->where(), at + ".limits: expected [lower, upper] in rad");
        s.lower = number(f->as_list()[0], at + ".limits");
        s.upper = number(f->as_list()[1], at + ".limits");
        if (!(s.lower < s.upper)) throw InputError(f->where(), at + ".limits: lower must be below upper");
        if (s.lower < lo - 1e-9 || s.upper > hi + 1e-9)
          throw InputError(f->where(),
                           at + ".limits: [" + format_significant(s.lower) + ", " + format_significant(s.upper) +
                               "] rad is outside the URDF's limits of joint '" + s.joint + "', [" +
                               format_significant(lo) + ", " + format_significant(hi) + "] rad (" + model_file + ")");
      }
      if (!std::isfinite(s.lower) || !std::isfinite(s.upper))
        throw InputError(joint.where(), at + ": joint '" + s.joint +
                                            "' has no finite limits in the URDF; give limits: [lower, upper]");
      // The servo turns once: its range in position mode is -pi..pi around tick 2048.
      const double a = s.servo_angle(s.lower), b = s.servo_angle(s.upper);
      if (std::min(a, b) < xm430::radians_from_ticks(0) || std::max(a, b) > xm430::radians_from_ticks(xm430::kMaxTick))
        throw InputError(joint.where(), at + ": joint limits [" + format_significant(s.lower) + ", " +
                                            format_significant(s.upper) + "] rad are servo angles [" +
                                            format_significant(std::min(a, b)) + ", " +
                                            format_significant(std::max(a, b)) + "] rad with zero_offset " +
                                            format_significant(s.zero_offset) +
                                            ": beyond the servo's -pi..pi; set zero_offset to the middle of the range");
    }
    out.push_back(std::move(s));
  }
  for (int j = 0; j < model.num_joints(); ++j)
    if (std::none_of(out.begin(), out.end(), [&](const ServoConfig& s) { return s.joint_index == j; }))
      throw InputError(servos.where(), "servos: joint '" +
                                           model.description().bodies[static_cast<std::size_t>(j) + 1].joint_name +
                                           "' of the model (" + model_file + ") has no servo");
  std::sort(out.begin(), out.end(), [](const ServoConfig& a, const ServoConfig& b) { return a.id < b.id; });
  return out;
}

}  // namespace osprey::dynamixel
