// The one macro a plugin library uses to export itself:
//
//   class MyController : public osprey::Controller {
//    public:
//     static osprey::PluginDescriptor describe();   // name, version, description, params, ports
//     ...
//   };
//   OSPREY_PLUGIN(MyController)
//
// The macro fills in the family, interface name and version and the ABI version from the
// headers the plugin was built with, and exports an entry point through Boost.DLL's alias
// mechanism (boost::dll::import_alias on the host side).
#pragma once

#include <boost/dll/alias.hpp>
#include <cstdint>

#include "osprey/descriptor.hpp"
#include "osprey/version.hpp"

namespace osprey {

inline constexpr std::uint32_t kPluginMagic = 0x4F535052u;  // "OSPR"

/// The exported entry. Its first two fields never change, so that a host can read the ABI
/// version of any plugin, old or new, before touching anything else.
struct PluginEntry {
  std::uint32_t magic;
  std::uint32_t abi_version;
  const PluginDescriptor& (*descriptor)();
  /// Creates the object; returns a pointer to its family root (Component for node families,
  /// DynamicsModel or Solver for algorithms), owned by the caller.
  void* (*create)();
};

using PluginEntryFunction = const PluginEntry*();

/// Name of the exported alias.
inline constexpr const char* kPluginEntrySymbol = "osprey_plugin_entry";

namespace detail {
template <class Class>
const PluginDescriptor& plugin_descriptor() {
  static const PluginDescriptor descriptor = [] {
    PluginDescriptor d = Class::describe();
    d.family = Class::kFamily;
    d.interface_name = Class::kInterfaceName;
    d.interface_version = Class::kInterfaceVersion;
    d.abi_version = kFrameworkAbiVersion;
    return d;
  }();
  return descriptor;
}
template <class Class>
void* create_plugin_object() {
  using Root = typename Class::FamilyRoot;
  return static_cast<void*>(static_cast<Root*>(new Class()));
}
}  // namespace detail
}  // namespace osprey

#define OSPREY_PLUGIN(Class)                                                                     \
  namespace osprey_plugin_export {                                                               \
  const ::osprey::PluginEntry* entry() {                                                         \
    static const ::osprey::PluginEntry e{::osprey::kPluginMagic, ::osprey::kFrameworkAbiVersion, \
                                         &::osprey::detail::plugin_descriptor<Class>,            \
                                         &::osprey::detail::create_plugin_object<Class>};        \
    return &e;                                                                                   \
  }                                                                                              \
  }                                                                                              \
  BOOST_DLL_ALIAS(osprey_plugin_export::entry, osprey_plugin_entry)
