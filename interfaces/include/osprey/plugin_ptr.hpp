// Ownership of objects created by plugins.
#pragma once

#include <memory>

namespace osprey {

/// Deletes a plugin-created object, then releases its library. The library handle is a member,
/// so it is destroyed after operator() has run the object's destructor: unloading the code of a
/// live object is impossible.
template <class T>
struct PluginDeleter {
  std::shared_ptr<const void> library;
  void operator()(T* object) const { delete object; }
};

/// An owning pointer to an object created by a plugin; keeps the plugin's library loaded.
template <class T>
using PluginPtr = std::unique_ptr<T, PluginDeleter<T>>;

}  // namespace osprey
