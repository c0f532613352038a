// graph_to_dot: the Graphviz view of a validated graph (`osprey graph dot`).
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/yaml_value.hpp"

namespace osprey {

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

}  // namespace osprey
