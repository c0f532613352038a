#include <algorithm>
#include <cmath>
#include <set>

#include "osprey/framework/graph.hpp"
#include "osprey/framework/text.hpp"
#include "osprey/framework/yaml_value.hpp"

namespace osprey {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kTopKeys = {"osprey",  "name",  "description", "seed",   "duration", "plugin_path",
                                           "include", "nodes", "connections", "record", "summary",  "deploy"};
const std::vector<std::string> kNodeKeys = {"name", "plugin", "rate", "log_level", "params", "doc"};
const std::vector<std::string> kConnectionKeys = {"from", "to", "depth", "qos", "replace"};
const std::vector<std::string> kDeployKeys = {"domain", "vehicle_id", "processes", "clock", "failsafe"};
const std::vector<std::string> kFailsafeKeys = {"timeout_s", "action",  "heartbeat_period_s",
                                                "node",      "command", "link_inputs"};
const std::vector<std::string> kIncludeKeys = {"file", "set"};
const std::vector<std::string> kNodeFieldOverrides = {"rate", "log_level", "plugin"};
// Rates outside this range are typos: periods must fit the nanosecond clock comfortably.
constexpr double kMinRateHz = 1e-3;
constexpr double kMaxRateHz = 1e9;
constexpr int kMaxIncludeDepth = 16;

const Value& require_key(const Value& map, const std::string& key, const std::string& what) {
  const Value* v = map.find(key);
  if (!v || v->is_null()) throw InputError(map.where(), what + " is missing required key '" + key + "'");
  return *v;
}

std::string require_string(const Value& v, const std::string& what) {
  if (!v.is_string()) throw InputError(v.where(), what + " must be a string, got " + Value::a_kind(v.kind()));
  return v.as_string();
}

PortRef parse_port_ref(const Value& v, const std::string& what) {
  const std::string s = require_string(v, what);
  const auto dot = s.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == s.size() || s.find('.', dot + 1) != std::string::npos)
    throw InputError(v.where(), what + " '" + s + "' must be NODE.PORT, e.g. estimator.state");
  return PortRef{s.substr(0, dot), s.substr(dot + 1)};
}

/// Splits "a.b.c=value" into {"a","b","c"} and the value text.
std::pair<std::vector<std::string>, std::string> split_override(const std::string& text, const SourceLocation& where) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(where, "override '" + text + "' must be KEY=VALUE, e.g. controller.kp=2.0");
  std::vector<std::string> path;
  std::string key = text.substr(0, eq);
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    path.push_back(key.substr(start, dot - start));
    if (path.back().empty()) throw InputError(where, "override key '" + key + "' has an empty component");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return {path, text.substr(eq + 1)};
}

class Parser {
 public:
  GraphSpec spec;

  void parse_file(const fs::path& file, int depth, std::vector<fs::path>& stack, const SourceLocation& included_at) {
    const fs::path canonical = fs::weakly_canonical(file);
    if (depth > kMaxIncludeDepth)
      throw InputError(included_at, "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " levels");
    if (std::find(stack.begin(), stack.end(), canonical) != stack.end()) {
      std::string chain;
      for (const auto& f : stack) chain += f.filename().string() + " -> ";
      throw InputError(included_at, "include cycle: " + chain + canonical.filename().string());
    }
    if (fs::is_directory(canonical))
      throw InputError(included_at, "'" + file.string() + "' is a directory, not a graph file");
    stack.push_back(canonical);
    const Value root = load_yaml_file(file);
    if (root.is_null()) throw InputError(SourceLocation{file.string(), 1, 1}, "the graph file is empty");
    if (!root.is_map())
      throw InputError(root.where(), "a graph file must be a map with keys 'nodes', 'connections', ...");
    check_keys(root, kTopKeys, "the graph");
    const fs::path dir = canonical.parent_path();

    if (const Value* v = root.find("osprey")) {
      if (!v->is_int() || v->as_int() != 1)
        throw InputError(v->where(), "unsupported graph format version; expected 'osprey: 1'");
    }
    if (const Value* inc = root.find("include")) {
      if (!inc->is_list()) throw InputError(inc->where(), "'include' must be a list of {file: PATH, set: {...}}");
      for (const Value& item : inc->as_list()) {
        Value entry = item;
        if (item.is_string()) {
          entry = Value::make_map();
          entry.set_where(item.where());
          entry.set("file", item);
        }
        if (!entry.is_map()) throw InputError(item.where(), "an include must be a path or {file: PATH, set: {...}}");
        check_keys(entry, kIncludeKeys, "an include");
        const Value& f = require_key(entry, "file", "an include");
        fs::path target = require_string(f, "include 'file'");
        if (target.is_relative()) target = dir / target;
        if (!fs::exists(target)) throw InputError(f.where(), "included file '" + target.string() + "' does not exist");
        parse_file(target, depth + 1, stack, f.where());
        if (const Value* set = entry.find("set")) {
          if (!set->is_map()) throw InputError(set->where(), "'set' must be a map of KEY: VALUE overrides");
          for (const auto& [k, v] : set->as_map())
            apply_override(split_override(k + "=", v.where()).first, v, v.where());
        }
      }
    }
    if (const Value* v = root.find("name")) spec.name = require_string(*v, "'name'");
    if (const Value* v = root.find("description")) require_string(*v, "'description'");
    if (const Value* v = root.find("seed")) {
      if (!v->is_int() || v->as_int() < 0) throw InputError(v->where(), "'seed' must be a non-negative integer");
      spec.seed = static_cast<std::uint64_t>(v->as_int());
    }
    if (const Value* v = root.find("duration")) spec.duration_s = positive_number(*v, "'duration'");
    if (const Value* v = root.find("plugin_path")) {
      const auto add = [&](const Value& e) {
        fs::path p = require_string(e, "a plugin_path entry");
        if (p.is_relative()) p = dir / p;
        if (!fs::is_directory(p))
          throw InputError(e.where(), "plugin_path entry '" + p.string() + "' is not a directory");
        spec.plugin_path.push_back(p);
      };
      if (v->is_list()) {
        for (const Value& e : v->as_list()) add(e);
      } else {
        add(*v);
      }
    }
    if (const Value* nodes = root.find("nodes")) {
      if (!nodes->is_list()) throw InputError(nodes->where(), "'nodes' must be a list of {name, plugin, rate, params}");
      for (const Value& n : nodes->as_list()) spec.nodes.push_back(parse_node(n));
    }
    if (const Value* conns = root.find("connections")) {
      if (!conns->is_list())
        throw InputError(conns->where(), "'connections' must be a list of {from: NODE.PORT, to: NODE.PORT}");
      for (const Value& c : conns->as_list()) {
        ConnectionSpec conn = parse_connection(c);
        // `replace: true`: this connection takes the place of an included one into the same input
        // (e.g. a node inserted between two nodes of an included graph).
        if (const Value* r = c.find("replace")) {
          if (!r->is_bool()) throw InputError(r->where(), "connection 'replace' must be true or false");
          if (r->as_bool()) {
            const auto before = spec.connections.size();
            std::erase_if(spec.connections, [&](const ConnectionSpec& e) { return e.to.str() == conn.to.str(); });
            if (spec.connections.size() == before)
              throw InputError(r->where(), "connection into " + conn.to.str() +
                                               " has 'replace: true' but no earlier connection goes into " +
                                               conn.to.str());
          }
        }
        spec.connections.push_back(std::move(conn));
      }
    }
    if (const Value* d = root.find("deploy")) spec.deploy = parse_deploy(*d);
    if (const Value* rec = root.find("record")) {
      if (rec->is_string() && rec->as_string() == "all") {
        spec.record_all = true;
      } else if (rec->is_list()) {
        for (const Value& r : rec->as_list()) spec.record.emplace_back(parse_port_ref(r, "a record entry"), r.where());
      } else {
        throw InputError(rec->where(), "'record' must be 'all' or a list of NODE.PORT outputs");
      }
    }
    if (const Value* sum = root.find("summary")) {
      if (!sum->is_map()) throw InputError(sum->where(), "'summary' must be a map {KEY: NODE.REPORT, ...}");
      for (const auto& [key, ref] : sum->as_map()) {
        if (!ref.is_string() || ref.as_string().find('.') == std::string::npos)
          throw InputError(ref.where(), "summary '" + key + "' must be NODE.REPORT (a node's report key), got " +
                                            to_display_string(ref));
        const std::string& r = ref.as_string();
        const auto dot = r.find('.');
        std::erase_if(spec.summary, [&](const auto& e) { return e.first == key; });  // an include's entry is replaced
        spec.summary.push_back({key, {PortRef{r.substr(0, dot), r.substr(dot + 1)}, ref.where()}});
      }
    }
    stack.pop_back();
  }

  static double positive_number(const Value& v, const std::string& what) {
    if (!v.is_number() || !(v.as_double() > 0) || !std::isfinite(v.as_double()))
      throw InputError(v.where(), what + " must be a positive finite number, got " + to_display_string(v));
    return v.as_double();
  }
  static double rate(const Value& v, const std::string& what) {
    const double r = positive_number(v, what);
    if (r < kMinRateHz || r > kMaxRateHz)
      throw InputError(v.where(), what + " = " + to_display_string(v) + " Hz is outside [0.001, 1e9] Hz");
    return r;
  }

  NodeSpec parse_node(const Value& n) {
    if (!n.is_map()) throw InputError(n.where(), "a node must be a map {name, plugin, rate, params}");
    check_keys(n, kNodeKeys, "a node");
    NodeSpec node;
    node.where = n.where();
    node.name = require_string(require_key(n, "name", "a node"), "a node's 'name'");
    if (node.name.empty() || node.name.find_first_of(". /=") != std::string::npos)
      throw InputError(n.find("name")->where(),
                       "node name '" + node.name + "' must be non-empty without '.', ' ', '/', '='");
    const Value& plugin = require_key(n, "plugin", "node '" + node.name + "'");
    node.plugin = require_string(plugin, "a node's 'plugin'");
    node.plugin_where = plugin.where();
    if (const Value* r = n.find("rate")) {
      node.rate_hz = rate(*r, "node '" + node.name + "' 'rate' (Hz)");
      node.rate_where = r->where();
    }
    if (const Value* l = n.find("log_level")) {
      node.log_level = require_string(*l, "'log_level'");
      node.log_level_where = l->where();
    }
    if (const Value* p = n.find("params")) {
      if (!p->is_null()) {
        if (!p->is_map()) throw InputError(p->where(), "node '" + node.name + "' 'params' must be a map");
        node.params = *p;
      } else {
        node.params.set_where(p->where());
      }
    } else {
      node.params.set_where(n.where());
    }
    return node;
  }

  static ConnectionSpec parse_connection(const Value& c) {
    if (!c.is_map()) throw InputError(c.where(), "a connection must be {from: NODE.PORT, to: NODE.PORT}");
    check_keys(c, kConnectionKeys, "a connection");
    ConnectionSpec conn;
    conn.where = c.where();
    const Value& from = require_key(c, "from", "a connection");
    const Value& to = require_key(c, "to", "a connection");
    conn.from = parse_port_ref(from, "'from'");
    conn.to = parse_port_ref(to, "'to'");
    conn.from_where = from.where();
    conn.to_where = to.where();
    if (const Value* d = c.find("depth")) {
      if (!d->is_int() || d->as_int() < 1 || d->as_int() > 100000)
        throw InputError(d->where(), "'depth' must be an integer in [1, 100000]");
      conn.depth = static_cast<std::size_t>(d->as_int());
    }
    conn.qos.history_depth = static_cast<std::int32_t>(conn.depth);
    if (const Value* q = c.find("qos")) {
      conn.qos = dds::parse_qos(*q, conn.qos);
    }
    return conn;
  }

  static DeploySpec parse_deploy(const Value& d) {
    if (!d.is_map())
      throw InputError(d.where(), "'deploy' must be a map {domain, vehicle_id, processes: {NAME: [NODE, ...]}}");
    check_keys(d, kDeployKeys, "'deploy'");
    DeploySpec deploy;
    deploy.where = d.where();
    if (const Value* v = d.find("domain")) {
      if (!v->is_int() || v->as_int() < 0 || v->as_int() > 230)
        throw InputError(v->where(), "deploy 'domain' must be a DDS domain id in [0, 230]");
      deploy.domain = static_cast<std::uint32_t>(v->as_int());
    }
    if (const Value* v = d.find("vehicle_id")) {
      deploy.vehicle_id = require_string(*v, "deploy 'vehicle_id'");
      if (deploy.vehicle_id.empty() ||
          deploy.vehicle_id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
              std::string::npos)
        throw InputError(v->where(), "deploy 'vehicle_id' '" + deploy.vehicle_id +
                                         "' must be letters, digits and '_' (it is part of DDS topic names)");
    }
    const Value& processes = require_key(d, "processes", "'deploy'");
    if (!processes.is_map() || processes.as_map().empty())
      throw InputError(processes.where(),
                       "deploy 'processes' must be a map {PROCESS: [NODE, ...]} with at least one process");
    for (const auto& [name, nodes] : processes.as_map()) {
      if (name.empty() || name.find_first_of(". /=") != std::string::npos)
        throw InputError(nodes.key_where(), "process name '" + name + "' must be non-empty without '.', ' ', '/', '='");
      if (!nodes.is_list()) throw InputError(nodes.where(), "process '" + name + "' must list its nodes: [NODE, ...]");
      std::vector<std::pair<std::string, SourceLocation>> list;
      for (const Value& n : nodes.as_list())
        list.emplace_back(require_string(n, "a node of process '" + name + "'"), n.where());
      deploy.processes.emplace_back(name, std::move(list));
    }
    if (const Value* v = d.find("clock")) deploy.clock = require_string(*v, "deploy 'clock'");
    if (const Value* f = d.find("failsafe")) {
      if (!f->is_map())
        throw InputError(
            f->where(),
            "deploy 'failsafe' must be a map {timeout_s, action: hold|land, heartbeat_period_s, node, command}");
      check_keys(*f, kFailsafeKeys, "deploy 'failsafe'");
      DeploySpec::Failsafe& fo = deploy.failsafe;
      fo.where = f->where();
      if (const Value* v = f->find("timeout_s")) fo.timeout_s = positive_number(*v, "deploy failsafe 'timeout_s'");
      if (const Value* v = f->find("heartbeat_period_s"))
        fo.heartbeat_period_s = positive_number(*v, "deploy failsafe 'heartbeat_period_s'");
      else
        fo.heartbeat_period_s = std::min(0.1, fo.timeout_s / 5.0);
      if (fo.heartbeat_period_s * 2.0 > fo.timeout_s)
        throw InputError(f->where(),
                         "deploy failsafe 'heartbeat_period_s' must be at most half of 'timeout_s' (one lost heartbeat "
                         "must not trip the failsafe)");
      if (const Value* v = f->find("action")) {
        fo.action = require_string(*v, "deploy failsafe 'action'");
        if (fo.action != "hold" && fo.action != "land")
          throw InputError(v->where(), "deploy failsafe 'action' must be hold or land, got '" + fo.action + "'" +
                                           text::did_you_mean(fo.action, {"hold", "land"}));
      }
      if (const Value* v = f->find("node")) fo.node = require_string(*v, "deploy failsafe 'node'");
      if (const Value* v = f->find("command")) fo.command = parse_port_ref(*v, "deploy failsafe 'command'");
      if (const Value* v = f->find("link_inputs")) {
        if (!v->is_list())
          throw InputError(v->where(), "deploy failsafe 'link_inputs' must be a list of inputs: [NODE.PORT, ...]");
        for (const Value& r : v->as_list())
          fo.link_inputs.push_back(parse_port_ref(r, "a deploy failsafe 'link_inputs' entry"));
      }
    }
    return deploy;
  }

  NodeSpec* find_node(const std::string& name) {
    for (auto& n : spec.nodes)
      if (n.name == name) return &n;
    return nullptr;
  }

  void apply_override(const std::vector<std::string>& path, Value value, const SourceLocation& where) {
    if (path.size() == 1) {
      const std::string& key = path[0];
      if (key == "seed") {
        if (!value.is_int() || value.as_int() < 0) throw InputError(where, "seed must be a non-negative integer");
        spec.seed = static_cast<std::uint64_t>(value.as_int());
      } else if (key == "duration") {
        spec.duration_s = positive_number(value, "duration");
      } else {
        throw InputError(where, "override '" + key + "' must be NODE.PARAM=VALUE, NODE.rate=HZ, seed=N or duration=S");
      }
      return;
    }
    NodeSpec* node = find_node(path[0]);
    if (!node) {
      std::vector<std::string> names;
      for (const auto& n : spec.nodes) names.push_back(n.name);
      throw InputError(where, "override names unknown node '" + path[0] + "'" + text::did_you_mean(path[0], names));
    }
    if (path.size() == 2 &&
        std::find(kNodeFieldOverrides.begin(), kNodeFieldOverrides.end(), path[1]) != kNodeFieldOverrides.end()) {
      if (path[1] == "rate") {
        node->rate_hz = rate(value, "rate");
        node->rate_where = where;
      } else if (path[1] == "plugin") {
        node->plugin = require_string(value, "plugin");
        node->plugin_where = where;
      } else {
        node->log_level = require_string(value, "log_level");
        node->log_level_where = where;
      }
      return;
    }
    Value* cursor = &node->params;
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      // Nested plugin parameters may be addressed without the 'params' level: nmpc.solver.max_iterations.
      if (cursor->find("plugin") && cursor->find("params") && path[i] != "params" && path[i] != "plugin")
        cursor = cursor->find("params");
      Value* next = cursor->find(path[i]);
      if (!next) {
        Value m = Value::make_map();
        m.set_where(where);
        next = &cursor->set(path[i], std::move(m));
      }
      if (!next->is_map()) throw InputError(where, "override path '" + path[i] + "' is not a map");
      cursor = next;
    }
    if (cursor->find("plugin") && cursor->find("params") && path.back() != "params" && path.back() != "plugin")
      cursor = cursor->find("params");
    value.set_where(where);
    cursor->set(path.back(), std::move(value));
  }
};

}  // namespace

GraphSpec parse_graph(const fs::path& file, const std::vector<std::string>& overrides) {
  if (!fs::exists(file)) throw InputError("graph file '" + file.string() + "' does not exist");
  Parser parser;
  parser.spec.file = fs::weakly_canonical(file);
  std::vector<fs::path> stack;
  parser.parse_file(file, 0, stack, SourceLocation{file.string(), 0, 0});
  if (parser.spec.name.empty()) parser.spec.name = file.stem().string();
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const SourceLocation where{"--set #" + std::to_string(i + 1) + " '" + overrides[i] + "'", 0, 0};
    auto [path, text] = split_override(overrides[i], where);
    Value v = parse_yaml_scalar(text, where.file);
    parser.apply_override(path, std::move(v), where);
  }
  // The failsafe node takes its timeout and action from the deploy section (one place for both),
  // and the nodes of link_inputs the timeout as link_timeout_s.
  if (const auto& d = parser.spec.deploy) {
    const auto set_param = [&](const std::string& node, const std::string& key, Value v) {
      if (NodeSpec* n = parser.find_node(node)) {
        if (!n->params.is_map()) n->params = Value::make_map();
        n->params.set(key, std::move(v));
      }
    };
    if (!d->failsafe.node.empty()) {
      set_param(d->failsafe.node, "timeout_s", Value::from_double(d->failsafe.timeout_s));
      set_param(d->failsafe.node, "action", Value::from_string(d->failsafe.action));
    }
    for (const PortRef& r : d->failsafe.link_inputs)
      set_param(r.node, "link_timeout_s", Value::from_double(d->failsafe.timeout_s));
  }
  return std::move(parser.spec);
}

}  // namespace osprey
