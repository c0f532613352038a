// Parameters against a plugin's schema (validate_params), and the host's nested-plugin factory
// that uses it (create_validated_plugin).
#include <algorithm>
#include <cmath>

#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/text.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/message.hpp"
#include "param_checks.hpp"

namespace osprey {
namespace fs = std::filesystem;

namespace {

std::string number_text(double x) {
  std::string out;
  append_number(out, x);
  return out;
}

std::string range_text(const ParamSpec& s) {
  if (s.min && s.max) return "[" + number_text(*s.min) + ", " + number_text(*s.max) + "]";
  if (s.min) return ">= " + number_text(*s.min);
  if (s.max) return "<= " + number_text(*s.max);
  return "";
}

bool in_range(const ParamSpec& s, double x) {
  return std::isfinite(x) && (!s.min || x >= *s.min) && (!s.max || x <= *s.max);
}

std::string where_of(const Value& v, const SourceLocation& fallback) {
  return (v.where().known() ? v.where() : fallback).str();
}

/// One given (or defaulted) parameter value against its spec.
struct ParamCheck {
  const ParamSpec& s;
  const Value& v;
  const std::string& owner;
  const SourceLocation& owner_where;
  PluginLoader& loader;
  std::vector<std::string>& errors;
  std::string at;  ///< "FILE:LINE:COL: parameter 'NAME' of OWNER"

  void error(const std::string& what) { errors.push_back(at + what); }
  void type_error(const std::string& expected) { error(" must be " + expected + ", got " + to_display_string(v)); }
  void size_check() {
    if (s.size && v.as_list().size() != *s.size)
      error(" must have " + std::to_string(*s.size) + " elements, got " + std::to_string(v.as_list().size()));
  }
};

Value with_where(Value value, const SourceLocation& where) {
  value.set_where(where);
  return value;
}

Value check_number(ParamCheck& c) {
  if (c.s.type == ParamType::Int) {
    if (!c.v.is_int())
      c.type_error("an integer");
    else if (!in_range(c.s, static_cast<double>(c.v.as_int())))
      c.error(" = " + to_display_string(c.v) + " is out of range " + range_text(c.s));
    return c.v;
  }
  if (!c.v.is_number() || !std::isfinite(c.v.as_double())) {
    c.type_error("a finite number");
    return c.v;
  }
  if (!in_range(c.s, c.v.as_double())) c.error(" = " + to_display_string(c.v) + " is out of range " + range_text(c.s));
  return with_where(Value::from_double(c.v.as_double()), c.v.where());
}

Value check_string(ParamCheck& c) {
  if (!c.v.is_string()) {
    c.type_error("a string");
  } else if (!c.s.choices.empty() &&
             std::find(c.s.choices.begin(), c.s.choices.end(), c.v.as_string()) == c.s.choices.end()) {
    c.error(" = '" + c.v.as_string() + "' is not allowed" + text::did_you_mean(c.v.as_string(), c.s.choices) +
            "; expected one of " + text::quoted_list(c.s.choices));
  }
  return c.v;
}

/// A relative path resolves against the directory of the file that set it.
Value check_path(ParamCheck& c) {
  if (!c.v.is_string()) {
    c.type_error("a file path");
    return c.v;
  }
  fs::path p = c.v.as_string();
  if (p.is_relative() && c.v.where().known() && c.v.where().line > 0) p = fs::path(c.v.where().file).parent_path() / p;
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    c.error(": file '" + p.string() + "' does not exist");
    return c.v;
  }
  return with_where(Value::from_string(fs::weakly_canonical(p, ec).string()), c.v.where());
}

Value check_double_list(ParamCheck& c) {
  if (!c.v.is_list()) {
    c.type_error("a list of numbers");
    return c.v;
  }
  Value list = Value::make_list();
  list.set_where(c.v.where());
  for (std::size_t i = 0; i < c.v.as_list().size(); ++i) {
    const Value& e = c.v.as_list()[i];
    if (!e.is_number()) {
      c.error(": element " + std::to_string(i) + " must be a number, got " + to_display_string(e));
      continue;
    }
    if (!in_range(c.s, e.as_double()))
      c.error(": element " + std::to_string(i) + " = " + to_display_string(e) + " is out of range " + range_text(c.s));
    list.push_back(with_where(Value::from_double(e.as_double()), e.where()));
  }
  c.size_check();
  return list;
}

Value check_string_list(ParamCheck& c) {
  if (!c.v.is_list()) {
    c.type_error("a list of strings");
    return c.v;
  }
  for (const Value& e : c.v.as_list())
    if (!e.is_string()) c.error(": every element must be a string, got " + to_display_string(e));
  c.size_check();
  return c.v;
}

/// {plugin: NAME, params: {...}} naming a plugin of the spec's family; its params validated too.
Value check_plugin(ParamCheck& c) {
  const std::string family(family_name(c.s.plugin_family));
  if (!c.v.is_map() || !c.v.find("plugin") || !c.v.find("plugin")->is_string()) {
    c.type_error("{plugin: NAME, params: {...}} naming a " + family + " plugin");
    return c.v;
  }
  bool shape_ok = true;
  for (const auto& [k, e] : c.v.as_map())
    if (k != "plugin" && k != "params") {
      c.errors.push_back((e.key_where().known() ? e.key_where() : c.owner_where).str() + ": unknown key '" + k +
                         "' in nested plugin '" + c.s.name + "' of " + c.owner + "; expected 'plugin' and 'params'");
      shape_ok = false;
    }
  const Value& name_value = *c.v.find("plugin");
  const std::string& name = name_value.as_string();
  const LoadedPlugin* plugin = nullptr;
  try {
    plugin = &c.loader.load(name);
  } catch (const InputError& e) {
    c.errors.push_back(where_of(name_value, c.owner_where) + ": " + e.what());
    return c.v;
  }
  if (plugin->descriptor->family != c.s.plugin_family) {
    c.errors.push_back(where_of(name_value, c.owner_where) + ": parameter '" + c.s.name + "' of " + c.owner +
                       " needs a " + family + " plugin, but '" + name + "' is a " +
                       std::string(family_name(plugin->descriptor->family)));
    return c.v;
  }
  Value nested_params = Value::make_map();
  if (const Value* p = c.v.find("params"); p && !p->is_null()) nested_params = *p;
  nested_params.set_where(c.v.find("params") ? c.v.find("params")->where() : c.v.where());
  Value filled =
      validate_params(nested_params, plugin->descriptor->params, c.owner + "'s " + c.s.name + " ('" + name + "')",
                      c.v.where().known() ? c.v.where() : c.owner_where, c.loader, c.errors);
  if (!shape_ok) return c.v;
  Value result = Value::make_map();
  result.set_where(c.v.where());
  result.set("plugin", name_value);
  result.set("params", std::move(filled));
  return result;
}

Value check_param(ParamCheck& c) {
  switch (c.s.type) {
    case ParamType::Bool:
      if (!c.v.is_bool()) c.type_error("true or false");
      return c.v;
    case ParamType::Int:
    case ParamType::Double: return check_number(c);
    case ParamType::String: return check_string(c);
    case ParamType::Path: return check_path(c);
    case ParamType::DoubleList: return check_double_list(c);
    case ParamType::StringList: return check_string_list(c);
    case ParamType::Map:
      if (!c.v.is_map()) c.type_error("a map");
      return c.v;
    case ParamType::VectorList: return detail::check_vector_list(c.s, c.v, c.at, c.errors);
    case ParamType::Plugin: return check_plugin(c);
  }
  return c.v;
}

void check_unknown_keys(const Value& value, const std::vector<std::string>& names, const std::string& owner,
                        const SourceLocation& owner_where, std::vector<std::string>& errors) {
  for (const auto& [key, v] : value.as_map()) {
    if (std::find(names.begin(), names.end(), key) == names.end())
      errors.push_back((v.key_where().known() ? v.key_where() : owner_where).str() + ": unknown parameter '" + key +
                       "' for " + owner + text::did_you_mean(key, names) + "; expected one of " +
                       text::quoted_list(names));
  }
}

}  // namespace

Value validate_params(const Value& value, const std::vector<ParamSpec>& schema, const std::string& owner,
                      const SourceLocation& owner_where, PluginLoader& loader, std::vector<std::string>& errors) {
  Value out = Value::make_map();
  out.set_where(value.where().known() ? value.where() : owner_where);
  std::vector<std::string> names;
  for (const auto& s : schema) names.push_back(s.name);
  if (!value.is_map()) {
    errors.push_back(where_of(value, owner_where) + ": parameters of " + owner + " must be a map");
    return out;
  }
  check_unknown_keys(value, names, owner, owner_where, errors);
  for (const ParamSpec& s : schema) {
    const Value* given = value.find(s.name);
    if (!given || given->is_null()) {
      if (s.required()) {
        errors.push_back(owner_where.str() + ": " + owner + " is missing required parameter '" + s.name + "' (" +
                         std::string(param_type_name(s.type)) + (s.doc.empty() ? "" : ": " + s.doc) + ")");
        continue;
      }
      given = &*s.default_value;
    }
    ParamCheck c{s,
                 *given,
                 owner,
                 owner_where,
                 loader,
                 errors,
                 where_of(*given, owner_where) + ": parameter '" + s.name + "' of " + owner};
    Value checked = check_param(c);
    detail::check_multiples(s, *given, c.at, errors);
    out.set(s.name, std::move(checked));
  }
  return out;
}

RawPluginObject create_validated_plugin(PluginLoader& loader, const Value& spec, std::string_view interface_name,
                                        std::uint32_t interface_version, std::list<Value>& store) {
  const Value* name = spec.is_map() ? spec.find("plugin") : nullptr;
  if (!name || !name->is_string()) throw InputError(spec.where(), "expected {plugin: NAME, params: {...}}");
  const LoadedPlugin& plugin = loader.load(name->as_string());
  std::vector<std::string> errors;
  const Value* given = spec.find("params");
  Value params = validate_params(given && !given->is_null() ? *given : Value::make_map(), plugin.descriptor->params,
                                 "plugin '" + name->as_string() + "'", spec.where(), loader, errors);
  if (!errors.empty()) {
    std::string message = errors.front();
    for (std::size_t i = 1; i < errors.size(); ++i) message += "\n" + errors[i];
    throw InputError(message);
  }
  RawPluginObject raw = loader.create(name->as_string(), interface_name, interface_version);
  store.push_back(std::move(params));
  raw.params = &store.back();
  return raw;
}

}  // namespace osprey
