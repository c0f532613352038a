// URDF (urdfdom) and model YAML (the YAML document layer) loading; see loader.hpp for the format.
#include "osprey/multibody/loader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Geometry>

#include "osprey/core/limits.hpp"
#include "osprey/core/text.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/multibody/model_error.hpp"
#include "urdf_text.hpp"
#include "validation.hpp"

namespace osprey::multibody {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using geometry::Pose;

std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const std::string& c : candidates)
    if (const std::size_t d = text::edit_distance(c, name); d < best_distance) {
      best_distance = d;
      best = c;
    }
  return best;
}

namespace {

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string near = nearest_name(name, candidates);
  return near.empty() ? std::string() : "; did you mean '" + near + "'?";
}

// ---- URDF --------------------------------------------------------------------------------------

Pose to_pose(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  Pose g;
  g.R = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  g.p = Vector3d(p.position.x, p.position.y, p.position.z);
  return g;
}

/// Adds `add` (expressed in the same frame) to `sum`: masses add, COMs average, inertias about
/// the new COM by the parallel-axis theorem.
void combine(InertiaDescription& sum, const InertiaDescription& add) {
  const double m = sum.mass + add.mass;
  if (m == 0.0) return;
  const Vector3d c = (sum.mass * sum.com + add.mass * add.com) / m;
  auto shifted = [&c](const InertiaDescription& in) {
    const Vector3d d = in.com - c;
    return Matrix3d(in.rotational + in.mass * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose()));
  };
  sum.rotational = shifted(sum) + shifted(add);
  sum.mass = m;
  sum.com = c;
}

bool finite(const urdf::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

struct UrdfReader {
  std::string file;
  std::string text;
  urdf::ModelInterfaceSharedPtr urdf;
  RobotDescription out;

  [[noreturn]] void fail(const std::string& message) const { throw ModelError(file + ": " + message); }
  /// "file:LINE: TAG 'NAME': message", LINE that of the element.
  [[noreturn]] void fail_at(const std::string& tag, const std::string& name, const std::string& message) const {
    const int line = detail::line_of(text, tag, name);
    throw ModelError(file + (line > 0 ? ":" + std::to_string(line) : "") + ": " + tag + " '" + name + "': " + message);
  }

  /// Every number of a joint finite: its origin, axis and limits.
  void check_joint_numbers(const urdf::Joint& joint) const {
    const urdf::Pose& o = joint.parent_to_joint_origin_transform;
    double roll = 0, pitch = 0, yaw = 0;
    o.rotation.getRPY(roll, pitch, yaw);
    if (!finite(o.position) || !std::isfinite(roll) || !std::isfinite(pitch) || !std::isfinite(yaw))
      fail_at("joint", joint.name, "<origin xyz rpy> must be finite numbers");
    if (!finite(joint.axis)) fail_at("joint", joint.name, "<axis xyz> must be finite numbers");
    if (const auto& l = joint.limits) {
      const bool positions =
          joint.type == urdf::Joint::CONTINUOUS || (std::isfinite(l->lower) && std::isfinite(l->upper));
      if (!positions || !std::isfinite(l->effort) || !std::isfinite(l->velocity))
        fail_at("joint", joint.name, "<limit lower upper effort velocity> must be finite numbers");
    }
  }

  /// Link inertia in the link frame, validated.
  InertiaDescription link_inertia(const urdf::Link& link) const {
    InertiaDescription in;
    if (!link.inertial) return in;
    const urdf::Inertial& u = *link.inertial;
    const Pose origin = to_pose(u.origin);
    Matrix3d J;
    J << u.ixx, u.ixy, u.ixz, u.ixy, u.iyy, u.iyz, u.ixz, u.iyz, u.izz;
    in.mass = u.mass;
    in.com = origin.p;
    in.rotational = origin.R * J * origin.R.transpose();
    if (!finite(u.origin.position)) fail_at("link", link.name, "<inertial><origin xyz> must be finite numbers");
    if (const std::string p = detail::inertia_problem(in); !p.empty()) fail_at("link", link.name, p);
    return in;
  }

  /// The body that the movable joint `joint` adds for its child link, attached to body `parent`
  /// at `origin` (the joint frame in the parent's link frame).
  BodyDescription joint_body(const urdf::Joint& joint, const urdf::Link& child, int parent, const Pose& origin) const {
    BodyDescription b;
    b.name = child.name;
    b.parent = parent;
    b.joint_name = joint.name;
    b.joint_type = joint.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
    b.joint_origin = origin;
    b.joint_axis = Vector3d(joint.axis.x, joint.axis.y, joint.axis.z);
    if (b.joint_axis.norm() < 1e-9) fail_at("joint", joint.name, "has a zero axis");
    b.joint_axis.normalize();
    if (joint.limits) {
      if (joint.type != urdf::Joint::CONTINUOUS) {
        b.position_lower = joint.limits->lower;
        b.position_upper = joint.limits->upper;
        if (!(b.position_lower <= b.position_upper)) {
          fail_at("joint", joint.name, "<limit lower> must not exceed <limit upper>");
        }
      }
      if (joint.limits->velocity > 0.0) b.velocity_limit = joint.limits->velocity;
      b.effort_limit = joint.limits->effort;
    }
    return b;
  }

  /// Depth-first walk; `placement` is the link frame in the link frame of body `body`, `depth` the
  /// number of joints between the root and `link` (bounded, so the recursion is).
  void visit(const urdf::Link& link, int body, const Pose& placement, int depth) {
    if (depth > limits::kMaxUrdfDepth)
      fail_at("link", link.name,
              "lies more than " + std::to_string(limits::kMaxUrdfDepth) +
                  " joints below the root link (the limit of a chain's length)");
    out.frames.push_back({link.name, body, placement});
    InertiaDescription in = link_inertia(link);
    in.com = placement * in.com;
    in.rotational = placement.R * in.rotational * placement.R.transpose();
    combine(out.bodies[static_cast<std::size_t>(body)].inertia, in);
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      const urdf::LinkConstSharedPtr child = urdf->getLink(joint->child_link_name);
      if (!child) fail("joint '" + joint->name + "' names a missing child link '" + joint->child_link_name + "'");
      check_joint_numbers(*joint);
      const Pose origin = placement * to_pose(joint->parent_to_joint_origin_transform);
      switch (joint->type) {
        case urdf::Joint::FIXED: visit(*child, body, origin, depth + 1); break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC:
          out.bodies.push_back(joint_body(*joint, *child, body, origin));
          visit(*child, static_cast<int>(out.bodies.size()) - 1, Pose::Identity(), depth + 1);
          break;
        default: {
          const char* type = joint->type == urdf::Joint::FLOATING ? "floating"
                             : joint->type == urdf::Joint::PLANAR ? "planar"
                                                                  : "unknown";
          fail("joint '" + joint->name + "' (child link '" + child->name + "') has unsupported type '" + type +
               "'; expected revolute, continuous, prismatic or fixed (only the base floats)");
        }
      }
    }
  }
};

// ---- YAML ----------------------------------------------------------------------------------------

const yaml::Format kModelFormat{"model", "with keys urdf, base_link, tip_link, rotors"};

/// The model file through the YAML document layer (yaml_document.hpp: regular files of bounded
/// size, duplicate keys and alias bombs refused); its InputErrors become ModelErrors.
struct YamlReader {
  std::string file;

  [[noreturn]] void fail(const Value& at, const std::string& message) const {
    const SourceLocation& where = at.where().known() ? at.where() : at.key_where();
    throw ModelError((where.known() ? where.str() : file) + ": " + message);
  }

  void check_keys(const Value& map, const std::vector<std::string>& allowed, const std::string& what) const {
    for (const auto& [key, v] : map.as_map())
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        throw ModelError(v.key_where().str() + ": unknown key '" + key + "' in " + what + did_you_mean(key, allowed));
  }

  const Value& require_key(const Value& map, const std::string& key, const std::string& what) const {
    const Value* node = yaml::find_given(map, key);
    if (!node) fail(map, what + " needs the key '" + key + "'");
    return *node;
  }

  std::string string_value(const Value& node, const std::string& key) const {
    if (!node.is_string()) fail(node, "'" + key + "' must be a string, got " + to_display_string(node));
    return node.as_string();
  }

  double number(const Value& node, const std::string& key) const {
    if (!node.is_number() || !std::isfinite(node.as_double()))
      fail(node, "'" + key + "' must be a finite number, got " + to_display_string(node));
    return node.as_double();
  }

  Vector3d vector3(const Value& node, const std::string& key) const {
    if (!node.is_list() || node.as_list().size() != 3) fail(node, "'" + key + "' must be a list of 3 numbers");
    const auto& v = node.as_list();
    return Vector3d(number(v[0], key), number(v[1], key), number(v[2], key));
  }
};

/// One rotor: each key from the rotor entry or else from rotor_defaults.
RotorDescription read_rotor(const YamlReader& y, const Value& r, const Value* defaults, std::size_t i) {
  const std::vector<std::string> rotor_keys = {
      "name", "position", "axis", "spin", "thrust_constant", "moment_constant", "min_speed", "max_speed"};
  if (!r.is_map()) y.fail(r, "each rotor must be a map");
  y.check_keys(r, rotor_keys, "a rotor");
  const std::string which = "rotor " + std::to_string(i + 1);
  const auto find = [&](const std::string& key) -> const Value* {
    if (const Value* v = yaml::find_given(r, key)) return v;
    return defaults ? yaml::find_given(*defaults, key) : nullptr;
  };
  const auto get = [&](const std::string& key) -> const Value& {
    if (const Value* v = find(key)) return *v;
    y.fail(r, which + " needs the key '" + key + "' (or rotor_defaults." + key + ")");
  };
  RotorDescription rotor;
  rotor.name = yaml::find_given(r, "name") ? y.string_value(*r.find("name"), "name") : "rotor_" + std::to_string(i + 1);
  if (!yaml::find_given(r, "position")) y.fail(r, which + " needs the key 'position'");
  rotor.position = y.vector3(*r.find("position"), "position");
  rotor.axis = find("axis") ? y.vector3(get("axis"), "axis") : Vector3d::UnitZ();
  if (rotor.axis.norm() < 1e-9) y.fail(get("axis"), "rotor axis must be non-zero");
  rotor.axis.normalize();
  const Value& spin = get("spin");
  const double s = y.number(spin, "spin");
  if (s != 1.0 && s != -1.0) y.fail(spin, "'spin' must be +1 or -1");
  rotor.spin = static_cast<int>(s);
  const Value& kt = get("thrust_constant");
  rotor.thrust_constant = y.number(kt, "thrust_constant");
  if (!(rotor.thrust_constant > 0.0)) y.fail(kt, "'thrust_constant' must be > 0, got " + to_display_string(kt));
  const Value& km = get("moment_constant");
  rotor.moment_constant = y.number(km, "moment_constant");
  if (!(rotor.moment_constant >= 0.0)) y.fail(km, "'moment_constant' must be >= 0, got " + to_display_string(km));
  rotor.min_speed = y.number(get("min_speed"), "min_speed");
  const Value& max_speed = get("max_speed");
  rotor.max_speed = y.number(max_speed, "max_speed");
  if (!(rotor.min_speed >= 0.0 && rotor.min_speed < rotor.max_speed))
    y.fail(max_speed, "rotor speeds must satisfy 0 <= min_speed < max_speed");
  return rotor;
}

/// The model file's rotors.
void read_rotors(const YamlReader& y, const Value& root, RobotDescription& d) {
  const Value* defaults = yaml::find_given(root, "rotor_defaults");
  if (defaults) {
    if (!defaults->is_map()) y.fail(*defaults, "'rotor_defaults' must be a map");
    y.check_keys(*defaults, {"axis", "spin", "thrust_constant", "moment_constant", "min_speed", "max_speed"},
                 "rotor_defaults");
  }
  const Value& rotors = y.require_key(root, "rotors", "the model file");
  if (!rotors.is_list() || rotors.as_list().empty()) y.fail(rotors, "'rotors' must be a non-empty list");
  for (std::size_t i = 0; i < rotors.as_list().size(); ++i)
    d.rotors.push_back(read_rotor(y, rotors.as_list()[i], defaults, i));
}

/// Joint torque limits: the model file's joint_torque_limits first, else the URDF effort limit.
void read_joint_torque_limits(const YamlReader& y, const Value& root, RobotDescription& d) {
  std::vector<std::string> joint_names;
  for (std::size_t i = 1; i < d.bodies.size(); ++i) joint_names.push_back(d.bodies[i].joint_name);
  std::set<std::string> from_yaml;
  if (const Value* limits = yaml::find_given(root, "joint_torque_limits")) {
    if (!limits->is_map()) y.fail(*limits, "'joint_torque_limits' must be a map from joint name to limit");
    for (const auto& [joint, value] : limits->as_map()) {
      const auto found = std::find(joint_names.begin(), joint_names.end(), joint);
      if (found == joint_names.end())
        throw ModelError(value.key_where().str() + ": '" + joint + "' is not an actuated joint of the URDF" +
                         did_you_mean(joint, joint_names));
      const double limit = y.number(value, joint);
      if (!(limit > 0.0)) y.fail(value, "torque limit of '" + joint + "' must be > 0");
      d.bodies[static_cast<std::size_t>(found - joint_names.begin()) + 1].effort_limit = limit;
      from_yaml.insert(joint);
    }
  }
  for (std::size_t i = 1; i < d.bodies.size(); ++i) {
    if (!from_yaml.count(d.bodies[i].joint_name) && !(d.bodies[i].effort_limit > 0.0)) {
      y.fail(root, "joint '" + d.bodies[i].joint_name +
                       "' has no torque limit: add it to joint_torque_limits (or give the URDF "
                       "<limit effort> a positive value)");
    }
  }
}

/// PX4's thrust curve factor (thrust_curve.thr_mdl_fac), 0 when the section is absent.
void read_thrust_curve(const YamlReader& y, const Value& root, RobotDescription& d) {
  const Value* curve = yaml::find_given(root, "thrust_curve");
  if (!curve) return;
  if (!curve->is_map()) y.fail(*curve, "'thrust_curve' must be a map with the key thr_mdl_fac");
  y.check_keys(*curve, {"thr_mdl_fac"}, "thrust_curve");
  const Value& factor = y.require_key(*curve, "thr_mdl_fac", "thrust_curve");
  d.thrust_curve_factor = y.number(factor, "thr_mdl_fac");
  if (!(d.thrust_curve_factor >= 0.0 && d.thrust_curve_factor <= 1.0))
    y.fail(factor, "'thr_mdl_fac' (PX4's THR_MDL_FAC) must be in [0, 1], got " + to_display_string(factor));
}

}  // namespace

RobotDescription load_urdf(const std::filesystem::path& urdf_file, const std::string& base_link) {
  UrdfReader reader;
  reader.file = urdf_file.string();
  try {
    reader.text = yaml::read_input_file(urdf_file, yaml::Format{"URDF", ""});
  } catch (const InputError& e) {
    reader.fail(std::string("cannot open URDF file: ") + e.what());
  }
  detail::check_urdf_numbers(reader.text, reader.file);
  detail::check_urdf_tree(reader.text, reader.file);
  reader.urdf = urdf::parseURDF(reader.text);
  if (!reader.urdf) {
    reader.fail(
        "malformed URDF: urdfdom could not parse it (expected well-formed XML with one <robot> "
        "whose links form a tree)");
  }
  if (reader.urdf->links_.size() > limits::kMaxUrdfLinks)
    reader.fail("the URDF has " + std::to_string(reader.urdf->links_.size()) + " links, more than the limit of " +
                std::to_string(limits::kMaxUrdfLinks));
  const urdf::LinkConstSharedPtr root = reader.urdf->getRoot();
  if (!root) reader.fail("malformed URDF: no root link");
  if (root->name != base_link) {
    if (!reader.urdf->getLink(base_link)) {
      std::vector<std::string> names;
      for (const auto& [name, link] : reader.urdf->links_) names.push_back(name);
      reader.fail("base link '" + base_link + "' is not a link of the URDF" + did_you_mean(base_link, names));
    }
    reader.fail("base link '" + base_link + "' must be the root of the URDF tree (the root is '" + root->name + "')");
  }
  reader.out.name = reader.urdf->getName();
  reader.out.source = reader.file;
  BodyDescription base;
  base.name = root->name;
  base.parent = -1;
  reader.out.bodies.push_back(base);
  reader.visit(*root, 0, Pose::Identity(), 0);
  return reader.out;
}

RobotDescription load_model(const std::filesystem::path& yaml_file) {
  YamlReader y;
  y.file = yaml_file.string();
  Value root;
  try {
    root = yaml::load_document(yaml_file, kModelFormat);
  } catch (const InputError& e) {
    throw ModelError(e.what());
  }
  y.check_keys(
      root,
      {"name", "urdf", "base_link", "tip_link", "rotor_defaults", "rotors", "joint_torque_limits", "thrust_curve"},
      "the model file");
  const Value& urdf_node = y.require_key(root, "urdf", "the model file");
  const std::filesystem::path urdf_path = yaml_file.parent_path() / y.string_value(urdf_node, "urdf");
  const std::string base_link = y.string_value(y.require_key(root, "base_link", "the model file"), "base_link");
  RobotDescription d;
  try {
    d = load_urdf(urdf_path, base_link);
  } catch (const ModelError& e) {
    y.fail(urdf_node, std::string("in the URDF named here: ") + e.what());
  }
  d.source = y.file;
  if (const Value* name = yaml::find_given(root, "name")) d.name = y.string_value(*name, "name");

  std::vector<std::string> frame_names;
  for (const FrameDescription& f : d.frames) frame_names.push_back(f.name);
  const Value& tip = y.require_key(root, "tip_link", "the model file");
  d.tip_frame = y.string_value(tip, "tip_link");
  if (std::find(frame_names.begin(), frame_names.end(), d.tip_frame) == frame_names.end()) {
    y.fail(tip, "tip link '" + d.tip_frame + "' is not a link of " + urdf_path.string() +
                    did_you_mean(d.tip_frame, frame_names));
  }
  read_rotors(y, root, d);
  read_joint_torque_limits(y, root, d);
  read_thrust_curve(y, root, d);
  return d;
}

void add_point_mass(RobotDescription& d, const std::string& frame, double mass) {
  if (!(mass >= 0.0) || !std::isfinite(mass))
    throw ModelError(d.source + ": a payload mass must be finite and >= 0, got " + std::to_string(mass));
  const auto it =
      std::find_if(d.frames.begin(), d.frames.end(), [&](const FrameDescription& f) { return f.name == frame; });
  if (it == d.frames.end()) throw ModelError(d.source + ": no frame '" + frame + "' to attach a payload to");
  if (mass == 0.0) return;
  InertiaDescription& in = d.bodies.at(static_cast<std::size_t>(it->body)).inertia;
  const Vector3d p = it->placement.p;  // the point mass, in the body's link frame
  const double total = in.mass + mass;
  const Vector3d com = (in.mass * in.com + mass * p) / total;
  const auto shift = [](double m, const Vector3d& r) {  // inertia of m at r about the origin
    return Eigen::Matrix3d(m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  in.rotational += shift(in.mass, in.com - com) + shift(mass, p - com);
  in.com = com;
  in.mass = total;
}

}  // namespace osprey::multibody
