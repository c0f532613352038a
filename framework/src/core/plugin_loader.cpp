#include "osprey/core/plugin_loader.hpp"

#include <boost/dll/import.hpp>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <cstdlib>
#include <exception>
#include <mutex>
#include <set>
#include <sstream>

#include "osprey/component.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/core/text.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/families/vision.hpp"
#include "osprey/plugin.hpp"
#include "osprey/version.hpp"

#if !defined(OSPREY_PLUGIN_DIR_FROM_LIBRARY) || !defined(OSPREY_BUILD_PLUGIN_DIR_FROM_LIBRARY)
#error "OSPREY_PLUGIN_DIR_FROM_LIBRARY and OSPREY_BUILD_PLUGIN_DIR_FROM_LIBRARY must be defined by the build"
#endif

namespace osprey {
namespace fs = std::filesystem;

namespace {
constexpr std::string_view kPrefix = "libosprey_";

/// Libraries whose last holder let go while an exception was in flight or being handled: they stay
/// loaded until the process exits. Such an exception may have been thrown by the library's code
/// (its vtable, what() and destructor live there), and whoever catches it, up to `main`, must still
/// be able to call them after every object of the plugin is gone (osprey solve on a bad model file
/// crashed so). Plugins are built with hidden visibility, so their copies of the SDK's exception
/// classes are their own.
void release_library(std::shared_ptr<boost::dll::shared_library> library) {
  static std::mutex mutex;
  static std::vector<std::shared_ptr<boost::dll::shared_library>> kept;
  if (std::uncaught_exceptions() == 0 && !std::current_exception()) return;  // unloads here
  const std::lock_guard<std::mutex> lock(mutex);
  kept.push_back(std::move(library));
}
constexpr std::string_view kSuffix = ".so";

std::string plugin_name_of(const fs::path& file) {
  const std::string f = file.filename().string();
  if (f.size() <= kPrefix.size() + kSuffix.size() || f.rfind(kPrefix, 0) != 0 ||
      f.compare(f.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0)
    return {};
  return f.substr(kPrefix.size(), f.size() - kPrefix.size() - kSuffix.size());
}

/// A node plugin's ports are its component's member ports: read them from a fresh instance (its
/// constructor must be cheap and touch nothing; configuration comes later).
std::vector<PortSpec> member_ports(const PluginEntry& entry, const PluginDescriptor& d, const fs::path& file) {
  if (!d.ports.empty())
    throw InputError("plugin '" + d.name + "' (" + file.string() + ") lists ports in its descriptor ('" +
                     d.ports.front().name +
                     "', ...); a component declares its ports once, as members (InputPort / OutputPort with a doc)");
  std::unique_ptr<Component> instance;
  try {
    instance.reset(static_cast<Component*>(entry.create()));
  } catch (const std::exception& e) {
    throw InputError("plugin '" + d.name + "' (" + file.string() +
                     ") cannot be created to read its ports: " + e.what());
  }
  if (!instance) throw InputError("plugin '" + d.name + "' (" + file.string() + ") created no object");
  std::vector<PortSpec> ports;
  for (const PortBase* port : instance->ports()) {
    for (const PortSpec& seen : ports)
      if (seen.name == port->name())
        throw InputError("plugin '" + d.name + "' (" + file.string() + ") has two ports named '" + port->name() +
                         "'; every port of a component needs a name of its own");
    // Port names become log file names, topics.csv cells and DDS topic parts.
    if (const std::string problem = limits::name_problem(port->name()); !problem.empty())
      throw InputError("plugin '" + d.name + "' (" + file.string() + ") has a port named '" +
                       limits::printable(port->name()) + "', which is not a valid name: " + problem +
                       "; a name is 1 to " + std::to_string(limits::kMaxNameLength) + " letters, digits, '_' or '-'");
    ports.push_back(port->spec());
  }
  return ports;
}

/// The plugin folder of the install (or build tree) whose framework library is running, found
/// from the library's own file (dladdr): never a configured prefix, whose plugins may belong to
/// another, stale install once this one was relocated.
std::vector<fs::path> framework_plugin_dirs() {
  boost::system::error_code ec;
  const auto library = boost::dll::this_line_location(ec);
  if (ec) return {};
  const fs::path dir(library.parent_path().string());
  const fs::path installed = (dir / OSPREY_PLUGIN_DIR_FROM_LIBRARY).lexically_normal();
  const fs::path build_tree = (dir / OSPREY_BUILD_PLUGIN_DIR_FROM_LIBRARY).lexically_normal();
  std::vector<fs::path> out;
  std::error_code exists_ec;
  for (const fs::path& candidate : {installed, build_tree})
    if (fs::is_directory(candidate, exists_ec)) out.push_back(candidate);
  if (out.empty()) out.push_back(installed);  // named in "searched ..." messages
  return out;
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
  for (auto& dir : framework_plugin_dirs()) out.push_back(std::move(dir));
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

  auto described = std::make_shared<PluginDescriptor>(d);
  if (is_node_family(d.family)) described->ports = member_ports(*entry, d, file);

  LoadedPlugin loaded;
  loaded.path = file;
  loaded.descriptor = described.get();
  loaded.entry = entry;
  const void* handle = library.get();
  loaded.library = std::shared_ptr<const void>(
      handle, [library = std::move(library)](const void*) mutable { release_library(std::move(library)); });
  loaded.described = std::move(described);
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
  try {
    raw.object = p.entry->create();
  } catch (const InputError& e) {
    throw InputError("plugin '" + d.name + "' cannot be created: " + e.what());
  } catch (const std::exception& e) {
    throw std::runtime_error("plugin '" + d.name + "' cannot be created: " + e.what());
  }
  raw.library = p.library;
  raw.name = d.name;
  return raw;
}

}  // namespace osprey
