#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <set>

#include "osprey/framework/dds/codec.hpp"
#include "osprey/framework/dds/topic_name.hpp"
#include "osprey/framework/graph.hpp"
#include "osprey/framework/plugin_loader.hpp"
#include "osprey/framework/text.hpp"
#include "osprey/framework/yaml_value.hpp"
#include "osprey/message.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/vector.hpp"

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
  for (const auto& [key, v] : value.as_map()) {
    if (std::find(names.begin(), names.end(), key) == names.end())
      errors.push_back((v.key_where().known() ? v.key_where() : owner_where).str() + ": unknown parameter '" + key +
                       "' for " + owner + text::did_you_mean(key, names) + "; expected one of " +
                       text::quoted_list(names));
  }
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
    const Value& v = *given;
    const std::string at = where_of(v, owner_where) + ": parameter '" + s.name + "' of " + owner;
    const auto type_error = [&](const std::string& expected) {
      errors.push_back(at + " must be " + expected + ", got " + to_display_string(v));
    };
    Value result = v;
    switch (s.type) {
      case ParamType::Bool:
        if (!v.is_bool()) type_error("true or false");
        break;
      case ParamType::Int:
        if (!v.is_int())
          type_error("an integer");
        else if (!in_range(s, static_cast<double>(v.as_int())))
          errors.push_back(at + " = " + to_display_string(v) + " is out of range " + range_text(s));
        break;
      case ParamType::Double:
        if (!v.is_number() || !std::isfinite(v.as_double())) {
          type_error("a finite number");
        } else {
          result = Value::from_double(v.as_double());
          result.set_where(v.where());
          if (!in_range(s, v.as_double()))
            errors.push_back(at + " = " + to_display_string(v) + " is out of range " + range_text(s));
        }
        break;
      case ParamType::String:
        if (!v.is_string()) {
          type_error("a string");
        } else if (!s.choices.empty() &&
                   std::find(s.choices.begin(), s.choices.end(), v.as_string()) == s.choices.end()) {
          errors.push_back(at + " = '" + v.as_string() + "' is not allowed" +
                           text::did_you_mean(v.as_string(), s.choices) + "; expected one of " +
                           text::quoted_list(s.choices));
        }
        break;
      case ParamType::Path:
        if (!v.is_string()) {
          type_error("a file path");
        } else {
          fs::path p = v.as_string();
          if (p.is_relative() && v.where().known() && v.where().line > 0)
            p = fs::path(v.where().file).parent_path() / p;
          std::error_code ec;
          if (!fs::exists(p, ec)) {
            errors.push_back(at + ": file '" + p.string() + "' does not exist");
          } else {
            result = Value::from_string(fs::weakly_canonical(p, ec).string());
            result.set_where(v.where());
          }
        }
        break;
      case ParamType::DoubleList:
        if (!v.is_list()) {
          type_error("a list of numbers");
        } else {
          Value list = Value::make_list();
          list.set_where(v.where());
          for (std::size_t i = 0; i < v.as_list().size(); ++i) {
            const Value& e = v.as_list()[i];
            if (!e.is_number()) {
              errors.push_back(at + ": element " + std::to_string(i) + " must be a number, got " +
                               to_display_string(e));
            } else {
              if (!in_range(s, e.as_double()))
                errors.push_back(at + ": element " + std::to_string(i) + " = " + to_display_string(e) +
                                 " is out of range " + range_text(s));
              Value d = Value::from_double(e.as_double());
              d.set_where(e.where());
              list.push_back(std::move(d));
            }
          }
          if (s.size && v.as_list().size() != *s.size)
            errors.push_back(at + " must have " + std::to_string(*s.size) + " elements, got " +
                             std::to_string(v.as_list().size()));
          result = std::move(list);
        }
        break;
      case ParamType::StringList:
        if (!v.is_list()) {
          type_error("a list of strings");
        } else {
          for (const Value& e : v.as_list())
            if (!e.is_string()) errors.push_back(at + ": every element must be a string, got " + to_display_string(e));
          if (s.size && v.as_list().size() != *s.size)
            errors.push_back(at + " must have " + std::to_string(*s.size) + " elements, got " +
                             std::to_string(v.as_list().size()));
        }
        break;
      case ParamType::Map:
        if (!v.is_map()) type_error("a map");
        break;
      case ParamType::Plugin: {
        const std::string family(family_name(s.plugin_family));
        const std::string shape = "{plugin: NAME, params: {...}} naming a " + family + " plugin";
        if (!v.is_map() || !v.find("plugin") || !v.find("plugin")->is_string()) {
          type_error(shape);
          break;
        }
        bool shape_ok = true;
        for (const auto& [k, e] : v.as_map())
          if (k != "plugin" && k != "params") {
            errors.push_back((e.key_where().known() ? e.key_where() : owner_where).str() + ": unknown key '" + k +
                             "' in nested plugin '" + s.name + "' of " + owner + "; expected 'plugin' and 'params'");
            shape_ok = false;
          }
        const Value& name_value = *v.find("plugin");
        const std::string& name = name_value.as_string();
        const LoadedPlugin* plugin = nullptr;
        try {
          plugin = &loader.load(name);
        } catch (const InputError& e) {
          errors.push_back(where_of(name_value, owner_where) + ": " + e.what());
          break;
        }
        if (plugin->descriptor->family != s.plugin_family) {
          errors.push_back(where_of(name_value, owner_where) + ": parameter '" + s.name + "' of " + owner +
                           " needs a " + family + " plugin, but '" + name + "' is a " +
                           std::string(family_name(plugin->descriptor->family)));
          break;
        }
        Value nested_params = Value::make_map();
        if (const Value* p = v.find("params"); p && !p->is_null()) nested_params = *p;
        nested_params.set_where(v.find("params") ? v.find("params")->where() : v.where());
        Value filled =
            validate_params(nested_params, plugin->descriptor->params, owner + "'s " + s.name + " ('" + name + "')",
                            v.where().known() ? v.where() : owner_where, loader, errors);
        if (!shape_ok) break;
        result = Value::make_map();
        result.set_where(v.where());
        result.set("plugin", name_value);
        result.set("params", std::move(filled));
        break;
      }
    }
    out.set(s.name, std::move(result));
  }
  return out;
}

ValidatedGraph validate_graph(GraphSpec spec, PluginLoader& loader) {
  ValidatedGraph g;
  g.spec = std::move(spec);
  std::vector<std::string> errors;
  std::map<std::string, int> index;
  std::vector<std::string> node_names;

  for (const NodeSpec& n : g.spec.nodes) {
    if (index.count(n.name)) {
      errors.push_back(n.where.str() + ": duplicate node name '" + n.name + "' (first defined at " +
                       g.spec.nodes[static_cast<std::size_t>(index[n.name])].where.str() + ")");
      continue;
    }
    index[n.name] = static_cast<int>(g.nodes.size());
    node_names.push_back(n.name);
    ResolvedNode r;
    r.spec = &n;
    g.nodes.push_back(std::move(r));
  }
  for (ResolvedNode& r : g.nodes) {
    const NodeSpec& n = *r.spec;
    try {
      r.plugin = &loader.load(n.plugin);
    } catch (const InputError& e) {
      errors.push_back(n.plugin_where.str() + ": node '" + n.name + "': " + e.what());
      continue;
    }
    const PluginDescriptor& d = *r.plugin->descriptor;
    if (!is_node_family(d.family)) {
      errors.push_back(n.plugin_where.str() + ": plugin '" + n.plugin + "' is a " + std::string(family_name(d.family)) +
                       " (an algorithm, not a graph node); give it to a component as a parameter, e.g. "
                       "solver: {plugin: " +
                       n.plugin + ", params: {...}}");
      r.plugin = nullptr;
      continue;
    }
    const double rate = n.rate_hz.value_or(d.default_rate_hz);
    if (rate <= 0) {
      errors.push_back(n.where.str() + ": node '" + n.name + "' needs a 'rate' in Hz (plugin '" + n.plugin +
                       "' has no default rate)");
    } else {
      r.rate_hz = rate;
      r.period = static_cast<Time>(std::llround(1e9 / rate));
      if (r.period <= 0) errors.push_back(n.rate_where.str() + ": rate of node '" + n.name + "' is too high");
    }
    if (!n.log_level.empty()) {
      static const std::vector<std::string> levels = {"trace", "debug", "info", "warn", "error", "off"};
      if (std::find(levels.begin(), levels.end(), n.log_level) == levels.end())
        errors.push_back((n.log_level_where.known() ? n.log_level_where : n.where).str() + ": node '" + n.name +
                         "' log_level '" + n.log_level + "' is not a level" + text::did_you_mean(n.log_level, levels) +
                         "; expected one of " + text::quoted_list(levels));
    }
    r.params = validate_params(n.params, d.params, "node '" + n.name + "' (plugin '" + n.plugin + "')",
                               n.params.where().known() ? n.params.where() : n.where, loader, errors);
  }

  // Connections: ports exist, directions and types match, one writer per input.
  std::map<std::string, const ConnectionSpec*> writer_of;
  std::vector<std::vector<int>> successors(g.nodes.size());
  const auto port_of = [&](const PortRef& ref, PortDirection dir, const SourceLocation& where, int& node_index,
                           const std::string& role) -> const PortSpec* {
    auto it = index.find(ref.node);
    if (it == index.end()) {
      errors.push_back(where.str() + ": unknown node '" + ref.node + "' in '" + ref.str() + "'" +
                       text::did_you_mean(ref.node, node_names));
      return nullptr;
    }
    node_index = it->second;
    const ResolvedNode& r = g.nodes[static_cast<std::size_t>(node_index)];
    if (!r.plugin) return nullptr;  // already reported
    const PluginDescriptor& d = *r.plugin->descriptor;
    std::vector<std::string> same_direction;
    for (const auto& p : d.ports)
      if (p.direction == dir) same_direction.push_back(p.name);
    const PortSpec* p = d.find_port(ref.port);
    const char* dir_name = dir == PortDirection::Output ? "output" : "input";
    if (!p) {
      errors.push_back(where.str() + ": node '" + ref.node + "' (plugin '" + d.name + "') has no " + dir_name +
                       " port '" + ref.port + "'" + text::did_you_mean(ref.port, same_direction) + "; its " + dir_name +
                       "s are " + text::quoted_list(same_direction));
      return nullptr;
    }
    if (p->direction != dir) {
      errors.push_back(where.str() + ": '" + ref.str() + "' is an " +
                       (dir == PortDirection::Output ? std::string("input") : std::string("output")) + " port, but " +
                       role + " must be an " + dir_name +
                       (same_direction.empty() ? ""
                                               : "; " + std::string(dir_name) + "s of '" + ref.node + "' are " +
                                                     text::quoted_list(same_direction)));
      return nullptr;
    }
    return p;
  };
  std::vector<std::string> connection_types(g.spec.connections.size());
  for (const ConnectionSpec& c : g.spec.connections) {
    int from_index = -1, to_index = -1;
    const PortSpec* out = port_of(c.from, PortDirection::Output, c.from_where.known() ? c.from_where : c.where,
                                  from_index, "a connection's 'from'");
    const PortSpec* in =
        port_of(c.to, PortDirection::Input, c.to_where.known() ? c.to_where : c.where, to_index, "a connection's 'to'");
    if (!out || !in) continue;
    if (out->type != in->type) {
      errors.push_back(c.where.str() + ": port type mismatch: " + c.from.str() + " writes " + out->type + " but " +
                       c.to.str() + " expects " + in->type);
      continue;
    }
    const std::string key = c.to.str();
    if (auto it = writer_of.find(key); it != writer_of.end()) {
      errors.push_back((c.to_where.known() ? c.to_where : c.where).str() + ": input " + key +
                       " already has a writer (" + it->second->from.str() + ", connected at " +
                       it->second->where.str() + "); an input takes exactly one writer");
      continue;
    }
    writer_of[key] = &c;
    successors[static_cast<std::size_t>(from_index)].push_back(to_index);
    connection_types[static_cast<std::size_t>(&c - g.spec.connections.data())] = out->type;
  }
  std::set<std::string> external;
  for (const PortRef& ref : g.spec.external_inputs) external.insert(ref.str());

  // Deployment: every node in exactly one process; every connection between processes carries a
  // type with an IDL type (docs/dds.md).
  if (g.spec.deploy) {
    const DeploySpec& d = *g.spec.deploy;
    std::map<std::string, SourceLocation> assigned_at;
    for (const auto& [process, members] : d.processes) {
      for (const auto& [node, where] : members) {
        if (!index.count(node)) {
          errors.push_back(where.str() + ": process '" + process + "' names unknown node '" + node + "'" +
                           text::did_you_mean(node, node_names));
        } else if (auto it = g.process_of.find(node); it != g.process_of.end()) {
          errors.push_back(where.str() + ": node '" + node + "' is in two processes ('" + it->second + "' at " +
                           assigned_at[node].str() + ", and '" + process + "'); a node runs in exactly one");
        } else {
          g.process_of[node] = process;
          assigned_at[node] = where;
        }
      }
    }
    std::vector<std::string> unassigned;
    for (const std::string& n : node_names)
      if (!g.process_of.count(n)) unassigned.push_back(n);
    if (!unassigned.empty())
      errors.push_back(d.where.str() + ": deploy assigns no process to node(s) " + text::quoted_list(unassigned) +
                       "; list every node under one of the processes");
    std::vector<std::string> process_names;
    for (const auto& [process, members] : d.processes) process_names.push_back(process);
    if (!d.clock.empty() && std::find(process_names.begin(), process_names.end(), d.clock) == process_names.end())
      errors.push_back(d.where.str() + ": deploy 'clock' names unknown process '" + d.clock + "'" +
                       text::did_you_mean(d.clock, process_names));
    // The inputs the deployment feeds itself: heartbeats (msg::Scalar), resume commands (msg::MissionCommand).
    const auto scalar_input = [&](const PortRef& ref, const std::string& role) {
      if (!index.count(ref.node)) {
        errors.push_back(d.failsafe.where.str() + ": deploy failsafe " + role + " names unknown node '" + ref.node +
                         "'" + text::did_you_mean(ref.node, node_names));
        return;
      }
      int node_index = -1;
      const PortSpec* p = port_of(ref, PortDirection::Input, d.failsafe.where, node_index, "deploy failsafe " + role);
      const std::string_view type = role == "'command'" ? msg::MissionCommand::kTypeName : msg::Scalar::kTypeName;
      if (p && p->type != type)
        errors.push_back(d.failsafe.where.str() + ": deploy failsafe " + role + " " + ref.str() + " takes " + p->type +
                         "; it must be an input of type " + std::string(type));
    };
    if (!d.failsafe.node.empty()) scalar_input(PortRef{d.failsafe.node, "link"}, "'node'");
    if (d.failsafe.command) scalar_input(*d.failsafe.command, "'command'");
    for (const PortRef& r : d.failsafe.link_inputs) scalar_input(r, "'link_inputs'");
    for (std::size_t i = 0; i < g.spec.connections.size(); ++i) {
      const ConnectionSpec& c = g.spec.connections[i];
      auto from = g.process_of.find(c.from.node), to = g.process_of.find(c.to.node);
      if (from == g.process_of.end() || to == g.process_of.end() || from->second == to->second) continue;
      const std::string& type = connection_types[i];
      if (type.empty()) continue;  // already reported
      if (!dds::find_codec(type)) {
        errors.push_back(c.where.str() + ": connection " + c.from.str() + " -> " + c.to.str() +
                         " crosses processes ('" + from->second + "' -> '" + to->second + "') but its message type " +
                         type +
                         " has no IDL type, so it cannot go over DDS; keep both nodes in one process or add an IDL "
                         "type (interfaces/idl/osprey/, docs/dds.md)");
        continue;
      }
      g.bridges.push_back(Bridge{c, type, dds::connection_topic(g.spec.name, d.vehicle_id, c.from.node, c.from.port),
                                 from->second, to->second});
    }
  }
  for (const ResolvedNode& r : g.nodes) {
    if (!r.plugin) continue;
    for (const PortSpec& p : r.plugin->descriptor->ports)
      if (p.direction == PortDirection::Input && p.required && !writer_of.count(r.spec->name + "." + p.name) &&
          !external.count(r.spec->name + "." + p.name))
        errors.push_back(r.spec->where.str() + ": required input '" + r.spec->name + "." + p.name + "' (" + p.type +
                         ") is not connected" + (p.doc.empty() ? "" : ": " + p.doc));
  }
  // Recorded outputs.
  if (g.spec.record_all) {
    for (const ResolvedNode& r : g.nodes)
      if (r.plugin)
        for (const PortSpec& p : r.plugin->descriptor->ports)
          if (p.direction == PortDirection::Output) g.recorded.push_back(PortRef{r.spec->name, p.name});
  } else {
    for (const auto& [ref, where] : g.spec.record) {
      int idx = -1;
      if (port_of(ref, PortDirection::Output, where, idx, "a record entry")) g.recorded.push_back(ref);
    }
  }

  // Summary entries name existing nodes (report keys are known only at run time).
  for (const auto& [key, entry] : g.spec.summary) {
    const auto& [ref, where] = entry;
    if (!index.count(ref.node))
      errors.push_back(where.str() + ": summary '" + key + "' names unknown node '" + ref.node + "'" +
                       text::did_you_mean(ref.node, node_names));
  }

  if (!errors.empty()) {
    std::string message = errors.size() == 1 ? errors[0] : std::to_string(errors.size()) + " errors:\n";
    if (errors.size() > 1)
      for (const auto& e : errors) message += "  " + e + "\n";
    if (!message.empty() && message.back() == '\n') message.pop_back();
    throw InputError(message);
  }

  // Step order: topological over connections (writers before readers), ties and cycles broken by
  // declaration order. Within one instant this lets data flow from sensors to actuators.
  const std::size_t n = g.nodes.size();
  std::vector<int> indegree(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int s : successors[i])
      if (static_cast<std::size_t>(s) != i) ++indegree[static_cast<std::size_t>(s)];
  std::vector<bool> done(n, false);
  std::priority_queue<int, std::vector<int>, std::greater<>> ready;
  for (std::size_t i = 0; i < n; ++i)
    if (indegree[i] == 0) ready.push(static_cast<int>(i));
  while (g.step_order.size() < n) {
    if (ready.empty()) {  // a cycle: release its first-declared node
      for (std::size_t i = 0; i < n; ++i)
        if (!done[i]) {
          indegree[i] = 0;
          ready.push(static_cast<int>(i));
          break;
        }
    }
    const int i = ready.top();
    ready.pop();
    if (done[static_cast<std::size_t>(i)]) continue;
    done[static_cast<std::size_t>(i)] = true;
    g.nodes[static_cast<std::size_t>(i)].order = static_cast<int>(g.step_order.size());
    g.step_order.push_back(i);
    for (int s : successors[static_cast<std::size_t>(i)])
      if (!done[static_cast<std::size_t>(s)] && --indegree[static_cast<std::size_t>(s)] == 0) ready.push(s);
  }
  return g;
}

std::vector<std::string> bridge_peers(const ValidatedGraph& g, const std::string& node) {
  std::set<std::string> peers;
  for (const Bridge& b : g.bridges) {
    if (b.connection.from.node == node) peers.insert(b.to_process);
    if (b.connection.to.node == node) peers.insert(b.from_process);
  }
  return {peers.begin(), peers.end()};
}

GraphSpec process_spec(const ValidatedGraph& g, const std::string& process) {
  if (!g.spec.deploy) throw InputError(g.spec.file.string() + ": --process needs a 'deploy:' section in the graph");
  std::vector<std::string> names;
  for (const auto& [name, nodes] : g.spec.deploy->processes) names.push_back(name);
  if (std::find(names.begin(), names.end(), process) == names.end())
    throw InputError(g.spec.file.string() + ": the deployment has no process '" + process + "'" +
                     text::did_you_mean(process, names) + "; its processes are " + text::quoted_list(names));
  const auto local = [&](const std::string& node) {
    auto it = g.process_of.find(node);
    return it != g.process_of.end() && it->second == process;
  };
  GraphSpec s = g.spec;
  std::erase_if(s.nodes, [&](const NodeSpec& n) { return !local(n.name); });
  std::erase_if(s.connections, [&](const ConnectionSpec& c) { return !local(c.from.node) || !local(c.to.node); });
  std::erase_if(s.record, [&](const auto& r) { return !local(r.first.node); });
  std::erase_if(s.summary, [&](const auto& e) { return !local(e.second.first.node); });
  for (const Bridge& b : g.bridges)
    if (b.to_process == process) s.external_inputs.push_back(b.connection.to);
  // The process's own deploy section names only its nodes, so that validation passes.
  for (auto& [name, nodes] : s.deploy->processes)
    if (name != process) nodes.clear();
  if (!local(s.deploy->failsafe.node)) s.deploy->failsafe.node.clear();
  if (s.deploy->failsafe.command && !local(s.deploy->failsafe.command->node)) s.deploy->failsafe.command.reset();
  std::erase_if(s.deploy->failsafe.link_inputs, [&](const PortRef& r) { return !local(r.node); });
  return s;
}

std::string graph_to_dot(const ValidatedGraph& g) {
  std::string out =
      "digraph \"" + g.spec.name + "\" {\n  rankdir=LR;\n  node [shape=record, fontname=\"Helvetica\"];\n";
  for (const ResolvedNode& r : g.nodes) {
    const PluginDescriptor& d = *r.plugin->descriptor;
    std::string inputs, outputs;
    for (const auto& p : d.ports) {
      std::string& side = p.direction == PortDirection::Input ? inputs : outputs;
      side += (side.empty() ? "" : "|") + std::string("<") + p.name + "> " + p.name;
    }
    out += "  \"" + r.spec->name + "\" [label=\"{{" + inputs + "}|" + r.spec->name + "\\n(" + d.name + ", " +
           std::string(family_name(d.family)) + ", " +
           to_display_string(Value::from_double(1e9 / static_cast<double>(r.period))) + " Hz)|{" + outputs + "}}\"];\n";
  }
  for (const ConnectionSpec& c : g.spec.connections) {
    std::string type;
    for (const ResolvedNode& r : g.nodes)
      if (r.spec->name == c.from.node)
        if (const PortSpec* p = r.plugin->descriptor->find_port(c.from.port)) type = p->type;
    out += "  \"" + c.from.node + "\":\"" + c.from.port + "\" -> \"" + c.to.node + "\":\"" + c.to.port +
           "\" [label=\"" + type + "\"];\n";
  }
  out += "}\n";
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
