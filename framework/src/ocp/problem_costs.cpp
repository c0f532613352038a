// The entries of a problem file's `costs:` list (docs/problems.md): the stage range of each and
// the residual its type names (residuals.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "osprey/core/text.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/ocp/residuals.hpp"
#include "problem_builder.hpp"

namespace osprey::ocp::detail {

using yaml::find_given;
using yaml::require_key;
using yaml::require_map;
using yaml::require_nonnegative;
using yaml::require_number;
using yaml::require_string;

namespace {

const std::vector<std::string> kCostTypes = {"state",        "control",          "tip_position", "frame_position",
                                             "joint_limits", "ground_clearance", "tilt"};
const std::vector<std::string> kCommonCostKeys = {"type",    "name",  "description", "stages",
                                                  "at_time", "times", "weight_unit"};

int stage_index(const Value& v, const std::string& what, int lo, int hi) {
  return static_cast<int>(yaml::require_integer(v, what, lo, hi));
}

/// The stage range of a cost entry: `stages`, `at_time` or `times`, else the type's default.
std::pair<int, int> stage_range(const Value& c, const std::string& what, const std::string& type,
                                const ProblemBuilder& b) {
  const Value* stages = find_given(c, "stages");
  const Value* at_time = find_given(c, "at_time");
  const Value* times = find_given(c, "times");
  if ((stages ? 1 : 0) + (at_time ? 1 : 0) + (times ? 1 : 0) > 1)
    throw InputError(c.where(), what + ": give at most one of 'stages', 'at_time' and 'times'");
  const int N = b.horizon();
  if (at_time) {
    const int k = b.stage_at_time(*at_time, what + ".at_time");
    return {k, k};
  }
  if (times) {
    if (!times->is_list() || times->as_list().size() != 2)
      throw InputError(times->where(), what + ".times must be [t_first, t_last] in seconds");
    const int a = b.stage_at_time(times->as_list()[0], what + ".times[0]");
    const int e = b.stage_at_time(times->as_list()[1], what + ".times[1]");
    if (a > e) throw InputError(times->where(), what + ".times: the first time is after the last");
    return {a, e};
  }
  if (!stages) {
    if (type == "tip_position" || type == "frame_position") return {N, N};
    if (type == "control") return {0, N - 1};
    return {0, N};
  }
  if (stages->is_string()) {
    const std::string& s = stages->as_string();
    if (s == "all") return {0, type == "control" ? N - 1 : N};
    if (s == "running") return {0, N - 1};
    if (s == "terminal") return {N, N};
    if (s == "initial") return {0, 0};
    throw InputError(stages->where(), what + ".stages '" + s + "' is not a stage range" +
                                          text::did_you_mean(s, {"all", "running", "terminal", "initial"}) +
                                          "; expected 'all', 'running', 'terminal', 'initial', K or [FIRST, LAST]");
  }
  if (stages->is_int()) {
    const int k = stage_index(*stages, what + ".stages", 0, N);
    return {k, k};
  }
  if (!stages->is_list() || stages->as_list().size() != 2)
    throw InputError(stages->where(),
                     what + ".stages must be 'all', 'running', 'terminal', 'initial', K or [FIRST, LAST]");
  const int a = stage_index(stages->as_list()[0], what + ".stages[0]", 0, N);
  const int e = stage_index(stages->as_list()[1], what + ".stages[1]", 0, N);
  if (a > e) throw InputError(stages->where(), what + ".stages: FIRST is after LAST");
  return {a, e};
}

/// One cost entry being read: the entry, its name for messages, and its weight scale (dt for
/// weight_unit: per_second).
struct CostEntry {
  const Value& c;
  std::string w;
  double scale = 1.0;
  ProblemBuilder& b;

  double scalar_weight(const std::string& key, double fallback) const {
    const Value* v = find_given(c, key);
    return scale * (v ? require_nonnegative(*v, w + "." + key) : fallback);
  }
  /// The residual constructors' own checks carry no location: give them the cost entry's.
  template <class Make>
  std::shared_ptr<const Residual> located(const Make& make) const {
    try {
      return make();
    } catch (const InputError& e) {
      throw InputError(c.where(), w + ": " + e.what());
    }
  }
};

double weight_scale(const Value& c, const std::string& w, double dt) {
  const Value* unit = find_given(c, "weight_unit");
  if (!unit) return 1.0;
  const std::string u = require_string(*unit, w + ".weight_unit");
  if (u == "per_second") return dt;
  if (u != "per_stage")
    throw InputError(unit->where(), w + ".weight_unit '" + u + "' is not a unit" +
                                        text::did_you_mean(u, {"per_stage", "per_second"}) +
                                        "; expected 'per_stage' or 'per_second'");
  return 1.0;
}

std::shared_ptr<const Residual> state_cost(const CostEntry& e) {
  const Eigen::VectorXd target = e.b.state(e.c.find("target") ? *e.c.find("target") : Value(), e.w + ".target");
  const Eigen::VectorXd weights = e.scale * e.b.state_weights(require_key(e.c, "weights", e.w), e.w + ".weights");
  return e.located([&] { return make_state_residual(e.b.model(), target, weights); });
}

std::shared_ptr<const Residual> control_cost(const CostEntry& e) {
  const Value* t = find_given(e.c, "target");
  const Eigen::VectorXd target = t ? e.b.controls(*t, e.w + ".target") : e.b.hover_at_x0(e.c.where());
  const Eigen::VectorXd weights = e.scale * e.b.control_weights(require_key(e.c, "weights", e.w), e.w + ".weights");
  return e.located([&] { return make_control_residual(e.b.model(), target, weights); });
}

/// (tip_position entries arrive here as frame_position on the tip frame.)
std::shared_ptr<const Residual> frame_position_cost(const CostEntry& e) {
  const int f = e.b.frame(require_key(e.c, "frame", e.w), e.w + ".frame");
  const Eigen::Vector3d target = numbers(require_key(e.c, "target", e.w), 3, e.w + ".target", false, "world x y z");
  const Eigen::Vector3d weights = e.scale * nonnegative_numbers(require_key(e.c, "weights", e.w), 3, e.w + ".weights");
  return e.located([&] { return make_frame_position_residual(e.b.model(), f, target, weights); });
}

std::shared_ptr<const Residual> joint_limits_cost(const CostEntry& e) {
  const int n = e.b.joints();
  if (!e.b.model().floating_base())
    throw InputError(e.c.where(), e.w + ": joint limits need a floating-base model with joints");
  const Eigen::VectorXd lower = numbers(require_key(e.c, "lower", e.w), n, e.w + ".lower", false);
  const Eigen::VectorXd upper = numbers(require_key(e.c, "upper", e.w), n, e.w + ".upper", false);
  for (int i = 0; i < n; ++i)
    if (lower[i] > upper[i])
      throw InputError(e.c.find("lower")->where(), e.w + ": joint " + std::to_string(i + 1) + " has lower limit " +
                                                       std::to_string(lower[i]) + " above its upper limit " +
                                                       std::to_string(upper[i]));
  const Value* m = find_given(e.c, "margin");
  const double margin = m ? require_nonnegative(*m, e.w + ".margin") : 0.0;
  const double weight = e.scalar_weight("weight", 1.0);
  return e.located([&] { return make_joint_limit_residual(e.b.model(), lower, upper, margin, weight); });
}

std::shared_ptr<const Residual> ground_clearance_cost(const CostEntry& e) {
  std::vector<int> frames;
  if (const Value* fl = find_given(e.c, "frames")) {
    if (fl->is_string()) {
      frames.push_back(e.b.frame(*fl, e.w + ".frames"));
    } else {
      if (!fl->is_list() || fl->as_list().empty())
        throw InputError(fl->where(), e.w + ".frames must be a non-empty list of frame names");
      for (std::size_t i = 0; i < fl->as_list().size(); ++i)
        frames.push_back(e.b.frame(fl->as_list()[i], e.w + ".frames[" + std::to_string(i) + "]"));
    }
  } else {
    for (int i = 0; i < static_cast<int>(e.b.model().frame_names().size()); ++i) frames.push_back(i);
    if (frames.empty()) throw InputError(e.c.where(), e.w + ": the model has no frames to keep above the ground");
  }
  const double height = require_number(require_key(e.c, "height", e.w), e.w + ".height");
  const double weight = e.scalar_weight("weight", 1.0);
  return e.located([&] { return make_ground_clearance_residual(e.b.model(), frames, height, weight); });
}

std::shared_ptr<const Residual> tilt_cost(const CostEntry& e) {
  if (!e.b.model().floating_base()) throw InputError(e.c.where(), e.w + ": a tilt limit needs a floating-base model");
  const Value* deg = find_given(e.c, "max_tilt_deg");
  const Value* rad = find_given(e.c, "max_tilt");
  if ((deg != nullptr) == (rad != nullptr))
    throw InputError(e.c.where(), e.w + ": give exactly one of 'max_tilt_deg' (degrees) and 'max_tilt' (radians)");
  const double angle = deg ? require_nonnegative(*deg, e.w + ".max_tilt_deg") * std::numbers::pi / 180.0
                           : require_nonnegative(*rad, e.w + ".max_tilt");
  if (angle > std::numbers::pi)
    throw InputError((deg ? deg : rad)->where(), e.w + ": the maximum tilt must be at most 180 degrees");
  const double weight = e.scalar_weight("weight", 1.0);
  return e.located([&] { return make_tilt_residual(e.b.model(), angle, weight); });
}

}  // namespace

std::vector<std::string> cost_keys(const std::string& type) {
  std::vector<std::string> keys = kCommonCostKeys;
  const auto add = [&](std::initializer_list<const char*> more) {
    for (const char* k : more) keys.emplace_back(k);
  };
  if (type == "state" || type == "control" || type == "tip_position")
    add({"target", "weights"});
  else if (type == "frame_position")
    add({"frame", "target", "weights"});
  else if (type == "joint_limits")
    add({"lower", "upper", "margin", "weight"});
  else if (type == "ground_clearance")
    add({"frames", "height", "weight"});
  else if (type == "tilt")
    add({"max_tilt_deg", "max_tilt", "weight"});
  return keys;
}

CostTerm parse_cost(const Value& c, std::size_t index, ProblemBuilder& b, std::string& label) {
  const std::string what = "costs[" + std::to_string(index) + "]";
  require_map(c, what, "{type, weights, target, stages, ...}");
  const Value& type_value = require_key(c, "type", what);
  const std::string type = require_string(type_value, what + ".type");
  if (std::find(kCostTypes.begin(), kCostTypes.end(), type) == kCostTypes.end())
    throw InputError(type_value.where(), what + ".type '" + type + "' is not a cost type" +
                                             text::did_you_mean(type, kCostTypes) + "; expected one of " +
                                             text::quoted_list(kCostTypes));
  check_keys(c, cost_keys(type), what + " (type " + type + ")");
  label = type;
  if (const Value* name = find_given(c, "name")) label = require_string(*name, what + ".name");
  if (const Value* d = find_given(c, "description")) require_string(*d, what + ".description");
  CostEntry entry{c, what + " ('" + label + "')", 1.0, b};
  entry.scale = weight_scale(c, entry.w, b.dt());
  const auto [first, last] = stage_range(c, entry.w, type, b);
  if (type == "control" && first == b.horizon())
    throw InputError(c.where(), entry.w + ": a control cost needs a stage before the terminal stage N = " +
                                    std::to_string(b.horizon()) + " (the terminal stage has no control)");
  CostTerm term;
  term.first_stage = first;
  term.last_stage = last;
  if (type == "state")
    term.residual = state_cost(entry);
  else if (type == "control")
    term.residual = control_cost(entry);
  else if (type == "frame_position")
    term.residual = frame_position_cost(entry);
  else if (type == "joint_limits")
    term.residual = joint_limits_cost(entry);
  else if (type == "ground_clearance")
    term.residual = ground_clearance_cost(entry);
  else if (type == "tilt")
    term.residual = tilt_cost(entry);
  return term;
}

}  // namespace osprey::ocp::detail
