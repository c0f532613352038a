#include "osprey/vision/marker_set.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/value.hpp"

namespace osprey::led_markers {
namespace {

[[noreturn]] void fail(const Value& at, const std::string& field, const std::string& what) {
  throw InputError(at.where(), "marker set field '" + field + "': " + what);
}

const yaml::Format kMarkerSetFormat{"marker set", "with keys 'name', 'leds', 'grasp_point', ..."};

double number(const Value& v, const std::string& field) {
  return yaml::require_number(v, "marker set field '" + field + "'");
}

template <int N>
Eigen::Matrix<double, N, 1> fixed_vector(const Value& v, const std::string& field) {
  if (!v.is_list() || v.as_list().size() != static_cast<std::size_t>(N))
    fail(v, field, "expected a list of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = number(v.as_list()[static_cast<std::size_t>(i)], field);
  return out;
}

Eigen::Vector3d unit_vector(const Value& v, const std::string& field) {
  const Eigen::Vector3d d = fixed_vector<3>(v, field);
  if (d.norm() < 1e-9) fail(v, field, "expected a non-zero vector");
  return d.normalized();
}

std::vector<Led> parse_leds(const Value& leds, const Eigen::Vector3d& default_normal) {
  if (!leds.is_list()) fail(leds, "leds", "expected a list of {name, position[, normal]}");
  std::vector<Led> out;
  std::set<std::string> names;
  for (std::size_t i = 0; i < leds.as_list().size(); ++i) {
    const Value& e = leds.as_list()[i];
    const std::string field = "leds[" + std::to_string(i) + "]";
    if (!e.is_map()) fail(e, field, "expected a map {name, position[, normal]}");
    check_keys(e, {"name", "position", "normal"}, "marker set field '" + field + "'");
    Led led;
    led.name = "led_" + std::to_string(i + 1);
    if (const Value* n = e.find("name")) led.name = yaml::require_string(*n, "marker set field '" + field + ".name'");
    if (!names.insert(led.name).second) fail(e, field + ".name", "duplicate LED name '" + led.name + "'");
    led.position =
        fixed_vector<3>(yaml::require_key(e, "position", "marker set field '" + field + "'"), field + ".position");
    led.normal = default_normal;
    if (const Value* n = e.find("normal")) led.normal = unit_vector(*n, field + ".normal");
    out.push_back(led);
  }
  return out;
}

/// At least four LEDs, apart, and not all on one line: what PnP needs.
void check_geometry(const MarkerSet& m, const Value& leds) {
  if (m.leds.size() < 4)
    fail(leds, "leds",
         "has " + std::to_string(m.leds.size()) +
             " LEDs; a pose needs at least 4 (PnP), and robustness to a missing one needs 5 or more");
  if (m.min_separation() < 1e-3) fail(leds, "leds", "two LEDs are closer than 1 mm");
  // Not all on one line: the second singular value of the centred positions.
  Eigen::MatrixXd centred(3, static_cast<Eigen::Index>(m.leds.size()));
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Led& l : m.leds) c += l.position;
  c /= static_cast<double>(m.leds.size());
  for (std::size_t i = 0; i < m.leds.size(); ++i) centred.col(static_cast<Eigen::Index>(i)) = m.leds[i].position - c;
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  if (sv[1] < 1e-3 * sv[0] + 1e-6)
    fail(leds, "leds", "the LEDs lie on one line; a pose needs them spread in 2-D at least");
}

geometry::Pose parse_grasp(const Value& grasp) {
  if (!grasp.is_map()) fail(grasp, "grasp_point", "expected a map {position[, orientation]}");
  check_keys(grasp, {"position", "orientation"}, "marker set field 'grasp_point'");
  geometry::Pose pose;
  pose.p =
      fixed_vector<3>(yaml::require_key(grasp, "position", "marker set field 'grasp_point'"), "grasp_point.position");
  if (const Value* q = grasp.find("orientation")) {
    const Eigen::Vector4d wxyz = fixed_vector<4>(*q, "grasp_point.orientation");
    if (std::abs(wxyz.norm() - 1.0) > 1e-3)
      fail(*q, "grasp_point.orientation", "expected a unit quaternion (w, x, y, z)");
    const Eigen::Vector4d u = wxyz.normalized();
    pose.R = geometry::rotation_from_wxyz(u[0], u[1], u[2], u[3]);
  }
  return pose;
}

}  // namespace

double MarkerSet::min_separation() const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < leds.size(); ++i)
    for (std::size_t j = i + 1; j < leds.size(); ++j)
      best = std::min(best, (leds[i].position - leds[j].position).norm());
  return best;
}

double MarkerSet::radius() const {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Led& l : leds) c += l.position;
  c /= static_cast<double>(std::max<std::size_t>(1, leds.size()));
  double r = 0;
  for (const Led& l : leds) r = std::max(r, (l.position - c).norm());
  return r;
}

MarkerSet load_marker_set(const std::filesystem::path& file) {
  const Value root = yaml::load_document(file, kMarkerSetFormat);
  check_keys(root,
             {"name", "description", "led_diameter", "view_half_angle_deg", "default_normal", "leds", "grasp_point"},
             "the marker set");
  MarkerSet m;
  m.file = file;
  m.name = file.stem().string();
  if (const Value* n = root.find("name")) m.name = yaml::require_string(*n, "marker set field 'name'");
  if (const Value* d = root.find("led_diameter")) {
    m.led_diameter_m = number(*d, "led_diameter");
    if (!(m.led_diameter_m > 0 && m.led_diameter_m < 0.1)) fail(*d, "led_diameter", "expected (0, 0.1) m");
  }
  if (const Value* a = root.find("view_half_angle_deg")) {
    const double deg = number(*a, "view_half_angle_deg");
    if (!(deg > 0 && deg <= 90)) fail(*a, "view_half_angle_deg", "expected (0, 90] degrees");
    m.view_half_angle_rad = deg * std::numbers::pi / 180.0;
  }
  Eigen::Vector3d default_normal = Eigen::Vector3d::UnitX();
  if (const Value* n = root.find("default_normal")) default_normal = unit_vector(*n, "default_normal");
  const Value& leds = yaml::require_key(root, "leds", "the marker set");
  m.leds = parse_leds(leds, default_normal);
  check_geometry(m, leds);
  m.grasp = parse_grasp(yaml::require_key(root, "grasp_point", "the marker set"));
  return m;
}

}  // namespace osprey::led_markers
