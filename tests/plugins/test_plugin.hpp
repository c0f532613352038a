// What the loader-refusal plugins share: a descriptor with a name and nothing else, and a node
// that does nothing. Each plugin differs from a valid one in exactly the way its test names.
#pragma once

#include <string>

#include "osprey/component.hpp"
#include "osprey/descriptor.hpp"

namespace osprey::test_plugins {

inline PluginDescriptor named_descriptor(std::string name) {
  PluginDescriptor d;
  d.name = std::move(name);
  d.version = "0.0.1";
  d.default_rate_hz = 10;
  return d;
}

/// A node with empty hooks, of family Family (Component or a node family deriving from it).
template <class Family = Component>
class Idle : public Family {
 protected:
  void DoConfigure(const Params&) override {}
  void DoStep(Time) override {}
};

}  // namespace osprey::test_plugins
