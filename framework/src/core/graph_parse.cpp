#include <algorithm>

#include "osprey/core/graph.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/core/text.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"

namespace osprey {
namespace fs = std::filesystem;

namespace {

using yaml::require_bool;
using yaml::require_integer;
using yaml::require_key;
using yaml::require_positive;
using yaml::require_string;

const std::vector<std::string> kTopKeys = {"osprey",      "name",    "description", "seed",        "duration",
                                           "plugin_path", "include", "nodes",       "connections", "record",
                                           "summary",     "deploy",  "faults"};
const std::vector<std::string> kNodeKeys = {"name", "plugin", "rate", "log_level", "params", "doc"};
const std::vector<std::string> kConnectionKeys = {"from", "to", "depth", "qos", "replace"};
const std::vector<std::string> kDeployKeys = {"domain", "vehicle_id", "processes", "clock", "failsafe", "security"};
const std::vector<std::string> kSecurityKeys = {"dir", "protection"};
const std::vector<std::string> kFailsafeKeys = {"timeout_s", "action",  "heartbeat_period_s",
                                                "node",      "command", "link_inputs"};
const std::vector<std::string> kIncludeKeys = {"file", "set"};
const std::vector<std::string> kRecordKeys = {"topics", "format", "compression"};
// Rates outside this range are typos: periods must fit the nanosecond clock comfortably.
constexpr double kMinRateHz = 1e-3;
constexpr double kMaxRateHz = 1e9;

const yaml::Format kGraphFormat{"graph", "with keys 'nodes', 'connections', ..."};

PortRef parse_port_ref(const Value& v, const std::string& what) {
  const std::string s = require_string(v, what);
  const auto dot = s.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == s.size() || s.find('.', dot + 1) != std::string::npos)
    throw InputError(v.where(), what + " '" + limits::printable(s) + "' must be NODE.PORT, e.g. estimator.state");
  PortRef ref{s.substr(0, dot), s.substr(dot + 1)};
  yaml::check_name(ref.node, what + ": node", v.where());
  yaml::check_name(ref.port, what + ": port", v.where());
  return ref;
}

double rate(const Value& v, const std::string& what) {
  const double r = require_positive(v, what);
  if (r < kMinRateHz || r > kMaxRateHz)
    throw InputError(v.where(), what + " = " + to_display_string(v) + " Hz is outside [0.001, 1e9] Hz");
  return r;
}

std::uint64_t seed(const Value& v, const std::string& what) {
  if (!v.is_int() || v.as_int() < 0) throw InputError(v.where(), what + " must be a non-negative integer");
  return static_cast<std::uint64_t>(v.as_int());
}

NodeSpec parse_node(const Value& n) {
  if (!n.is_map()) throw InputError(n.where(), "a node must be a map {name, plugin, rate, params}");
  check_keys(n, kNodeKeys, "a node");
  NodeSpec node;
  node.where = n.where();
  node.name = yaml::require_name(require_key(n, "name", "a node"), "node name");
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
  const Value* p = n.find("params");
  if (p && !p->is_null()) {
    if (!p->is_map()) throw InputError(p->where(), "node '" + node.name + "' 'params' must be a map");
    node.params = *p;
  } else {
    node.params.set_where(p ? p->where() : n.where());
  }
  return node;
}

ConnectionSpec parse_connection(const Value& c) {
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
  if (const Value* d = c.find("depth"))
    conn.depth = static_cast<std::size_t>(require_integer(*d, "'depth'", 1, 100000));
  conn.qos.history_depth = static_cast<std::int32_t>(conn.depth);
  if (const Value* q = c.find("qos")) conn.qos = dds::parse_qos(*q, conn.qos);
  return conn;
}

DeploySpec::Failsafe parse_failsafe(const Value& f) {
  if (!f.is_map())
    throw InputError(
        f.where(), "deploy 'failsafe' must be a map {timeout_s, action: hold|land, heartbeat_period_s, node, command}");
  check_keys(f, kFailsafeKeys, "deploy 'failsafe'");
  DeploySpec::Failsafe fo;
  fo.where = f.where();
  if (const Value* v = f.find("timeout_s")) fo.timeout_s = require_positive(*v, "deploy failsafe 'timeout_s'");
  if (const Value* v = f.find("heartbeat_period_s"))
    fo.heartbeat_period_s = require_positive(*v, "deploy failsafe 'heartbeat_period_s'");
  else
    fo.heartbeat_period_s = std::min(0.1, fo.timeout_s / 5.0);
  if (fo.heartbeat_period_s * 2.0 > fo.timeout_s)
    throw InputError(f.where(),
                     "deploy failsafe 'heartbeat_period_s' must be at most half of 'timeout_s' (one lost heartbeat "
                     "must not trip the failsafe)");
  if (const Value* v = f.find("action")) {
    fo.action = require_string(*v, "deploy failsafe 'action'");
    if (fo.action != "hold" && fo.action != "land")
      throw InputError(v->where(), "deploy failsafe 'action' must be hold or land, got '" + fo.action + "'" +
                                       text::did_you_mean(fo.action, {"hold", "land"}));
  }
  if (const Value* v = f.find("node")) fo.node = require_string(*v, "deploy failsafe 'node'");
  if (const Value* v = f.find("command")) fo.command = parse_port_ref(*v, "deploy failsafe 'command'");
  if (const Value* v = f.find("link_inputs")) {
    if (!v->is_list())
      throw InputError(v->where(), "deploy failsafe 'link_inputs' must be a list of inputs: [NODE.PORT, ...]");
    for (const Value& r : v->as_list())
      fo.link_inputs.push_back(parse_port_ref(r, "a deploy failsafe 'link_inputs' entry"));
  }
  return fo;
}

/// deploy `security: {dir, protection}` (docs/security.md); the files are checked by `osprey check`.
DeploySpec::Security parse_security(const Value& v, const DeploySpec& deploy) {
  if (!v.is_map()) throw InputError(v.where(), "deploy 'security' must be a map {dir: PATH, protection: encrypt|sign}");
  check_keys(v, kSecurityKeys, "deploy 'security'");
  DeploySpec::Security sec;
  sec.where = v.where();
  const Value& dir = require_key(v, "dir", "deploy 'security'");
  const fs::path p = require_string(dir, "deploy security 'dir'");
  if (p.empty()) throw InputError(dir.where(), "deploy security 'dir' must name the directory of the security files");
  sec.dir = (p.is_absolute() ? p : fs::path(dir.where().file).parent_path() / p).lexically_normal();
  if (const Value* k = v.find("protection")) {
    sec.protection = require_string(*k, "deploy security 'protection'");
    if (sec.protection != "encrypt" && sec.protection != "sign")
      throw InputError(k->where(), "deploy security 'protection' must be encrypt or sign, got '" + sec.protection +
                                       "'" + text::did_you_mean(sec.protection, {"encrypt", "sign"}));
  }
  for (const auto& [name, nodes] : deploy.processes)
    if (name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
      throw InputError(v.where(), "with deploy 'security', process name '" + name +
                                      "' must be letters, digits, '_' and '-' (it names the process's identity files)");
  return sec;
}

std::string vehicle_id(const Value& v) {
  const std::string id = require_string(v, "deploy 'vehicle_id'");
  if (id.empty() ||
      id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos)
    throw InputError(
        v.where(), "deploy 'vehicle_id' '" + id + "' must be letters, digits and '_' (it is part of DDS topic names)");
  return id;
}

DeploySpec parse_deploy(const Value& d) {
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
  if (const Value* v = d.find("vehicle_id")) deploy.vehicle_id = vehicle_id(*v);
  const Value& processes = require_key(d, "processes", "'deploy'");
  if (!processes.is_map() || processes.as_map().empty())
    throw InputError(processes.where(),
                     "deploy 'processes' must be a map {PROCESS: [NODE, ...]} with at least one process");
  for (const auto& [name, nodes] : processes.as_map()) {
    yaml::check_name(name, "process name", nodes.key_where());
    if (!nodes.is_list()) throw InputError(nodes.where(), "process '" + name + "' must list its nodes: [NODE, ...]");
    std::vector<std::pair<std::string, SourceLocation>> list;
    for (const Value& n : nodes.as_list())
      list.emplace_back(require_string(n, "a node of process '" + name + "'"), n.where());
    deploy.processes.emplace_back(name, std::move(list));
  }
  if (const Value* v = d.find("clock")) deploy.clock = require_string(*v, "deploy 'clock'");
  if (const Value* f = d.find("failsafe")) deploy.failsafe = parse_failsafe(*f);
  if (const Value* v = d.find("security")) deploy.security = parse_security(*v, deploy);
  return deploy;
}

class Parser {
 public:
  GraphSpec spec;

  void parse_file(const fs::path& file, const SourceLocation& included_at) {
    const Value root = includes_.enter(file, included_at);
    check_keys(root, kTopKeys, "the graph");
    if (const Value* v = root.find("osprey")) {
      if (!v->is_int() || v->as_int() != 1)
        throw InputError(v->where(), "unsupported graph format version; expected 'osprey: 1'");
    }
    if (const Value* inc = root.find("include")) parse_includes(*inc);
    parse_header(root);
    if (const Value* nodes = root.find("nodes")) {
      if (!nodes->is_list()) throw InputError(nodes->where(), "'nodes' must be a list of {name, plugin, rate, params}");
      for (const Value& n : nodes->as_list()) spec.nodes.push_back(parse_node(n));
    }
    if (const Value* conns = root.find("connections")) parse_connections(*conns);
    if (const Value* d = root.find("deploy")) spec.deploy = parse_deploy(*d);
    if (const Value* rec = root.find("record")) parse_record(*rec);
    if (const Value* sum = root.find("summary")) parse_summary(*sum);
    if (const Value* f = root.find("faults")) parse_faults(*f, false);
    includes_.leave();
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
        value.set_where(where);
        spec.seed = seed(value, "seed");
      } else if (key == "duration") {
        spec.duration_s = yaml::require_duration(value, "duration");
      } else if (key == "faults") {
        value.set_where(where);
        parse_faults(value, true);
      } else {
        throw InputError(
            where, "override '" + key + "' must be NODE.PARAM=VALUE, NODE.rate=HZ, seed=N, duration=S or faults=[...]");
      }
      return;
    }
    NodeSpec* node = find_node(path[0]);
    if (!node && path[0] == "record" && path.size() == 2 && (path[1] == "format" || path[1] == "compression")) {
      value.set_where(where);
      if (path[1] == "format")
        record_format(value);
      else
        record_compression(value);
      return;
    }
    if (!node) {
      std::vector<std::string> names;
      for (const auto& n : spec.nodes) names.push_back(n.name);
      throw InputError(where, "override names unknown node '" + path[0] + "'" + text::did_you_mean(path[0], names));
    }
    if (path.size() == 2 && path[1] == "rate") {
      node->rate_hz = rate(value, "rate");
      node->rate_where = where;
    } else if (path.size() == 2 && path[1] == "plugin") {
      node->plugin = require_string(value, "plugin");
      node->plugin_where = where;
    } else if (path.size() == 2 && path[1] == "log_level") {
      node->log_level = require_string(value, "log_level");
      node->log_level_where = where;
    } else {
      yaml::set_at_path(node->params, std::vector<std::string>(path.begin() + 1, path.end()), std::move(value), where);
    }
  }

 private:
  yaml::IncludeStack includes_{kGraphFormat};

  void parse_includes(const Value& inc) {
    if (!inc.is_list()) throw InputError(inc.where(), "'include' must be a list of {file: PATH, set: {...}}");
    for (const Value& item : inc.as_list()) {
      Value entry = item;
      if (item.is_string()) {
        entry = Value::make_map();
        entry.set_where(item.where());
        entry.set("file", item);
      }
      if (!entry.is_map()) throw InputError(item.where(), "an include must be a path or {file: PATH, set: {...}}");
      check_keys(entry, kIncludeKeys, "an include");
      const Value& f = require_key(entry, "file", "an include");
      parse_file(includes_.resolve(f, "include 'file'"), f.where());
      if (const Value* set = entry.find("set")) {
        if (!set->is_map()) throw InputError(set->where(), "'set' must be a map of KEY: VALUE overrides");
        for (const auto& [k, v] : set->as_map()) apply_override(yaml::split_key_path(k, v.where()), v, v.where());
      }
    }
  }

  void parse_header(const Value& root) {
    if (const Value* v = root.find("name")) spec.name = yaml::require_name(*v, "graph name");
    if (const Value* v = root.find("description")) require_string(*v, "'description'");
    if (const Value* v = root.find("seed")) spec.seed = seed(*v, "'seed'");
    if (const Value* v = root.find("duration")) spec.duration_s = yaml::require_duration(*v, "'duration'");
    if (const Value* v = root.find("plugin_path")) {
      const auto add = [&](const Value& e) {
        fs::path p = includes_.resolve(e, "a plugin_path entry");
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
  }

  void parse_connections(const Value& conns) {
    if (!conns.is_list())
      throw InputError(conns.where(), "'connections' must be a list of {from: NODE.PORT, to: NODE.PORT}");
    for (const Value& c : conns.as_list()) {
      ConnectionSpec conn = parse_connection(c);
      // `replace: true`: this connection takes the place of an included one into the same input
      // (e.g. a node inserted between two nodes of an included graph).
      if (const Value* r = c.find("replace"); r && require_bool(*r, "connection 'replace'")) {
        const auto before = spec.connections.size();
        std::erase_if(spec.connections, [&](const ConnectionSpec& e) { return e.to.str() == conn.to.str(); });
        if (spec.connections.size() == before)
          throw InputError(r->where(), "connection into " + conn.to.str() +
                                           " has 'replace: true' but no earlier connection goes into " + conn.to.str());
      }
      spec.connections.push_back(std::move(conn));
    }
  }

  void record_format(const Value& v) {
    const std::string f = v.is_string() ? v.as_string() : std::string();
    if (f != "csv" && f != "mcap" && f != "both")
      throw InputError(v.where(), "'record.format' must be csv, mcap or both" +
                                      (v.is_string() ? ", not '" + f + "'" : std::string()));
    spec.record_format = f;
  }
  void record_compression(const Value& v) {
    const std::string c = v.is_string() ? v.as_string() : std::string();
    if (c != "zstd" && c != "lz4" && c != "none")
      throw InputError(v.where(), "'record.compression' must be zstd, lz4 or none (MCAP chunk compression)" +
                                      (v.is_string() ? ", not '" + c + "'" : std::string()));
    spec.record_compression = c;
  }

  void parse_record(const Value& rec) {
    if (rec.is_map()) {
      check_keys(rec, kRecordKeys, "'record'");
      if (const Value* f = rec.find("format")) record_format(*f);
      if (const Value* c = rec.find("compression")) record_compression(*c);
      if (const Value* t = rec.find("topics")) {
        if (t->is_map()) throw InputError(t->where(), "'record.topics' must be 'all' or a list of NODE.PORT outputs");
        parse_record(*t);
      }
      return;
    }
    if (rec.is_string() && rec.as_string() == "all") {
      spec.record_all = true;
    } else if (rec.is_list()) {
      for (const Value& r : rec.as_list()) spec.record.emplace_back(parse_port_ref(r, "a record entry"), r.where());
    } else {
      throw InputError(rec.where(),
                       "'record' must be 'all', a list of NODE.PORT outputs or {topics: ..., format: csv|mcap|both, "
                       "compression: zstd|lz4|none}");
    }
  }

  /// `faults:` entries add to the included files'; `--set faults=[...]` replaces them all.
  void parse_faults(const Value& faults, bool replace) {
    if (!faults.is_list())
      throw InputError(faults.where(), "'faults' must be a list of {node, kind, port, at, duration, ...}");
    if (replace) spec.faults.clear();
    for (const Value& f : faults.as_list()) spec.faults.push_back(parse_fault(f));
  }

  void parse_summary(const Value& sum) {
    if (!sum.is_map()) throw InputError(sum.where(), "'summary' must be a map {KEY: NODE.REPORT, ...}");
    for (const auto& [key, ref] : sum.as_map()) {
      yaml::check_name(key, "summary key", ref.key_where());
      if (!ref.is_string() || ref.as_string().find('.') == std::string::npos)
        throw InputError(ref.where(), "summary '" + key + "' must be NODE.REPORT (a node's report key), got " +
                                          to_display_string(ref));
      const std::string& r = ref.as_string();
      const auto dot = r.find('.');
      const std::string& name = key;  // clang 14 does not capture structured bindings
      std::erase_if(spec.summary, [&](const auto& e) { return e.first == name; });  // an include's entry is replaced
      spec.summary.push_back({key, {PortRef{r.substr(0, dot), r.substr(dot + 1)}, ref.where()}});
    }
  }
};

/// The failsafe node takes its timeout and action from the deploy section (one place for both),
/// and the nodes of link_inputs the timeout as link_timeout_s.
void set_failsafe_params(Parser& parser) {
  const auto& d = parser.spec.deploy;
  if (!d) return;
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

}  // namespace

GraphSpec parse_graph(const fs::path& file, const std::vector<std::string>& overrides,
                      const std::vector<std::string>& fault_options) {
  Parser parser;
  parser.parse_file(file, SourceLocation{});
  parser.spec.file = fs::weakly_canonical(file);
  if (parser.spec.name.empty()) parser.spec.name = file.stem().string();
  for (yaml::Override& o : yaml::parse_overrides(overrides, "controller.kp=2.0"))
    parser.apply_override(o.path, std::move(o.value), o.where);
  set_failsafe_params(parser);
  for (FaultSpec& f : parse_fault_options(fault_options)) parser.spec.faults.push_back(std::move(f));
  return std::move(parser.spec);
}

}  // namespace osprey
