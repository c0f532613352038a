// A plugin that claims another framework ABI: the loader must refuse it naming both versions.
#include "osprey/component.hpp"
#include "osprey/plugin.hpp"

namespace {
const osprey::PluginDescriptor& descriptor() {
  static const osprey::PluginDescriptor d = [] {
    osprey::PluginDescriptor x;
    x.name = "test_bad_abi";
    x.version = "0.0.1";
    return x;
  }();
  return d;
}
void* create() { return nullptr; }
const osprey::PluginEntry* entry() {
  static const osprey::PluginEntry e{osprey::kPluginMagic, 42, &descriptor, &create};
  return &e;
}
}  // namespace
BOOST_DLL_ALIAS(entry, osprey_plugin_entry)
