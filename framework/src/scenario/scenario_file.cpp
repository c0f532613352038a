// Scenario files (docs/scenarios.md), read through the YAML document layer.
#include <cstdio>
#include <limits>

#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/format.hpp"
#include "osprey/scenario/scenario.hpp"
#include "osprey/value.hpp"

namespace osprey::scenario {
namespace fs = std::filesystem;

namespace {

const yaml::Format kScenarioFormat{"scenario", "with keys 'osprey_scenario', 'variants', 'randomize', ..."};
const std::vector<std::string> kTopKeys = {"osprey_scenario", "name",      "runs", "seed",    "parallel", "duration",
                                           "variants",        "randomize", "set",  "metrics", "success"};

/// A scalar or a flow list as override text.
std::string override_text(const Value& v) {
  if (v.is_list()) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.as_list().size(); ++i) s += (i ? ", " : "") + override_text(v.as_list()[i]);
    return s + "]";
  }
  if (v.is_bool()) return v.as_bool() ? "true" : "false";
  if (v.is_number()) return override_number(v.as_double());
  if (v.is_string()) return v.as_string();
  throw InputError(v.where(), "expected a number, a string, a bool or a list of them");
}

std::vector<std::string> parse_sets(const Value& v, const std::string& what) {
  if (!v.is_map()) throw InputError(v.where(), what + " must be a map {KEY: VALUE} of graph overrides");
  std::vector<std::string> out;
  for (const auto& [k, e] : v.as_map()) out.push_back(k + "=" + override_text(e));
  return out;
}

std::vector<double> numbers(const Value& v, const std::string& what) {
  if (v.is_number()) return {yaml::require_number(v, what)};
  if (!v.is_list()) throw InputError(v.where(), what + " must be a number or a list of numbers");
  std::vector<double> out;
  for (const Value& e : v.as_list()) out.push_back(yaml::require_number(e, what + ": an entry"));
  return out;
}

Variant parse_variant(const Value& e, const fs::path& dir) {
  if (!e.is_map()) throw InputError(e.where(), "a variant must be a map {name, graph, set}");
  check_keys(e, {"name", "graph", "set"}, "a variant");
  Variant var;
  var.name = yaml::require_name(yaml::require_key(e, "name", "a variant"), "variant name");
  const Value& graph = yaml::require_key(e, "graph", "variant '" + var.name + "'");
  var.graph = fs::absolute(dir / yaml::require_string(graph, "variant '" + var.name + "' 'graph'"));
  if (!fs::exists(var.graph))
    throw InputError(graph.where(), "variant '" + var.name + "': no graph file " + var.graph.string());
  if (const Value* set = e.find("set")) var.sets = parse_sets(*set, "a variant's 'set'");
  return var;
}

Draw parse_draw(const std::string& key, const Value& spec) {
  if (!spec.is_map() || spec.as_map().size() != 1)
    throw InputError(spec.where(), "randomize '" + key + "': expected {uniform: [LO, HI]} or {normal: [MEAN, STD]}");
  const auto& [kind, range] = spec.as_map().front();
  if (kind != "uniform" && kind != "normal")
    throw InputError(spec.where(), "randomize '" + key + "': unknown distribution '" + kind + "' (uniform or normal)");
  if (!range.is_list() || range.as_list().size() != 2)
    throw InputError(range.where(), "randomize '" + key + "': expected two entries [" +
                                        (kind == "uniform" ? "LO, HI" : "MEAN, STD") + "]");
  // The key heads a column of results.csv: each component must be a name (NODE.PARAM.SUB).
  for (const std::string& part : yaml::split_key_path(key, spec.key_where()))
    yaml::check_name(part, "randomize key '" + limits::printable(key) + "': component", spec.key_where());
  Draw d;
  d.key = key;
  d.normal = kind == "normal";
  d.list = range.as_list()[0].is_list();
  d.a = numbers(range.as_list()[0], "randomize '" + key + "'");
  d.b = numbers(range.as_list()[1], "randomize '" + key + "'");
  if (d.a.size() != d.b.size())
    throw InputError(range.where(), "randomize '" + key + "': both entries need the same length");
  for (std::size_t i = 0; i < d.a.size(); ++i)
    if (d.normal ? d.b[i] < 0 : d.b[i] < d.a[i])
      throw InputError(range.where(), "randomize '" + key + "': " +
                                          (d.normal ? "the standard deviation must be >= 0" : "needs LO <= HI"));
  return d;
}

void parse_header(const Value& root, Scenario& s) {
  if (const Value* v = root.find("osprey_scenario"); v && !(v->is_int() && v->as_int() == 1))
    throw InputError(v->where(), "unsupported scenario format version; expected 'osprey_scenario: 1'");
  if (const Value* v = root.find("name")) s.name = yaml::require_name(*v, "scenario name");
  if (const Value* v = root.find("runs")) s.runs = static_cast<int>(yaml::require_integer(*v, "'runs'", 1, 100000));
  if (const Value* v = root.find("seed"))
    s.seed =
        static_cast<std::uint64_t>(yaml::require_integer(*v, "'seed'", 0, std::numeric_limits<std::int64_t>::max()));
  if (const Value* v = root.find("parallel"))
    s.parallel = static_cast<int>(yaml::require_integer(*v, "'parallel'", 0, 4096));
  if (const Value* v = root.find("duration")) s.duration = yaml::require_duration(*v, "'duration'");
  if (const Value* m = root.find("metrics")) {
    if (!m->is_list()) throw InputError(m->where(), "'metrics' must be a list of summary keys");
    s.metrics.clear();
    for (const Value& e : m->as_list()) s.metrics.push_back(yaml::require_name(e, "metric"));
  }
  if (const Value* v = root.find("success")) s.success_key = yaml::require_name(*v, "'success' key");
}

}  // namespace

std::string override_number(double v) { return format_significant(v, 9); }

Scenario load_scenario(const fs::path& file) {
  const Value root = yaml::load_document(file, kScenarioFormat);
  check_keys(root, kTopKeys, "the scenario");
  Scenario s;
  s.name = file.stem().string();
  parse_header(root, s);
  // The name is the default output folder, out/<name>: a path component, never '..' or a path.
  yaml::check_name(s.name, "scenario name (the file's stem; give 'name:')", root.where());
  const Value& variants = yaml::require_key(root, "variants", "the scenario");
  if (!variants.is_list() || variants.as_list().empty())
    throw InputError(variants.where(), "'variants' must be a non-empty list of {name, graph, set}");
  for (const Value& e : variants.as_list()) s.variants.push_back(parse_variant(e, file.parent_path()));
  if (const Value* r = root.find("randomize")) {
    if (!r->is_map())
      throw InputError(r->where(), "'randomize' must be a map {KEY: {uniform: [LO, HI]} | {normal: [MEAN, STD]}}");
    for (const auto& [key, spec] : r->as_map()) s.draws.push_back(parse_draw(key, spec));
  }
  if (const Value* set = root.find("set")) s.sets = parse_sets(*set, "'set'");
  return s;
}

}  // namespace osprey::scenario
