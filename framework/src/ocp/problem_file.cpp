// Problem files (docs/problems.md): YAML -> OptimalControlProblem with the residuals of
// residuals.hpp. Every value keeps the file, line and column it was written at (load_yaml_file), so
// that each rejection names it; overrides (--set) are applied to the value tree before anything is
// interpreted, so they are checked exactly like values written in the file.
#include "osprey/ocp/problem_file.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "osprey/framework/text.hpp"
#include "osprey/framework/yaml_value.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/hover.hpp"
#include "osprey/ocp/residuals.hpp"

namespace osprey::ocp {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kTopKeys = {"osprey_problem", "name",     "description", "include",   "model",
                                           "horizon",        "duration", "dt",          "tip_frame", "initial_state",
                                           "costs",          "bounds",   "u_guess",     "solver",    "budget"};
const std::vector<std::string> kSpecKeys = {"plugin", "params"};
const std::vector<std::string> kStateKeys = {"position",        "quaternion",       "joints", "angular_velocity",
                                             "linear_velocity", "joint_velocities", "x"};
const std::vector<std::string> kStateWeightKeys = {"orientation",      "position",        "joints",
                                                   "angular_velocity", "linear_velocity", "joint_velocities"};
const std::vector<std::string> kControlWeightKeys = {"rotors", "joint_torques"};
const std::vector<std::string> kCostTypes = {"state",        "control",          "tip_position", "frame_position",
                                             "joint_limits", "ground_clearance", "tilt"};
const std::vector<std::string> kCommonCostKeys = {"type",    "name",  "description", "stages",
                                                  "at_time", "times", "weight_unit"};
const std::vector<std::string> kBoundsKeys = {"u_min", "u_max"};
const std::vector<std::string> kBudgetKeys = {"max_iterations", "max_time_s"};
constexpr int kMaxIncludeDepth = 8;
constexpr int kMaxHorizon = 100000;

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

// ---- value helpers -------------------------------------------------------------------------------

const Value* find_set(const Value& map, const std::string& key) {
  const Value* v = map.find(key);
  return v && !v->is_null() ? v : nullptr;
}

const Value& require_key(const Value& map, const std::string& key, const std::string& what) {
  const Value* v = find_set(map, key);
  if (!v) throw InputError(map.where(), what + " is missing required key '" + key + "'");
  return *v;
}

const Value& require_map(const Value& v, const std::string& what, const std::string& example) {
  if (!v.is_map()) throw InputError(v.where(), what + " must be a map " + example + ", got " + Value::a_kind(v.kind()));
  return v;
}

std::string require_string(const Value& v, const std::string& what) {
  if (!v.is_string()) throw InputError(v.where(), what + " must be a string, got " + Value::a_kind(v.kind()));
  return v.as_string();
}

double number(const Value& v, const std::string& what) {
  if (!v.is_number() || !std::isfinite(v.as_double()))
    throw InputError(v.where(), what + " must be a finite number, got " + to_display_string(v));
  return v.as_double();
}

double nonnegative(const Value& v, const std::string& what) {
  const double d = number(v, what);
  if (d < 0) throw InputError(v.where(), what + " must be >= 0, got " + to_display_string(v));
  return d;
}

double positive(const Value& v, const std::string& what) {
  const double d = number(v, what);
  if (!(d > 0)) throw InputError(v.where(), what + " must be > 0, got " + to_display_string(v));
  return d;
}

int integer(const Value& v, const std::string& what, std::int64_t lo, std::int64_t hi) {
  if (!v.is_int() || v.as_int() < lo || v.as_int() > hi)
    throw InputError(v.where(), what + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                    "], got " + to_display_string(v));
  return static_cast<int>(v.as_int());
}

/// A list of exactly `size` finite numbers, or (with allow_scalar) one number for all of them.
Eigen::VectorXd numbers(const Value& v, Eigen::Index size, const std::string& what, bool allow_scalar,
                        const std::string& layout = "") {
  const std::string expected = std::to_string(size) + " numbers" + (layout.empty() ? "" : " (" + layout + ")");
  if (v.is_number()) {
    if (!allow_scalar) throw InputError(v.where(), what + " must be a list of " + expected + ", got a single number");
    return Eigen::VectorXd::Constant(size, number(v, what));
  }
  if (!v.is_list())
    throw InputError(v.where(), what + " must be a list of " + expected + (allow_scalar ? " or one number" : "") +
                                    ", got " + Value::a_kind(v.kind()));
  const auto& list = v.as_list();
  if (static_cast<Eigen::Index>(list.size()) != size)
    throw InputError(v.where(), what + " must have " + expected + ", got " + std::to_string(list.size()));
  Eigen::VectorXd out(size);
  for (std::size_t i = 0; i < list.size(); ++i)
    out[static_cast<Eigen::Index>(i)] = number(list[i], what + "[" + std::to_string(i) + "]");
  return out;
}

Eigen::VectorXd nonnegative_numbers(const Value& v, Eigen::Index size, const std::string& what,
                                    const std::string& layout = "") {
  Eigen::VectorXd w = numbers(v, size, what, true, layout);
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (w[i] < 0) {
      const Value& bad = v.is_list() ? v.as_list()[static_cast<std::size_t>(i)] : v;
      throw InputError(bad.where(), what + " must be >= 0, got " + to_display_string(bad));
    }
  return w;
}

// ---- includes and overrides ----------------------------------------------------------------------

/// Maps merge key by key (recursively); every other value of `top` replaces the one in `base`.
void merge_into(Value& base, const Value& top) {
  for (const auto& [k, v] : top.as_map()) {
    Value* existing = base.find(k);
    if (existing && existing->is_map() && v.is_map()) {
      merge_into(*existing, v);
      existing->set_where(v.where());
    } else {
      Value copy = v;
      copy.set_key_where(v.key_where());
      base.set(k, std::move(copy));
    }
  }
}

Value load_tree(const fs::path& file, int depth, std::vector<fs::path>& stack, const SourceLocation& included_at) {
  if (depth > kMaxIncludeDepth)
    throw InputError(included_at, "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " levels");
  const fs::path canonical = fs::weakly_canonical(file);
  if (std::find(stack.begin(), stack.end(), canonical) != stack.end()) {
    std::string chain;
    for (const auto& f : stack) chain += f.filename().string() + " -> ";
    throw InputError(included_at, "include cycle: " + chain + canonical.filename().string());
  }
  if (fs::is_directory(canonical))
    throw InputError(included_at, "'" + file.string() + "' is a directory, not a problem file");
  Value root = load_yaml_file(file);
  if (root.is_null()) throw InputError(SourceLocation{file.string(), 1, 1}, "the problem file is empty");
  if (!root.is_map())
    throw InputError(root.where(), "a problem file must be a map with keys 'osprey_problem', 'model', 'horizon', ...");
  check_keys(root, kTopKeys, "the problem");
  const Value* version = root.find("osprey_problem");
  if (!version) throw InputError(root.where(), "a problem file must start with 'osprey_problem: 1'");
  if (!version->is_int() || version->as_int() != 1)
    throw InputError(version->where(), "unsupported problem format version " + to_display_string(*version) +
                                           "; expected 'osprey_problem: 1'");
  const Value* include = root.find("include");
  if (!include) return root;
  fs::path target = require_string(*include, "'include'");
  if (target.is_relative()) target = canonical.parent_path() / target;
  if (!fs::exists(target)) throw InputError(include->where(), "included file '" + target.string() + "' does not exist");
  stack.push_back(canonical);
  Value base = load_tree(target, depth + 1, stack, include->where());
  stack.pop_back();
  base.erase("include");
  root.erase("include");
  merge_into(base, root);
  base.set_where(root.where());
  return base;
}

std::pair<std::vector<std::string>, std::string> split_override(const std::string& text, const SourceLocation& where) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(where,
                     "override '" + text + "' must be KEY=VALUE, e.g. horizon=100 or solver.plugin=gauss_newton");
  std::vector<std::string> path;
  const std::string key = text.substr(0, eq);
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    path.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (path.back().empty()) throw InputError(where, "override key '" + key + "' has an empty component");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return {path, text.substr(eq + 1)};
}

struct OverrideState {
  bool solver_params_set = false;
};

/// An element of a list by index or, for lists of maps, by their `name:`.
Value* list_element(Value& list, const std::string& key, const SourceLocation& where) {
  auto& items = list.as_list();
  if (!key.empty() && std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const std::size_t i = std::stoul(key);
    if (i >= items.size())
      throw InputError(where, "override index " + key + " is out of range: the list has " +
                                  std::to_string(items.size()) + " entries");
    return &items[i];
  }
  std::vector<std::string> names;
  for (Value& item : items)
    if (const Value* n = item.find("name"); n && n->is_string()) {
      if (n->as_string() == key) return &item;
      names.push_back(n->as_string());
    }
  throw InputError(where, "override names no list entry '" + key + "'" + text::did_you_mean(key, names) +
                              "; use an index or the entry's name");
}

void apply_override(Value& root, const std::vector<std::string>& path, Value value, const SourceLocation& where,
                    OverrideState& state) {
  value.set_where(where);
  value.set_key_where(where);
  if (path.size() == 1 && (path[0] == "dt" || path[0] == "duration")) root.erase(path[0] == "dt" ? "duration" : "dt");
  if (path[0] == "solver" && path.size() >= 2 && path[1] != "plugin") state.solver_params_set = true;
  Value* cursor = &root;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const bool last = i + 1 == path.size();
    // Nested plugin parameters may skip the 'params' level: solver.max_iterations.
    if (cursor->is_map() && cursor->find("plugin") && path[i] != "plugin" && path[i] != "params") {
      Value* params = cursor->find("params");
      if (!params || params->is_null()) {
        Value m = Value::make_map();
        m.set_where(where);
        params = &cursor->set("params", std::move(m));
      }
      cursor = params;
    }
    if (cursor->is_list()) {
      Value* element = list_element(*cursor, path[i], where);
      if (last)
        *element = std::move(value);
      else
        cursor = element;
      continue;
    }
    if (!cursor->is_map())
      throw InputError(where, "override path component '" + path[i] + "' does not name a map or list entry");
    if (last) {
      cursor->set(path[i], std::move(value));
      break;
    }
    Value* next = cursor->find(path[i]);
    if (!next || next->is_null()) {
      Value m = Value::make_map();
      m.set_where(where);
      m.set_key_where(where);
      next = &cursor->set(path[i], std::move(m));
    }
    cursor = next;
  }
}

// ---- interpretation --------------------------------------------------------------------------------

struct Builder {
  explicit Builder(const DynamicsModel& m) : model(m) {}
  const DynamicsModel& model;
  int n = 0;  ///< joints (floating-base models)
  int N = 0;
  double dt = 0.0;
  Eigen::VectorXd neutral;
  Eigen::VectorXd x0;
  std::string model_name;
  // Hover controls at x0, computed once on first use.
  bool hover_tried = false;
  Eigen::VectorXd hover;
  std::string hover_error;

  const Eigen::VectorXd& hover_at_x0(const SourceLocation& where) {
    if (!hover_tried) {
      hover_tried = true;
      try {
        hover = hover_controls(model, x0, dt);
      } catch (const InputError& e) {
        hover_error = e.what();
      }
    }
    if (hover.size() == 0) throw InputError(where, "'hover': " + hover_error);
    return hover;
  }

  /// A state written readably (floating base) or as x: [...]; missing parts from `neutral`.
  Eigen::VectorXd state(const Value& v, const std::string& what) const {
    Eigen::VectorXd x = neutral;
    if (v.is_null()) return x;
    require_map(v, what,
                "{position, quaternion, joints, angular_velocity, linear_velocity, joint_velocities} or {x: [...]}");
    check_keys(v, kStateKeys, what);
    if (const Value* flat = find_set(v, "x")) {
      if (v.as_map().size() > 1)
        throw InputError(flat->where(),
                         what + ": give either 'x' or the named parts (position, quaternion, ...), not both");
      x = numbers(*flat, model.nx(), what + ".x", false);
      if (model.floating_base()) {
        const double qn = x.segment<4>(3).norm();
        if (qn < 1e-9) throw InputError(flat->where(), what + ".x: the quaternion (entries 3..6) is zero");
        x.segment<4>(3) /= qn;
      }
      return x;
    }
    if (!model.floating_base()) {
      throw InputError(v.where(), what + ": model '" + model_name + "' has no floating base; give the state as x: [" +
                                      std::to_string(model.nx()) + " numbers]");
    }
    if (const Value* p = find_set(v, "position")) x.head<3>() = numbers(*p, 3, what + ".position", false, "x y z");
    if (const Value* q = find_set(v, "quaternion")) {
      Eigen::Vector4d quat = numbers(*q, 4, what + ".quaternion", false, "w x y z");
      if (quat.norm() < 1e-9) throw InputError(q->where(), what + ".quaternion (w x y z) is zero");
      x.segment<4>(3) = quat.normalized();
    }
    if (const Value* j = find_set(v, "joints")) {
      if (j->is_string()) {
        if (j->as_string() != "neutral")
          throw InputError(j->where(), what + ".joints must be a list of " + std::to_string(n) +
                                           " angles or 'neutral'" + text::did_you_mean(j->as_string(), {"neutral"}));
      } else {
        x.segment(7, n) = numbers(*j, n, what + ".joints", false);
      }
    }
    if (const Value* w = find_set(v, "angular_velocity"))
      x.segment<3>(7 + n) = numbers(*w, 3, what + ".angular_velocity", false, "body-fixed wx wy wz");
    if (const Value* nu = find_set(v, "linear_velocity"))
      x.segment<3>(10 + n) = numbers(*nu, 3, what + ".linear_velocity", false, "body-fixed vx vy vz");
    if (const Value* rd = find_set(v, "joint_velocities"))
      x.segment(13 + n, n) = numbers(*rd, n, what + ".joint_velocities", false);
    return x;
  }

  /// State weights (ndx, tangent order (omega, nu, r, ...)): one number, ndx numbers or a map of groups.
  Eigen::VectorXd state_weights(const Value& v, const std::string& what) const {
    const int ndx = model.ndx();
    if (!v.is_map())
      return nonnegative_numbers(v, ndx, what, "tangent order: orientation, position, joints, velocities");
    if (!model.floating_base())
      throw InputError(v.where(), what + ": model '" + model_name + "' has no floating base; give one number or " +
                                      std::to_string(ndx) + " numbers");
    check_keys(v, kStateWeightKeys, what);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(ndx);
    const auto group = [&](const char* key, int offset, int size) {
      if (const Value* g = find_set(v, key)) w.segment(offset, size) = nonnegative_numbers(*g, size, what + "." + key);
    };
    group("orientation", 0, 3);
    group("position", 3, 3);
    group("joints", 6, n);
    group("angular_velocity", 6 + n, 3);
    group("linear_velocity", 9 + n, 3);
    group("joint_velocities", 12 + n, n);
    return w;
  }

  Eigen::VectorXd control_weights(const Value& v, const std::string& what) const {
    const int nu = model.nu();
    if (!v.is_map()) return nonnegative_numbers(v, nu, what);
    if (!model.floating_base())
      throw InputError(v.where(), what + ": model '" + model_name + "' has no floating base; give one number or " +
                                      std::to_string(nu) + " numbers");
    check_keys(v, kControlWeightKeys, what);
    const int rotors = nu - n;
    Eigen::VectorXd w = Eigen::VectorXd::Zero(nu);
    if (const Value* g = find_set(v, "rotors")) w.head(rotors) = nonnegative_numbers(*g, rotors, what + ".rotors");
    if (const Value* g = find_set(v, "joint_torques")) w.tail(n) = nonnegative_numbers(*g, n, what + ".joint_torques");
    return w;
  }

  /// 'hover' or nu numbers.
  Eigen::VectorXd controls(const Value& v, const std::string& what) {
    if (v.is_string()) {
      if (v.as_string() != "hover")
        throw InputError(v.where(), what + " must be 'hover' or a list of " + std::to_string(model.nu()) + " numbers" +
                                        text::did_you_mean(v.as_string(), {"hover"}));
      return hover_at_x0(v.where());
    }
    return numbers(v, model.nu(), what, false, "rotor speeds squared, then joint torques");
  }

  int stage_at_time(const Value& v, const std::string& what) const {
    const double t = number(v, what);
    const double duration = N * dt;
    if (t < -1e-9 * duration || t > duration * (1 + 1e-9))
      throw InputError(v.where(), what + " = " + to_display_string(v) + " s is outside the horizon [0, " +
                                      std::to_string(duration) + "] s");
    return std::clamp(static_cast<int>(std::lround(t / dt)), 0, N);
  }

  int frame(const Value& v, const std::string& what) const {
    const std::string name = require_string(v, what);
    const int f = model.frame_index(name);
    if (f < 0)
      throw InputError(v.where(), what + ": the model has no frame '" + name + "'" +
                                      text::did_you_mean(name, model.frame_names()) +
                                      "; frames: " + text::quoted_list(model.frame_names()));
    return f;
  }
};

/// The stage range of a cost entry: `stages`, `at_time` or `times`, else the type's default.
std::pair<int, int> stage_range(const Value& c, const std::string& what, const std::string& type, const Builder& b) {
  const Value* stages = find_set(c, "stages");
  const Value* at_time = find_set(c, "at_time");
  const Value* times = find_set(c, "times");
  if ((stages ? 1 : 0) + (at_time ? 1 : 0) + (times ? 1 : 0) > 1)
    throw InputError(c.where(), what + ": give at most one of 'stages', 'at_time' and 'times'");
  const int N = b.N;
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
    const int k = integer(*stages, what + ".stages", 0, N);
    return {k, k};
  }
  if (!stages->is_list() || stages->as_list().size() != 2)
    throw InputError(stages->where(),
                     what + ".stages must be 'all', 'running', 'terminal', 'initial', K or [FIRST, LAST]");
  const int a = integer(stages->as_list()[0], what + ".stages[0]", 0, N);
  const int e = integer(stages->as_list()[1], what + ".stages[1]", 0, N);
  if (a > e) throw InputError(stages->where(), what + ".stages: FIRST is after LAST");
  return {a, e};
}

CostTerm parse_cost(const Value& c, std::size_t index, Builder& b, std::string& label) {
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
  if (const Value* name = find_set(c, "name")) label = require_string(*name, what + ".name");
  if (const Value* d = find_set(c, "description")) require_string(*d, what + ".description");
  const std::string w = what + " ('" + label + "')";

  double scale = 1.0;
  if (const Value* unit = find_set(c, "weight_unit")) {
    const std::string u = require_string(*unit, w + ".weight_unit");
    if (u == "per_second")
      scale = b.dt;
    else if (u != "per_stage")
      throw InputError(unit->where(), w + ".weight_unit '" + u + "' is not a unit" +
                                          text::did_you_mean(u, {"per_stage", "per_second"}) +
                                          "; expected 'per_stage' or 'per_second'");
  }
  const auto [first, last] = stage_range(c, w, type, b);
  if (type == "control" && first == b.N)
    throw InputError(c.where(), w + ": a control cost needs a stage before the terminal stage N = " +
                                    std::to_string(b.N) + " (the terminal stage has no control)");

  const auto scalar_weight = [&](const std::string& key, double fallback) {
    const Value* v = find_set(c, key);
    return scale * (v ? nonnegative(*v, w + "." + key) : fallback);
  };

  // The residual constructors' own checks carry no location: give them the cost entry's.
  const auto located = [&](const auto& make) {
    try {
      return make();
    } catch (const InputError& e) {
      throw InputError(c.where(), w + ": " + e.what());
    }
  };
  CostTerm term;
  term.first_stage = first;
  term.last_stage = last;
  if (type == "state") {
    const Eigen::VectorXd target = b.state(c.find("target") ? *c.find("target") : Value(), w + ".target");
    const Eigen::VectorXd weights = scale * b.state_weights(require_key(c, "weights", w), w + ".weights");
    term.residual = located([&] { return make_state_residual(b.model, target, weights); });
  } else if (type == "control") {
    const Value* t = find_set(c, "target");
    const Eigen::VectorXd target = t ? b.controls(*t, w + ".target") : b.hover_at_x0(c.where());
    const Eigen::VectorXd weights = scale * b.control_weights(require_key(c, "weights", w), w + ".weights");
    term.residual = located([&] { return make_control_residual(b.model, target, weights); });
  } else if (type == "frame_position") {
    // (tip_position entries arrive here as frame_position on the tip frame.)
    const int f = b.frame(require_key(c, "frame", w), w + ".frame");
    const Eigen::Vector3d target = numbers(require_key(c, "target", w), 3, w + ".target", false, "world x y z");
    const Eigen::Vector3d weights = scale * nonnegative_numbers(require_key(c, "weights", w), 3, w + ".weights");
    term.residual = located([&] { return make_frame_position_residual(b.model, f, target, weights); });
  } else if (type == "joint_limits") {
    if (!b.model.floating_base())
      throw InputError(c.where(), w + ": joint limits need a floating-base model with joints");
    const Eigen::VectorXd lower = numbers(require_key(c, "lower", w), b.n, w + ".lower", false);
    const Eigen::VectorXd upper = numbers(require_key(c, "upper", w), b.n, w + ".upper", false);
    for (int i = 0; i < b.n; ++i)
      if (lower[i] > upper[i])
        throw InputError(c.find("lower")->where(), w + ": joint " + std::to_string(i + 1) + " has lower limit " +
                                                       std::to_string(lower[i]) + " above its upper limit " +
                                                       std::to_string(upper[i]));
    const Value* m = find_set(c, "margin");
    const double margin = m ? nonnegative(*m, w + ".margin") : 0.0;
    const double weight = scalar_weight("weight", 1.0);
    term.residual = located([&] { return make_joint_limit_residual(b.model, lower, upper, margin, weight); });
  } else if (type == "ground_clearance") {
    std::vector<int> frames;
    if (const Value* fl = find_set(c, "frames")) {
      if (fl->is_string()) {
        frames.push_back(b.frame(*fl, w + ".frames"));
      } else {
        if (!fl->is_list() || fl->as_list().empty())
          throw InputError(fl->where(), w + ".frames must be a non-empty list of frame names");
        for (std::size_t i = 0; i < fl->as_list().size(); ++i)
          frames.push_back(b.frame(fl->as_list()[i], w + ".frames[" + std::to_string(i) + "]"));
      }
    } else {
      for (int i = 0; i < static_cast<int>(b.model.frame_names().size()); ++i) frames.push_back(i);
      if (frames.empty()) throw InputError(c.where(), w + ": the model has no frames to keep above the ground");
    }
    const double height = number(require_key(c, "height", w), w + ".height");
    const double weight = scalar_weight("weight", 1.0);
    term.residual = located([&] { return make_ground_clearance_residual(b.model, frames, height, weight); });
  } else if (type == "tilt") {
    if (!b.model.floating_base()) throw InputError(c.where(), w + ": a tilt limit needs a floating-base model");
    const Value* deg = find_set(c, "max_tilt_deg");
    const Value* rad = find_set(c, "max_tilt");
    if ((deg != nullptr) == (rad != nullptr))
      throw InputError(c.where(), w + ": give exactly one of 'max_tilt_deg' (degrees) and 'max_tilt' (radians)");
    const double angle =
        deg ? nonnegative(*deg, w + ".max_tilt_deg") * std::numbers::pi / 180.0 : nonnegative(*rad, w + ".max_tilt");
    if (angle > std::numbers::pi)
      throw InputError((deg ? deg : rad)->where(), w + ": the maximum tilt must be at most 180 degrees");
    const double weight = scalar_weight("weight", 1.0);
    term.residual = located([&] { return make_tilt_residual(b.model, angle, weight); });
  }
  return term;
}

}  // namespace

LoadedProblem load_problem(const fs::path& file, const std::vector<std::string>& overrides, Context& context) {
  if (!fs::exists(file)) throw InputError("problem file '" + file.string() + "' does not exist");
  std::vector<fs::path> stack;
  Value root = load_tree(file, 0, stack, SourceLocation{file.string(), 0, 0});

  // Overrides, applied to the tree; a changed solver plugin drops the file's solver params
  // (they belong to the other solver) unless an override sets some.
  std::string file_solver;
  if (const Value* s = root.find("solver"); s && s->is_map())
    if (const Value* p = s->find("plugin"); p && p->is_string()) file_solver = p->as_string();
  OverrideState ostate;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const SourceLocation where{"--set #" + std::to_string(i + 1) + " '" + overrides[i] + "'", 0, 0};
    auto [path, value_text] = split_override(overrides[i], where);
    apply_override(root, path, parse_yaml_scalar(value_text, where.file), where, ostate);
  }
  check_keys(root, kTopKeys, "the problem");

  LoadedProblem out;
  out.file = file;
  out.name = file.stem().string();
  if (const Value* v = find_set(root, "name")) out.name = require_string(*v, "'name'");
  if (const Value* v = find_set(root, "description")) require_string(*v, "'description'");

  // The model.
  const Value& model_spec =
      require_map(require_key(root, "model", "the problem"), "'model'", "{plugin: NAME, params: {...}}");
  check_keys(model_spec, kSpecKeys, "'model'");
  const std::string model_plugin = require_string(require_key(model_spec, "plugin", "'model'"), "'model.plugin'");
  out.model_context = context.child("model");
  out.model = context.plugins().create<DynamicsModel>(model_spec, *out.model_context);
  const DynamicsModel& model = *out.model;

  // Horizon and time.
  const int N = integer(require_key(root, "horizon", "the problem"), "'horizon'", 1, kMaxHorizon);
  const Value* duration = find_set(root, "duration");
  const Value* dt_value = find_set(root, "dt");
  if (duration && dt_value)
    throw InputError(dt_value->where(), "give either 'duration' (dt = duration / horizon) or 'dt', not both");
  if (!duration && !dt_value)
    throw InputError(root.where(), "the problem needs 'duration' (seconds) or 'dt' (seconds per stage)");
  const double dt = duration ? positive(*duration, "'duration'") / N : positive(*dt_value, "'dt'");

  Builder b(model);
  b.model_name = model_plugin;
  b.N = N;
  b.dt = dt;
  b.n = model.floating_base() ? model.nv() - 6 : 0;
  b.neutral.resize(model.nx());
  model.neutral(b.neutral);
  b.x0 = b.state(root.find("initial_state") ? *root.find("initial_state") : Value(), "initial_state");

  out.problem.model = out.model.get();
  out.problem.horizon = N;
  out.problem.dt = dt;
  out.problem.x0 = b.x0;
  out.duration_s = N * dt;

  // Tip frame.
  const Value* tip = find_set(root, "tip_frame");
  if (tip)
    out.tip_frame = b.frame(*tip, "'tip_frame'");
  else
    out.tip_frame = model.frame_index("gripper_tip");

  // Bounds and the initial guess.
  if (const Value* bounds = find_set(root, "bounds")) {
    require_map(*bounds, "'bounds'", "{u_min: [...], u_max: [...]}");
    check_keys(*bounds, kBoundsKeys, "'bounds'");
    if (const Value* lo = find_set(*bounds, "u_min"))
      out.problem.u_min = numbers(*lo, model.nu(), "bounds.u_min", false);
    if (const Value* hi = find_set(*bounds, "u_max"))
      out.problem.u_max = numbers(*hi, model.nu(), "bounds.u_max", false);
    const Eigen::VectorXd lo = out.problem.u_min.size() ? out.problem.u_min : model.u_min();
    const Eigen::VectorXd hi = out.problem.u_max.size() ? out.problem.u_max : model.u_max();
    for (int i = 0; i < model.nu(); ++i)
      if (lo[i] > hi[i])
        throw InputError(bounds->where(), "bounds: u_min[" + std::to_string(i) + "] = " + std::to_string(lo[i]) +
                                              " exceeds u_max[" + std::to_string(i) + "] = " + std::to_string(hi[i]));
  }
  if (const Value* guess = find_set(root, "u_guess")) {
    if (guess->is_string() && guess->as_string() == "midpoint")
      out.problem.u_guess.resize(0);
    else if (guess->is_string() && guess->as_string() != "hover")
      throw InputError(guess->where(), "'u_guess' must be 'hover', 'midpoint' or a list of " +
                                           std::to_string(model.nu()) + " numbers" +
                                           text::did_you_mean(guess->as_string(), {"hover", "midpoint"}));
    else
      out.problem.u_guess = b.controls(*guess, "'u_guess'");
  } else {
    // Default: hover where the model can hover at x0, else the bounds' midpoint.
    try {
      out.problem.u_guess = b.hover_at_x0(root.where());
    } catch (const InputError&) {
      out.problem.u_guess.resize(0);
    }
  }

  // Costs. tip_position terms use the tip frame.
  const Value& costs = require_key(root, "costs", "the problem");
  if (!costs.is_list() || costs.as_list().empty())
    throw InputError(costs.where(), "'costs' must be a non-empty list of {type, weights, ...}");
  std::set<std::string> names;
  for (std::size_t i = 0; i < costs.as_list().size(); ++i) {
    const Value& c = costs.as_list()[i];
    std::string label;
    CostTerm term;
    const Value* type = c.is_map() ? c.find("type") : nullptr;
    if (type && type->is_string() && type->as_string() == "tip_position") {
      // Same as frame_position on the tip frame.
      if (out.tip_frame < 0)
        throw InputError(c.where(),
                         "costs[" + std::to_string(i) +
                             "]: a tip_position cost needs 'tip_frame: NAME' (the model has no frame 'gripper_tip')");
      Value as_frame = c;
      as_frame.set("type", Value::from_string("frame_position"));
      Value frame_name = Value::from_string(model.frame_names()[static_cast<std::size_t>(out.tip_frame)]);
      frame_name.set_where(tip ? tip->where() : c.where());
      as_frame.set("frame", frame_name);
      check_keys(c, cost_keys("tip_position"), "costs[" + std::to_string(i) + "] (type tip_position)");
      // Keep the default stage range and label of tip_position.
      if (!find_set(c, "stages") && !find_set(c, "at_time") && !find_set(c, "times"))
        as_frame.set("stages", Value::from_string("terminal"));
      if (!find_set(c, "name")) as_frame.set("name", Value::from_string("tip_position"));
      term = parse_cost(as_frame, i, b, label);
    } else {
      term = parse_cost(c, i, b, label);
    }
    if (!names.insert(label).second) {
      if (find_set(c, "name")) throw InputError(c.find("name")->where(), "two costs are named '" + label + "'");
      label += "_" + std::to_string(i);  // unnamed costs of the same type: unique report labels
      names.insert(label);
    }
    out.problem.costs.push_back(std::move(term));
    out.cost_names.push_back(label);
  }
  out.hover_u = b.hover.size() ? b.hover : Eigen::VectorXd();
  if (!b.hover_tried) {
    try {
      out.hover_u = hover_controls(model, b.x0, dt);
    } catch (const InputError&) {
      out.hover_u.resize(0);
    }
  }

  // Solver and budget.
  Value solver = Value::make_map();
  solver.set("plugin", Value::from_string("stagewise_newton"));
  if (const Value* s = find_set(root, "solver")) {
    require_map(*s, "'solver'", "{plugin: NAME, params: {...}}");
    check_keys(*s, kSpecKeys, "'solver'");
    solver = *s;
    const std::string plugin = require_string(require_key(*s, "plugin", "'solver'"), "'solver.plugin'");
    if (!file_solver.empty() && plugin != file_solver && !ostate.solver_params_set) solver.erase("params");
    if (const Value* p = find_set(solver, "params")) require_map(*p, "'solver.params'", "{NAME: VALUE, ...}");
  }
  out.solver_spec = std::move(solver);
  if (const Value* budget = find_set(root, "budget")) {
    require_map(*budget, "'budget'", "{max_iterations: N, max_time_s: S}");
    check_keys(*budget, kBudgetKeys, "'budget'");
    if (const Value* it = find_set(*budget, "max_iterations"))
      out.budget.max_iterations = integer(*it, "budget.max_iterations", 0, 1000000000);
    if (const Value* t = find_set(*budget, "max_time_s")) out.budget.max_time_s = positive(*t, "budget.max_time_s");
  }

  // The evaluator's checks (stage ranges, bounds, sizes) as a last line.
  try {
    const ProblemEvaluator check(out.problem);
  } catch (const InputError& e) {
    throw InputError(SourceLocation{file.string(), 0, 0}, e.what());
  }
  return out;
}

}  // namespace osprey::ocp
