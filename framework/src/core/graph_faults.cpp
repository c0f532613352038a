// The `faults:` section of a graph and `osprey run --fault` (osprey/core/faults.hpp): parsing,
// and the validation step against the nodes' descriptors (docs/reliability.md, "Fault injection").
#include <cmath>

#include "fault_messages.hpp"
#include "graph_validation.hpp"
#include "osprey/core/faults.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/text.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/format.hpp"

namespace osprey {
namespace {

const std::vector<std::string> kFaultKeys = {"node", "port", "kind", "at", "duration", "rate", "periods"};
constexpr const char* kFaultExample = "{node: plant, port: mocap_pose, kind: stop_publishing, at: 4.0}";

FaultKind parse_kind(const Value& v) {
  const std::string name = yaml::require_string(v, "a fault's 'kind'");
  const std::vector<std::string> names = fault_kind_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<FaultKind>(i);
  throw InputError(v.where(), "unknown fault kind '" + name + "'" + text::did_you_mean(name, names) +
                                  "; the kinds are " + text::quoted_list(names));
}

/// The keys that only some kinds take: `rate` (wrong_rate), `periods` (delay), `port`.
void check_kind_keys(const Value& entry, const FaultSpec& f) {
  const std::string kind(fault_kind_name(f.kind));
  const auto refuse = [&](const char* key, const std::string& why) {
    if (const Value* v = entry.find(key))
      throw InputError(v->where(), "fault " + kind + " takes no '" + key + "'" + why);
  };
  if (!fault_acts_on_port(f.kind)) refuse("port", ": it acts on the whole node");
  if (f.kind != FaultKind::WrongRate) refuse("rate", " (only wrong_rate does)");
  if (f.kind != FaultKind::Delay) refuse("periods", " (only delay does)");
  if (f.kind == FaultKind::ThrowInConfigure) {
    refuse("at", ": configuration comes before the run");
    refuse("duration", ": configuration comes before the run");
  }
  if (f.kind == FaultKind::ThrowInStep) refuse("duration", ": the first step that throws ends the run");
}

}  // namespace

std::string_view fault_kind_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::ThrowInConfigure: return "throw_in_configure";
    case FaultKind::ThrowInStep: return "throw_in_step";
    case FaultKind::Stall: return "stall";
    case FaultKind::NanOutput: return "nan_output";
    case FaultKind::StopPublishing: return "stop_publishing";
    case FaultKind::WrongRate: return "wrong_rate";
    case FaultKind::Delay: return "delay";
  }
  return "?";
}

std::vector<std::string> fault_kind_names() {
  std::vector<std::string> names;
  for (int k = 0; k <= static_cast<int>(FaultKind::Delay); ++k)
    names.emplace_back(fault_kind_name(static_cast<FaultKind>(k)));
  return names;
}

bool fault_acts_on_port(FaultKind kind) {
  return kind == FaultKind::NanOutput || kind == FaultKind::StopPublishing || kind == FaultKind::WrongRate ||
         kind == FaultKind::Delay;
}

std::string FaultSpec::str() const {
  std::string s(fault_kind_name(kind));
  s += " of " + (port.empty() ? node : node + "." + port);
  if (kind != FaultKind::ThrowInConfigure) s += " at " + format_significant(at_s) + " s";
  if (duration_s) s += " for " + format_significant(*duration_s) + " s";
  return s;
}

bool FaultSpec::active_at(std::int64_t t) const {
  // Compared in ns, as the executor's release times are: a fault at 4.0 s acts on the step at 4 s.
  const auto ns = [](double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); };
  if (t < ns(at_s)) return false;
  return !duration_s || t < ns(at_s + *duration_s);
}

FaultSpec parse_fault(const Value& e) {
  if (!e.is_map()) throw InputError(e.where(), std::string("a fault must be a map, e.g. ") + kFaultExample);
  check_keys(e, kFaultKeys, "a fault");
  FaultSpec f;
  f.where = e.where();
  const Value& node = yaml::require_key(e, "node", "a fault");
  f.node = yaml::require_string(node, "a fault's 'node'");
  f.node_where = node.where();
  f.kind = parse_kind(yaml::require_key(e, "kind", "a fault"));
  check_kind_keys(e, f);
  if (const Value* p = yaml::find_given(e, "port")) {
    f.port = yaml::require_string(*p, "a fault's 'port'");
    f.port_where = p->where();
  }
  if (const Value* v = yaml::find_given(e, "at")) f.at_s = yaml::require_nonnegative(*v, "a fault's 'at' (s)");
  if (const Value* v = yaml::find_given(e, "duration"))
    f.duration_s = yaml::require_positive(*v, "a fault's 'duration' (s)");
  if (f.kind == FaultKind::Stall && !f.duration_s)
    throw InputError(e.where(), "fault stall needs 'duration' (s): how long the node is stalled");
  if (f.kind == FaultKind::WrongRate)
    f.rate_hz = yaml::require_positive(yaml::require_key(e, "rate", "fault wrong_rate"), "wrong_rate 'rate' (Hz)");
  if (f.kind == FaultKind::Delay)
    f.periods = static_cast<int>(
        yaml::require_integer(yaml::require_key(e, "periods", "fault delay"), "delay 'periods'", 1, 100000));
  return f;
}

std::vector<FaultSpec> parse_fault_options(const std::vector<std::string>& texts) {
  std::vector<FaultSpec> out;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const std::string& text = texts[i];
    const SourceLocation where{"--fault #" + std::to_string(i + 1) + " '" + limits::printable(text) + "'", 0, 0};
    Value map = Value::make_map();
    map.set_where(where);
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t comma = std::min(text.find(',', start), text.size());
      const std::string item = text.substr(start, comma - start);
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos || eq == 0)
        throw InputError(
            where, "'" + limits::printable(item) +
                       "' must be KEY=VALUE; a fault is e.g. node=plant,port=mocap_pose,kind=stop_publishing,at=4");
      Value v = parse_yaml_scalar(item.substr(eq + 1), where.file);
      v.set_where(where);
      v.set_key_where(where);
      const std::string key = item.substr(0, eq);
      if (map.find(key)) throw InputError(where, "key '" + limits::printable(key) + "' is given twice");
      map.set(key, std::move(v));
      start = comma + 1;
    }
    out.push_back(parse_fault(map));
  }
  return out;
}

namespace graph_detail {

namespace {

/// The output ports a port fault acts on, checked; empty when an error was recorded.
void validate_fault_port(Validation& v, const FaultSpec& f, const ResolvedNode& r) {
  const PluginDescriptor& d = *r.plugin->descriptor;
  std::vector<const PortSpec*> ports;
  if (f.port.empty()) {
    for (const PortSpec& p : d.ports)
      if (p.direction == PortDirection::Output) ports.push_back(&p);
    if (ports.empty())
      v.errors.push_back(f.where.str() + ": fault " + std::string(fault_kind_name(f.kind)) + ": node '" + f.node +
                         "' (plugin '" + d.name + "') has no output port");
  } else {
    int index = -1;
    if (const PortSpec* p =
            v.port_of(PortRef{f.node, f.port}, PortDirection::Output, f.port_where, index, "a fault's 'port'"))
      ports.push_back(p);
  }
  for (const PortSpec* p : ports)
    if (f.kind == FaultKind::NanOutput && !fault::can_poison(p->type))
      v.errors.push_back(f.where.str() + ": fault nan_output: output '" + f.node + "." + p->name + "' carries " +
                         p->type + ", which has no floating-point fields the host can set to NaN");
  if (f.kind == FaultKind::WrongRate && !(f.rate_hz < r.rate_hz))
    v.errors.push_back(f.where.str() + ": fault wrong_rate: 'rate' " + format_significant(f.rate_hz) +
                       " Hz must be below node '" + f.node + "''s rate " + format_significant(r.rate_hz) +
                       " Hz (a node publishes no faster than it steps; to step faster, set " + f.node + ".rate)");
}

}  // namespace

void validate_faults(Validation& v) {
  const std::optional<double> duration = v.g.spec.duration_s;
  for (const FaultSpec& f : v.g.spec.faults) {
    auto it = v.index.find(f.node);
    if (it == v.index.end()) {
      v.errors.push_back(f.node_where.str() + ": fault " + std::string(fault_kind_name(f.kind)) +
                         " names unknown node '" + f.node + "'" + text::did_you_mean(f.node, v.node_names));
      continue;
    }
    const ResolvedNode& r = v.g.nodes[static_cast<std::size_t>(it->second)];
    if (!r.plugin) continue;  // already reported
    if (fault_acts_on_port(f.kind)) validate_fault_port(v, f, r);
    if (duration && f.kind != FaultKind::ThrowInConfigure && f.at_s >= *duration)
      v.errors.push_back(f.where.str() + ": fault " + f.str() + " starts after the run's duration " +
                         format_significant(*duration) + " s: it would never act");
  }
}

}  // namespace graph_detail
}  // namespace osprey
