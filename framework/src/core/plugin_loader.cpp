#include "osprey/framework/plugin_loader.hpp"

#include <boost/dll/import.hpp>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <cstdlib>
#include <set>
#include <sstream>

#include "osprey/component.hpp"
#include "osprey/families/controller.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/estimator.hpp"
#include "osprey/families/hardware_driver.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/families/vision.hpp"
#include "osprey/framework/text.hpp"
#include "osprey/plugin.hpp"
#include "osprey/version.hpp"

#ifndef OSPREY_INSTALL_PLUGIN_DIR
#error "OSPREY_INSTALL_PLUGIN_DIR must be defined by the build"
#endif

namespace osprey {
namespace fs = std::filesystem;

namespace {
constexpr std::string_view kPrefix = "libosprey_";
constexpr std::string_view kSuffix = ".so";

std::string plugin_name_of(const fs::path& file) {
  const std::string f = file.filename().string();
  if (f.size() <= kPrefix.size() + kSuffix.size() || f.rfind(kPrefix, 0) != 0 ||
      f.compare(f.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0)
    return {};
  return f.substr(kPrefix.size(), f.size() - kPrefix.size() - kSuffix.size());
}

std::string path_list(const std::vector<fs::path>& paths) {
  std::string out;
  for (const auto& p : paths) out += (out.empty() ? "" : ", ") + p.string();
  return out.empty() ? "<empty>" : out;
}
}  // namespace

FamilyInterface expected_interface(PluginFamily family) {
  switch (family) {
    case PluginFamily::DynamicsModel: return {DynamicsModel::kInterfaceName, DynamicsModel::kInterfaceVersion};
    case PluginFamily::Solver: return {Solver::kInterfaceName, Solver::kInterfaceVersion};
    case PluginFamily::Controller: return {Controller::kInterfaceName, Controller::kInterfaceVersion};
    case PluginFamily::Estimator: return {Estimator::kInterfaceName, Estimator::kInterfaceVersion};
    case PluginFamily::Vision: return {Vision::kInterfaceName, Vision::kInterfaceVersion};
    case PluginFamily::HardwareDriver: return {HardwareDriver::kInterfaceName, HardwareDriver::kInterfaceVersion};
    case PluginFamily::Component: return {Component::kInterfaceName, Component::kInterfaceVersion};
  }
  return {"?", 0};
}

PluginLoader::PluginLoader(std::vector<fs::path> search_path) : search_path_(std::move(search_path)) {}

std::vector<fs::path> PluginLoader::default_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("OSPREY_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) out.emplace_back(item);
  }
  // The install directory of the running executable first (build/bin/../plugins in the build tree,
  // <prefix>/bin/../lib/osprey/plugins when installed), so a build tree never picks up a stale
  // installed plugin; then the configured install prefix.
  boost::system::error_code ec;
  const auto exe = boost::dll::program_location(ec);
  if (!ec) {
    const fs::path dir = fs::path(exe.parent_path().string());
    out.push_back(dir / ".." / "plugins");
    out.push_back(dir / ".." / "lib" / "osprey" / "plugins");
  }
  out.emplace_back(OSPREY_INSTALL_PLUGIN_DIR);
  return out;
}

std::vector<std::string> PluginLoader::available() const {
  std::set<std::string> names;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string n = plugin_name_of(entry.path());
      if (!n.empty()) names.insert(n);
    }
  }
  return {names.begin(), names.end()};
}

fs::path PluginLoader::find_file(std::string_view name) const {
  const std::string file = std::string(kPrefix) + std::string(name) + std::string(kSuffix);
  for (const auto& dir : search_path_) {
    std::error_code ec;
    const fs::path candidate = dir / file;
    if (fs::is_regular_file(candidate, ec)) return fs::weakly_canonical(candidate, ec);
  }
  return {};
}

const LoadedPlugin& PluginLoader::load(std::string_view name) {
  if (auto it = cache_.find(name); it != cache_.end()) return it->second;
  const fs::path file = find_file(name);
  if (file.empty())
    throw InputError("unknown plugin '" + std::string(name) + "'" + text::did_you_mean(name, available()) +
                     "; searched " + path_list(search_path_) +
                     " (the graph's plugin_path, then $OSPREY_PLUGIN_PATH, then the install directory)");

  auto library = std::make_shared<boost::dll::shared_library>();
  try {
    library->load(boost::dll::fs::path(file.string()), boost::dll::load_mode::rtld_now);
  } catch (const std::exception& e) {
    throw InputError("plugin '" + std::string(name) + "' (" + file.string() + ") cannot be loaded: " + e.what());
  }
  if (!library->has(kPluginEntrySymbol))
    throw InputError("plugin library " + file.string() + " exports no '" + kPluginEntrySymbol +
                     "': it was not built with OSPREY_PLUGIN()");
  auto entry_function = boost::dll::import_alias<PluginEntryFunction>(*library, kPluginEntrySymbol);
  const PluginEntry* entry = entry_function();
  if (entry == nullptr || entry->magic != kPluginMagic)
    throw InputError("plugin library " + file.string() + " has a corrupt entry point");
  if (entry->abi_version != kFrameworkAbiVersion)
    throw InputError("plugin '" + std::string(name) + "' (" + file.string() + ") was built for framework ABI version " +
                     std::to_string(entry->abi_version) + ", but this host has ABI version " +
                     std::to_string(kFrameworkAbiVersion) + "; rebuild the plugin against this SDK");
  const PluginDescriptor& d = entry->descriptor();
  if (d.name != name)
    throw InputError("plugin library " + file.string() + " calls itself '" + d.name + "', expected '" +
                     std::string(name) + "' (libosprey_<name>.so must match the descriptor's name)");
  const FamilyInterface want = expected_interface(d.family);
  if (d.interface_name != want.name)
    throw InputError("plugin '" + d.name + "' of family " + std::string(family_name(d.family)) +
                     " implements interface '" + d.interface_name + "', expected '" + want.name + "'");
  if (d.interface_version != want.version)
    throw InputError("plugin '" + d.name + "' implements " + d.interface_name + " version " +
                     std::to_string(d.interface_version) + ", but this host expects version " +
                     std::to_string(want.version));

  LoadedPlugin loaded;
  loaded.path = file;
  loaded.descriptor = &d;
  loaded.entry = entry;
  loaded.library = std::shared_ptr<const void>(library, library.get());
  return cache_.emplace(std::string(name), std::move(loaded)).first->second;
}

std::vector<const LoadedPlugin*> PluginLoader::load_all(std::vector<std::string>& failures) {
  std::vector<const LoadedPlugin*> out;
  for (const auto& n : available()) {
    try {
      out.push_back(&load(n));
    } catch (const std::exception& e) {
      failures.emplace_back(e.what());
    }
  }
  return out;
}

RawPluginObject PluginLoader::create(std::string_view name, std::string_view interface_name,
                                     std::uint32_t interface_version) {
  const LoadedPlugin& p = load(name);
  const PluginDescriptor& d = *p.descriptor;
  const bool wants_node = interface_name == Component::kInterfaceName;
  if (wants_node ? !is_node_family(d.family) : d.interface_name != interface_name)
    throw InputError("plugin '" + d.name + "' is a " + std::string(family_name(d.family)) + " (" + d.interface_name +
                     "), but " + std::string(interface_name) + " is required here");
  if (!wants_node && d.interface_version != interface_version)
    throw InputError("plugin '" + d.name + "' implements " + d.interface_name + " version " +
                     std::to_string(d.interface_version) + ", but version " + std::to_string(interface_version) +
                     " is required here");
  RawPluginObject raw;
  raw.object = p.entry->create();
  raw.library = p.library;
  raw.name = d.name;
  return raw;
}

}  // namespace osprey
