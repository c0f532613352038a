// URDF (urdfdom) and model YAML (yaml-cpp) loading; see loader.hpp for the YAML format.
#include "osprey/multibody/loader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

#include "osprey/core/text.hpp"
#include "osprey/multibody/model_error.hpp"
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

struct UrdfReader {
  std::string file;
  urdf::ModelInterfaceSharedPtr urdf;
  RobotDescription out;

  [[noreturn]] void fail(const std::string& message) const { throw ModelError(file + ": " + message); }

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
    if (const std::string p = detail::inertia_problem(in); !p.empty()) {
      fail("link '" + link.name + "': " + p);
    }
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
    if (b.joint_axis.norm() < 1e-9) fail("joint '" + joint.name + "' has a zero axis");
    b.joint_axis.normalize();
    if (joint.limits) {
      if (joint.type != urdf::Joint::CONTINUOUS) {
        b.position_lower = joint.limits->lower;
        b.position_upper = joint.limits->upper;
        if (!(b.position_lower <= b.position_upper)) {
          fail("joint '" + joint.name + "': <limit lower> must not exceed <limit upper>");
        }
      }
      if (joint.limits->velocity > 0.0) b.velocity_limit = joint.limits->velocity;
      b.effort_limit = joint.limits->effort;
    }
    return b;
  }

  /// Depth-first walk; `placement` is the link frame in the link frame of body `body`.
  void visit(const urdf::Link& link, int body, const Pose& placement) {
    out.frames.push_back({link.name, body, placement});
    InertiaDescription in = link_inertia(link);
    in.com = placement * in.com;
    in.rotational = placement.R * in.rotational * placement.R.transpose();
    combine(out.bodies[static_cast<std::size_t>(body)].inertia, in);
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      const urdf::LinkConstSharedPtr child = urdf->getLink(joint->child_link_name);
      if (!child) fail("joint '" + joint->name + "' names a missing child link '" + joint->child_link_name + "'");
      const Pose origin = placement * to_pose(joint->parent_to_joint_origin_transform);
      switch (joint->type) {
        case urdf::Joint::FIXED: visit(*child, body, origin); break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC:
          out.bodies.push_back(joint_body(*joint, *child, body, origin));
          visit(*child, static_cast<int>(out.bodies.size()) - 1, Pose::Identity());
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

// ---- YAML --------------------------------------------------------------------------------------

struct YamlReader {
  std::string file;

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& message) const {
    std::ostringstream out;
    out << file;
    if (mark.line >= 0) out << ":" << mark.line + 1 << ":" << mark.column + 1;
    out << ": " << message;
    throw ModelError(out.str());
  }

  void check_keys(const YAML::Node& map, const std::vector<std::string>& allowed, const std::string& what) const {
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        fail(it->first.Mark(), "unknown key '" + key + "' in " + what + did_you_mean(key, allowed));
      }
    }
  }

  YAML::Node require_key(const YAML::Node& map, const std::string& key, const std::string& what) const {
    const YAML::Node node = map[key];
    if (!node) fail(map.Mark(), what + " needs the key '" + key + "'");
    return node;
  }

  std::string string_value(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node.Mark(), "'" + key + "' must be a string");
    return node.as<std::string>();
  }

  double number(const YAML::Node& node, const std::string& key) const {
    double value = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      fail(node.Mark(), "'" + key + "' must be a finite number");
    }
    return value;
  }

  Vector3d vector3(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) fail(node.Mark(), "'" + key + "' must be a list of 3 numbers");
    return Vector3d(number(node[0], key), number(node[1], key), number(node[2], key));
  }
};

/// The model file's rotors: each key from the rotor entry or else from rotor_defaults.
void read_rotors(const YamlReader& y, const YAML::Node& root, RobotDescription& d) {
  const std::vector<std::string> rotor_keys = {
      "name", "position", "axis", "spin", "thrust_constant", "moment_constant", "min_speed", "max_speed"};
  YAML::Node defaults = root["rotor_defaults"];
  if (defaults) {
    if (!defaults.IsMap()) y.fail(defaults.Mark(), "'rotor_defaults' must be a map");
    y.check_keys(defaults, {"axis", "spin", "thrust_constant", "moment_constant", "min_speed", "max_speed"},
                 "rotor_defaults");
  }
  const YAML::Node rotors = y.require_key(root, "rotors", "the model file");
  if (!rotors.IsSequence() || rotors.size() == 0) y.fail(rotors.Mark(), "'rotors' must be a non-empty list");
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const YAML::Node r = rotors[i];
    if (!r.IsMap()) y.fail(r.Mark(), "each rotor must be a map");
    y.check_keys(r, rotor_keys, "a rotor");
    auto get = [&](const std::string& key) {
      if (const YAML::Node node = r[key]) return node;
      if (defaults && defaults[key]) return YAML::Node(defaults[key]);
      y.fail(r.Mark(),
             "rotor " + std::to_string(i + 1) + " needs the key '" + key + "' (or rotor_defaults." + key + ")");
    };
    RotorDescription rotor;
    rotor.name = r["name"] ? y.string_value(r["name"], "name") : "rotor_" + std::to_string(i + 1);
    if (!r["position"]) y.fail(r.Mark(), "rotor " + std::to_string(i + 1) + " needs the key 'position'");
    rotor.position = y.vector3(r["position"], "position");
    rotor.axis = r["axis"] || (defaults && defaults["axis"]) ? y.vector3(get("axis"), "axis") : Vector3d::UnitZ();
    if (rotor.axis.norm() < 1e-9) y.fail(get("axis").Mark(), "rotor axis must be non-zero");
    rotor.axis.normalize();
    const YAML::Node spin = get("spin");
    const double s = y.number(spin, "spin");
    if (s != 1.0 && s != -1.0) y.fail(spin.Mark(), "'spin' must be +1 or -1");
    rotor.spin = static_cast<int>(s);
    const YAML::Node kt = get("thrust_constant");
    rotor.thrust_constant = y.number(kt, "thrust_constant");
    if (!(rotor.thrust_constant > 0.0)) y.fail(kt.Mark(), "'thrust_constant' must be > 0");
    const YAML::Node km = get("moment_constant");
    rotor.moment_constant = y.number(km, "moment_constant");
    if (!(rotor.moment_constant >= 0.0)) y.fail(km.Mark(), "'moment_constant' must be >= 0");
    rotor.min_speed = y.number(get("min_speed"), "min_speed");
    const YAML::Node max_speed = get("max_speed");
    rotor.max_speed = y.number(max_speed, "max_speed");
    if (!(rotor.min_speed >= 0.0 && rotor.min_speed < rotor.max_speed)) {
      y.fail(max_speed.Mark(), "rotor speeds must satisfy 0 <= min_speed < max_speed");
    }
    d.rotors.push_back(rotor);
  }
}

/// Joint torque limits: the model file's joint_torque_limits first, else the URDF effort limit.
void read_joint_torque_limits(const YamlReader& y, const YAML::Node& root, RobotDescription& d) {
  std::vector<std::string> joint_names;
  for (std::size_t i = 1; i < d.bodies.size(); ++i) joint_names.push_back(d.bodies[i].joint_name);
  std::set<std::string> from_yaml;
  if (const YAML::Node limits = root["joint_torque_limits"]) {
    if (!limits.IsMap()) y.fail(limits.Mark(), "'joint_torque_limits' must be a map from joint name to limit");
    for (auto it = limits.begin(); it != limits.end(); ++it) {
      const std::string joint = it->first.as<std::string>();
      const auto found = std::find(joint_names.begin(), joint_names.end(), joint);
      if (found == joint_names.end()) {
        y.fail(it->first.Mark(),
               "'" + joint + "' is not an actuated joint of the URDF" + did_you_mean(joint, joint_names));
      }
      const double limit = y.number(it->second, joint);
      if (!(limit > 0.0)) y.fail(it->second.Mark(), "torque limit of '" + joint + "' must be > 0");
      d.bodies[static_cast<std::size_t>(found - joint_names.begin()) + 1].effort_limit = limit;
      from_yaml.insert(joint);
    }
  }
  for (std::size_t i = 1; i < d.bodies.size(); ++i) {
    if (!from_yaml.count(d.bodies[i].joint_name) && !(d.bodies[i].effort_limit > 0.0)) {
      y.fail(root.Mark(), "joint '" + d.bodies[i].joint_name +
                              "' has no torque limit: add it to joint_torque_limits (or give the URDF "
                              "<limit effort> a positive value)");
    }
  }
}

}  // namespace

RobotDescription load_urdf(const std::filesystem::path& urdf_file, const std::string& base_link) {
  UrdfReader reader;
  reader.file = urdf_file.string();
  std::ifstream in(urdf_file);
  if (!std::filesystem::is_regular_file(urdf_file) || !in) {
    reader.fail("cannot open URDF file (expected a readable URDF XML file)");
  }
  std::stringstream text;
  text << in.rdbuf();
  reader.urdf = urdf::parseURDF(text.str());
  if (!reader.urdf) {
    reader.fail(
        "malformed URDF: urdfdom could not parse it (expected well-formed XML with one <robot> "
        "whose links form a tree)");
  }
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
  reader.visit(*root, 0, Pose::Identity());
  return reader.out;
}

RobotDescription load_model(const std::filesystem::path& yaml_file) {
  YamlReader y;
  y.file = yaml_file.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(y.file);
  } catch (const YAML::BadFile&) {
    throw ModelError(y.file + ": cannot open model YAML file");
  } catch (const YAML::ParserException& e) {
    y.fail(e.mark, "malformed YAML: " + e.msg);
  }
  try {
    if (!root.IsMap()) y.fail(root.Mark(), "expected a map with keys urdf, base_link, tip_link, rotors");
    y.check_keys(root, {"name", "urdf", "base_link", "tip_link", "rotor_defaults", "rotors", "joint_torque_limits"},
                 "the model file");
    const YAML::Node urdf_node = y.require_key(root, "urdf", "the model file");
    const std::filesystem::path urdf_path = yaml_file.parent_path() / y.string_value(urdf_node, "urdf");
    const YAML::Node base_node = y.require_key(root, "base_link", "the model file");
    const std::string base_link = y.string_value(base_node, "base_link");
    RobotDescription d;
    try {
      d = load_urdf(urdf_path, base_link);
    } catch (const ModelError& e) {
      y.fail(urdf_node.Mark(), std::string("in the URDF named here: ") + e.what());
    }
    d.source = y.file;
    if (const YAML::Node name = root["name"]) d.name = y.string_value(name, "name");

    std::vector<std::string> frame_names;
    for (const FrameDescription& f : d.frames) frame_names.push_back(f.name);
    const YAML::Node tip = y.require_key(root, "tip_link", "the model file");
    d.tip_frame = y.string_value(tip, "tip_link");
    if (std::find(frame_names.begin(), frame_names.end(), d.tip_frame) == frame_names.end()) {
      y.fail(tip.Mark(), "tip link '" + d.tip_frame + "' is not a link of " + urdf_path.string() +
                             did_you_mean(d.tip_frame, frame_names));
    }

    read_rotors(y, root, d);
    read_joint_torque_limits(y, root, d);
    return d;
  } catch (const YAML::Exception& e) {
    y.fail(e.mark, "invalid model file: " + e.msg);
  }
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
