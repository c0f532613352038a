// osprey plugins / version.
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/value_json.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/message.hpp"
#include "osprey/version.hpp"

namespace osprey::cli {
namespace fs = std::filesystem;

namespace {

struct PluginsArgs {
  std::vector<std::string> plugin_path;
  bool json = false;
  std::string family;
};

nlohmann::ordered_json param_json(const ParamSpec& p) {
  nlohmann::ordered_json j;
  j["name"] = p.name;
  j["type"] = std::string(param_type_name(p.type));
  if (p.type == ParamType::Plugin) j["plugin_family"] = std::string(family_name(p.plugin_family));
  j["required"] = p.required();
  if (p.default_value) j["default"] = value_to_json(*p.default_value);
  if (p.min) j["min"] = *p.min;
  if (p.max) j["max"] = *p.max;
  if (!p.choices.empty()) j["choices"] = p.choices;
  if (p.size) j["size"] = *p.size;
  if (p.dimension) j["dimension"] = *p.dimension;
  if (p.multiple) j["multiple_of"] = *p.multiple;
  j["doc"] = p.doc;
  return j;
}

int list_plugins(const PluginsArgs& a) {
  std::vector<fs::path> path(a.plugin_path.begin(), a.plugin_path.end());
  for (auto& p : PluginLoader::default_search_path()) path.push_back(p);
  PluginLoader loader(path);
  std::vector<std::string> failures;
  auto plugins = loader.load_all(failures);
  if (!a.family.empty() && !family_from_name(a.family))
    throw InputError("--family: unknown family '" + a.family +
                     "'; expected dynamics_model, solver, controller, estimator, vision, hardware_driver or component");
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (const LoadedPlugin* p : plugins) {
    const PluginDescriptor& d = *p->descriptor;
    if (!a.family.empty() && family_name(d.family) != a.family) continue;
    if (a.json) {
      nlohmann::ordered_json j;
      j["name"] = d.name;
      j["version"] = d.version;
      j["family"] = std::string(family_name(d.family));
      j["interface"] = d.interface_name;
      j["interface_version"] = d.interface_version;
      j["abi_version"] = d.abi_version;
      j["path"] = p->path.string();
      j["description"] = d.description;
      if (is_node_family(d.family)) j["default_rate_hz"] = d.default_rate_hz;
      j["params"] = nlohmann::ordered_json::array();
      for (const auto& s : d.params) j["params"].push_back(param_json(s));
      j["ports"] = nlohmann::ordered_json::array();
      for (const auto& s : d.ports)
        j["ports"].push_back({{"name", s.name},
                              {"direction", s.direction == PortDirection::Input ? "input" : "output"},
                              {"type", s.type},
                              {"required", s.required},
                              {"doc", s.doc}});
      if (is_node_family(d.family)) {
        j["reports"] = nlohmann::ordered_json::array();
        for (const auto& r : d.reports) j["reports"].push_back({{"name", r.name}, {"doc", r.doc}});
      }
      all.push_back(j);
      continue;
    }
    std::cout << d.name << "  " << d.version << "  [" << family_name(d.family) << "]  " << d.interface_name << " v"
              << d.interface_version << "  abi " << d.abi_version << "\n    " << d.description << "\n    "
              << p->path.string() << "\n";
    for (const auto& s : d.ports)
      std::cout << "    " << (s.direction == PortDirection::Input ? "in  " : "out ") << s.name << " : " << s.type
                << (s.required ? " (required)" : "") << (s.doc.empty() ? "" : "  — " + s.doc) << "\n";
    for (const auto& r : d.reports)
      std::cout << "    report " << r.name << (r.doc.empty() ? "" : "  — " + r.doc) << "\n";
    for (const auto& s : d.params) {
      std::cout << "    param " << s.name << " : " << param_type_name(s.type);
      if (s.type == ParamType::Plugin) std::cout << "<" << family_name(s.plugin_family) << ">";
      std::cout << (s.required() ? " (required)" : " = " + to_display_string(*s.default_value));
      const auto number = [](double x) {
        std::string out;
        append_number(out, x);
        return out;
      };
      if (s.min && s.max)
        std::cout << " in [" << number(*s.min) << ", " << number(*s.max) << "]";
      else if (s.min)
        std::cout << " >= " << number(*s.min);
      else if (s.max)
        std::cout << " <= " << number(*s.max);
      if (s.multiple) std::cout << ", a multiple of " << number(*s.multiple);
      if (s.dimension) std::cout << ", vectors of " << *s.dimension;
      if (!s.choices.empty()) {
        std::cout << " one of {";
        for (std::size_t i = 0; i < s.choices.size(); ++i) std::cout << (i ? ", " : "") << s.choices[i];
        std::cout << "}";
      }
      std::cout << (s.doc.empty() ? "" : "  — " + s.doc) << "\n";
    }
  }
  if (a.json) std::cout << all.dump(2) << "\n";
  for (const auto& f : failures) std::cerr << "warning: " << f << "\n";
  return 0;
}

}  // namespace

void add_plugin_commands(CLI::App& app, Action& selected) {
  static PluginsArgs args;
  CLI::App* cmd = add_command(app, "plugins", "List every plugin found, with family, interface, versions and schema",
                              selected, [] { return list_plugins(args); });
  cmd->add_option("--plugin-path", args.plugin_path, "Extra plugin directory, searched first");
  cmd->add_flag("--json", args.json, "Print JSON");
  cmd->add_option("--family", args.family, "Only this family");
  add_command(app, "version", "Print versions", selected, [] {
    std::cout << "osprey " << kFrameworkVersion << " (framework ABI " << kFrameworkAbiVersion << ")\n";
    return 0;
  });
}

}  // namespace osprey::cli
