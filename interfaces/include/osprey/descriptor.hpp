// What a plugin says about itself: identity, family, interface, ABI and parameter/port schema.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/value.hpp"

namespace osprey {

/// The seven plugin families. Graph nodes are the families whose instances are Components;
/// dynamics models and solvers are algorithm plugins that a component takes as parameters.
enum class PluginFamily : std::uint32_t {
  DynamicsModel = 0,
  Solver = 1,
  Controller = 2,
  Estimator = 3,
  Vision = 4,
  HardwareDriver = 5,
  Component = 6,
};

inline constexpr std::string_view family_name(PluginFamily f) {
  switch (f) {
    case PluginFamily::DynamicsModel: return "dynamics_model";
    case PluginFamily::Solver: return "solver";
    case PluginFamily::Controller: return "controller";
    case PluginFamily::Estimator: return "estimator";
    case PluginFamily::Vision: return "vision";
    case PluginFamily::HardwareDriver: return "hardware_driver";
    case PluginFamily::Component: return "component";
  }
  return "unknown";
}

inline std::optional<PluginFamily> family_from_name(std::string_view name) {
  for (std::uint32_t i = 0; i <= 6; ++i) {
    const auto f = static_cast<PluginFamily>(i);
    if (family_name(f) == name) return f;
  }
  return std::nullopt;
}

/// True for the families whose instances run as graph nodes.
inline constexpr bool is_node_family(PluginFamily f) {
  return f != PluginFamily::DynamicsModel && f != PluginFamily::Solver;
}

/// Parameter types a schema may declare.
enum class ParamType : std::uint32_t {
  Bool,
  Int,
  Double,
  String,  ///< optionally restricted to `choices`
  Path,    ///< a file path; relative paths resolve against the directory of the file that set it
  DoubleList,
  StringList,
  Map,     ///< free-form map, validated by the plugin itself
  Plugin,  ///< nested algorithm plugin: {plugin: NAME, params: {...}} of family `plugin_family`
};

inline constexpr std::string_view param_type_name(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
    case ParamType::Path: return "path";
    case ParamType::DoubleList: return "list of double";
    case ParamType::StringList: return "list of string";
    case ParamType::Map: return "map";
    case ParamType::Plugin: return "plugin";
  }
  return "unknown";
}

/// One parameter in a plugin's schema. A parameter without a default is required.
struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  std::optional<Value> default_value;
  std::optional<double> min;                          ///< inclusive, for Int, Double and each DoubleList element
  std::optional<double> max;                          ///< inclusive
  std::vector<std::string> choices;                   ///< allowed values of a String
  std::optional<std::size_t> size;                    ///< exact length of a list, if fixed
  PluginFamily plugin_family = PluginFamily::Solver;  ///< for ParamType::Plugin
  std::string doc;

  bool required() const { return !default_value.has_value(); }

  // Builders, for readable schemas in plugins:  ParamSpec::real("kp", 2.0).range(0, 50).describe("...")
  static ParamSpec boolean(std::string name, std::optional<bool> def = std::nullopt) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Bool;
    if (def) s.default_value = Value::from_bool(*def);
    return s;
  }
  static ParamSpec integer(std::string name, std::optional<std::int64_t> def = std::nullopt) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Int;
    if (def) s.default_value = Value::from_int(*def);
    return s;
  }
  static ParamSpec real(std::string name, std::optional<double> def = std::nullopt) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Double;
    if (def) s.default_value = Value::from_double(*def);
    return s;
  }
  static ParamSpec string(std::string name, std::optional<std::string> def = std::nullopt) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::String;
    if (def) s.default_value = Value::from_string(std::move(*def));
    return s;
  }
  static ParamSpec path(std::string name, std::optional<std::string> def = std::nullopt) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Path;
    if (def) s.default_value = Value::from_string(std::move(*def));
    return s;
  }
  static ParamSpec reals(std::string name, std::optional<std::vector<double>> def = std::nullopt) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::DoubleList;
    if (def) s.default_value = Value::from_doubles(*def);
    return s;
  }
  static ParamSpec strings(std::string name, std::optional<std::vector<std::string>> def = std::nullopt) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::StringList;
    if (def) {
      Value v = Value::make_list();
      for (auto& e : *def) v.push_back(Value::from_string(e));
      s.default_value = std::move(v);
    }
    return s;
  }
  static ParamSpec map(std::string name, bool required = false) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Map;
    if (!required) s.default_value = Value::make_map();
    return s;
  }
  /// A nested algorithm plugin. `default_plugin` empty means required.
  static ParamSpec plugin(std::string name, PluginFamily family, std::string default_plugin = {}) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Plugin;
    s.plugin_family = family;
    if (!default_plugin.empty()) {
      Value v = Value::make_map();
      v.set("plugin", Value::from_string(std::move(default_plugin)));
      v.set("params", Value::make_map());
      s.default_value = std::move(v);
    }
    return s;
  }
  ParamSpec& range(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  ParamSpec& at_least(double lo) {
    min = lo;
    return *this;
  }
  ParamSpec& one_of(std::vector<std::string> allowed) {
    choices = std::move(allowed);
    return *this;
  }
  ParamSpec& length(std::size_t n) {
    size = n;
    return *this;
  }
  ParamSpec& describe(std::string text) {
    doc = std::move(text);
    return *this;
  }
};

enum class PortDirection : std::uint32_t { Input, Output };

/// A port as declared in the descriptor, so graphs can be validated without creating anything.
struct PortSpec {
  std::string name;
  PortDirection direction = PortDirection::Input;
  std::string type;       ///< message type name, e.g. "osprey.msg.Scalar"
  bool required = false;  ///< inputs only: a graph must connect it
  std::string doc;
};

/// A key a component adds to the run's reports (Context::report): a graph's `summary:` may name
/// it (`osprey check` refuses an undeclared one), and reporting an undeclared key is a broken
/// invariant.
struct ReportSpec {
  std::string name;
  std::string doc;
};

/// The descriptor every plugin exports. The loader checks abi_version, family, interface name and
/// interface version before it creates anything.
struct PluginDescriptor {
  std::string name;     ///< plugin name as used in graphs; the library is libosprey_<name>.so
  std::string version;  ///< the plugin's own version, semver
  PluginFamily family = PluginFamily::Component;
  std::string interface_name;
  std::uint32_t interface_version = 0;
  std::uint32_t abi_version = 0;
  std::string description;
  double default_rate_hz = 0.0;  ///< nodes only: used when the graph gives no rate; 0 = required
  std::vector<ParamSpec> params;
  /// Nodes: filled in by the loader from the member ports of a freshly created instance (the
  /// ports are declared once, as members; a plugin leaves this empty).
  std::vector<PortSpec> ports;
  std::vector<ReportSpec> reports;  ///< nodes: every key the component reports

  const ParamSpec* find_param(std::string_view n) const {
    for (const auto& p : params)
      if (p.name == n) return &p;
    return nullptr;
  }
  const PortSpec* find_port(std::string_view n) const {
    for (const auto& p : ports)
      if (p.name == n) return &p;
    return nullptr;
  }
  const ReportSpec* find_report(std::string_view n) const {
    for (const auto& r : reports)
      if (r.name == n) return &r;
    return nullptr;
  }
};

}  // namespace osprey
