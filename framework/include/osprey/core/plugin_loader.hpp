// Finds, loads and checks plugin libraries; creates their objects with a library-holding deleter.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/context.hpp"
#include "osprey/descriptor.hpp"

namespace osprey {

struct PluginEntry;

/// A loaded, checked plugin library.
struct LoadedPlugin {
  std::filesystem::path path;
  /// The plugin's descriptor; for node families with the ports of its component's members.
  const PluginDescriptor* descriptor = nullptr;
  const PluginEntry* entry = nullptr;
  std::shared_ptr<const void> library;                ///< keeps the library loaded
  std::shared_ptr<const PluginDescriptor> described;  ///< owns *descriptor
};

/// The interface name and version this host expects for each family.
struct FamilyInterface {
  const char* name;
  std::uint32_t version;
};
FamilyInterface expected_interface(PluginFamily family);

/// Search path order: the graph's plugin_path, then $OSPREY_PLUGIN_PATH (colon-separated), then
/// the plugin folder of the install the framework library runs from (<libdir>/osprey/plugins,
/// found from the library's own location, so a relocated install finds its own plugins and never a
/// stale install's), or build/plugins in the build tree.
class PluginLoader {
 public:
  explicit PluginLoader(std::vector<std::filesystem::path> search_path);

  /// $OSPREY_PLUGIN_PATH entries followed by the running install's plugin folder.
  static std::vector<std::filesystem::path> default_search_path();

  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }
  /// Names of every plugin library on the search path (by file name, nothing loaded).
  std::vector<std::string> available() const;
  /// Loads and checks plugin `name`; cached. Throws InputError when it is not found (with the
  /// nearest name) or when its ABI, interface or descriptor does not match this host.
  const LoadedPlugin& load(std::string_view name);
  /// Loads every plugin on the path; failures are returned as messages, not thrown.
  std::vector<const LoadedPlugin*> load_all(std::vector<std::string>& failures);

  /// Creates an object of plugin `name`, checking it implements `interface_name` at
  /// `interface_version`. The returned library handle keeps the code loaded.
  RawPluginObject create(std::string_view name, std::string_view interface_name, std::uint32_t interface_version);

 private:
  std::filesystem::path find_file(std::string_view name) const;
  std::vector<std::filesystem::path> search_path_;
  std::map<std::string, LoadedPlugin, std::less<>> cache_;
};

}  // namespace osprey
