#include "node_set.hpp"

#include <algorithm>

#include "osprey/check.hpp"
#include "osprey/core/plugin_loader.hpp"

namespace osprey::run {
namespace {

/// The member ports of a configured component are those its descriptor lists (the loader built
/// the list from a fresh instance): a component that adds or changes ports later is refused.
void check_ports(const Node& n) {
  const PluginDescriptor& d = *n.resolved->plugin->descriptor;
  for (const PortSpec& p : d.ports) {
    const PortBase* port = n.component->find_port(p.name);
    if (!port || port->direction() != p.direction || port->type().name != p.type)
      throw std::runtime_error(describe(n) + " is inconsistent with its descriptor: port '" + p.name + "' (" + p.type +
                               ") is declared but the component " +
                               (port ? "has it with another type or direction" : "does not have it"));
  }
  for (const PortBase* port : n.component->ports())
    if (!d.find_port(port->name()))
      throw std::runtime_error(describe(n) + " has port '" + port->name() + "' that its descriptor does not declare");
}

std::string log_level_of(const NodeSpec& spec, const RunOptions& options) {
  std::string level = options.log_level;
  if (!spec.log_level.empty()) level = spec.log_level;
  if (auto it = options.node_log_levels.find(spec.name); it != options.node_log_levels.end()) level = it->second;
  return level;
}

void configure(Node& n, const std::vector<FaultRecord>& faults) {
  try {
    for (const FaultRecord& f : faults)
      if (f.spec.kind == FaultKind::ThrowInConfigure && f.spec.node == n.resolved->spec->name)
        throw std::runtime_error("injected fault " + f.spec.str() + " (" + f.spec.where.str() + ")");
    n.component->configure(Params(n.resolved->params), *n.context);
  } catch (const InputError& e) {
    throw InputError(describe(n) + ": " + e.what());
  } catch (const std::exception& e) {
    throw std::runtime_error(describe(n) + " failed to configure: " + e.what());
  }
  check_ports(n);
}

}  // namespace

std::string describe(const Node& n) {
  return "node '" + n.resolved->spec->name + "' (plugin '" + n.resolved->plugin->descriptor->name + "')";
}

NodeSet::NodeSet(const ValidatedGraph& graph, PluginLoader& loader, Shared& shared, const RunOptions& options,
                 bool inject_faults) {
  if (inject_faults)
    for (const FaultSpec& f : graph.spec.faults) fault_records_.push_back(FaultRecord{f, std::nullopt, 0});
  nodes_.resize(graph.nodes.size());
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    Node& n = nodes_[i];
    n.resolved = &graph.nodes[i];
    const NodeSpec& spec = *n.resolved->spec;
    n.context = std::make_unique<ContextImpl>(spec.name, shared, to_spdlog(log_level_of(spec, options)),
                                              n.resolved->rate_hz, &n.resolved->plugin->descriptor->reports);
    n.stats.name = spec.name;
    n.stats.plugin = spec.plugin;
    RawPluginObject raw = loader.create(spec.plugin, Component::kInterfaceName, Component::kInterfaceVersion);
    n.component = PluginPtr<Component>(static_cast<Component*>(raw.object), PluginDeleter<Component>{raw.library});
    configure(n, fault_records_);
  }
  add_faults(shared);
}

void NodeSet::add_faults(Shared& shared) {
  for (FaultRecord& f : fault_records_) {
    if (f.spec.kind == FaultKind::ThrowInConfigure) {
      f.fired_at_s = 0.0;
      f.affected = 1;
      continue;
    }
    Node& n = find(f.spec.node);
    if (!n.faults) n.faults = std::make_unique<NodeFaults>(shared, n.context->logger());
    if (!fault_acts_on_port(f.spec.kind)) {
      n.faults->add(f);
      continue;
    }
    const PluginDescriptor& d = *n.resolved->plugin->descriptor;
    for (const PortSpec& p : d.ports) {
      if (p.direction != PortDirection::Output || (!f.spec.port.empty() && p.name != f.spec.port)) continue;
      auto& gates = n.faults->gates;
      auto it = std::find_if(gates.begin(), gates.end(), [&](const auto& g) { return g->port_name() == p.name; });
      if (it == gates.end()) {
        auto* port = dynamic_cast<OutputBase*>(n.component->find_port(p.name));
        OSPREY_DEMAND(port != nullptr, "validated graph names no output " + f.spec.node + "." + p.name);
        gates.push_back(std::make_unique<PortGate>(*port, *n.resolved, shared, n.context->logger()));
        it = gates.end() - 1;
      }
      (*it)->add(f);
    }
  }
}

NodeSet::~NodeSet() {
  // Messages are destroyed by code of the library that created them: drop every held message
  // while all libraries are still loaded, then the nodes in reverse order.
  for (Node& n : nodes_)
    if (n.component)
      for (PortBase* p : n.component->ports())
        if (auto* in = dynamic_cast<InputBase*>(p)) in->clear();
  for (Node& n : nodes_) n.faults.reset();  // delayed messages, before their libraries go
  for (auto it = nodes_.rbegin(); it != nodes_.rend(); ++it) it->component.reset();
}

void NodeSet::connect(const std::vector<ConnectionSpec>& connections) {
  for (const ConnectionSpec& c : connections) {
    InputBase& in = input(c.to);
    in.set_depth(c.depth);
    output(c.from).connect(in);
  }
}

Node& NodeSet::find(const std::string& name) {
  for (Node& n : nodes_)
    if (n.resolved->spec->name == name) return n;
  OSPREY_DEMAND(false, "validated graph names unknown node " + name);
}

InputBase& NodeSet::input(const PortRef& ref, std::string_view type) {
  auto* in = dynamic_cast<InputBase*>(find(ref.node).component->find_port(ref.port));
  OSPREY_DEMAND(in && (type.empty() || in->type().name == type), "validated graph names no input " + ref.str());
  return *in;
}

OutputBase& NodeSet::output(const PortRef& ref, std::string_view type) {
  if (const Node& n = find(ref.node); n.faults)
    for (const auto& g : n.faults->gates)
      if (g->port_name() == ref.port) return g->output();
  auto* out = dynamic_cast<OutputBase*>(find(ref.node).component->find_port(ref.port));
  OSPREY_DEMAND(out && (type.empty() || out->type().name == type), "validated graph names no output " + ref.str());
  return *out;
}

}  // namespace osprey::run
