// What the host gives a node or an algorithm plugin: clock, logger, seed, nested plugins, stop.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "osprey/logger.hpp"
#include "osprey/params.hpp"
#include "osprey/plugin_ptr.hpp"
#include "osprey/time.hpp"
#include "osprey/value.hpp"

namespace osprey {

/// A plugin object created by the host's loader, before it is typed (see PluginFactory::create).
struct RawPluginObject {
  void* object = nullptr;               ///< points to the family interface named by the request
  std::shared_ptr<const void> library;  ///< keeps the plugin's library loaded
  const Value* params = nullptr;        ///< the nested plugin's validated params (owned by host)
  std::string name;                     ///< plugin name, for messages
};

class Context;

/// Creates nested algorithm plugins from a validated {plugin: NAME, params: {...}} value.
class PluginFactory {
 public:
  virtual ~PluginFactory() = default;

  /// Creates and configures the plugin named by `spec`, which must implement interface T
  /// (T::kInterfaceName / T::kInterfaceVersion, checked by the loader).
  template <class T>
  PluginPtr<T> create(const Value& spec, Context& context);

 protected:
  virtual RawPluginObject create_raw(const Value& spec, std::string_view interface_name,
                                     std::uint32_t interface_version) = 0;
};

/// The host's services, valid from configure() until the object is destroyed.
class Context {
 public:
  virtual ~Context() = default;

  /// Node name in the graph ("nmpc"), or a dotted path for nested plugins ("nmpc.solver").
  virtual const std::string& name() const = 0;
  virtual Logger& logger() = 0;
  /// The executor's clock: sim time or time since start in real time.
  virtual Time now() const = 0;
  /// Seed for this object's random generators, derived from the graph seed and name().
  virtual std::uint64_t seed() const = 0;
  virtual bool real_time() const = 0;
  /// The node's step rate [Hz] (nested plugins: their node's rate).
  virtual double rate_hz() const = 0;
  /// Folder of the run's outputs (logs, summaries); empty when the run writes none.
  virtual const std::string& output_dir() const = 0;
  virtual PluginFactory& plugins() = 0;
  /// A context for a nested plugin named `<name()>.<child>`.
  virtual std::unique_ptr<Context> child(std::string_view child) = 0;
  /// Ends the run after the current step. success=false makes the run fail (exit code 1).
  virtual void request_stop(bool success, std::string_view reason) = 0;
  /// Adds a key to the run summary under this object's name.
  virtual void report(std::string_view key, Value value) = 0;
};

template <class T>
PluginPtr<T> PluginFactory::create(const Value& spec, Context& context) {
  RawPluginObject raw = create_raw(spec, T::kInterfaceName, T::kInterfaceVersion);
  if (raw.object == nullptr || raw.params == nullptr)
    throw std::logic_error("plugin factory returned no object or no parameters for '" + raw.name + "'");
  PluginPtr<T> object(static_cast<T*>(raw.object), PluginDeleter<T>{std::move(raw.library)});
  object->configure(Params(*raw.params), context);
  return object;
}

}  // namespace osprey
