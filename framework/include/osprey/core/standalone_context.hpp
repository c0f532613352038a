// A Context for plugins used outside a running graph: CLI tools (osprey solve, osprey model),
// benchmarks, tests and the solver conformance suite. Nested plugin specs are validated against
// their schemas exactly as in a graph.
#pragma once

#include <list>
#include <memory>
#include <string>

#include "osprey/context.hpp"
#include "osprey/core/plugin_loader.hpp"

namespace osprey {

class StandaloneContext final : public Context {
 public:
  /// `loader` must outlive the context and everything created through it.
  StandaloneContext(PluginLoader& loader, std::string name = "standalone", LogLevel level = LogLevel::Warn,
                    std::uint64_t seed = 1);
  ~StandaloneContext() override;

  /// Validates `spec` ({plugin: NAME, params: {...}}) and creates the plugin. Throws InputError
  /// naming the spec's location on bad parameters.
  template <class T>
  PluginPtr<T> create(const Value& spec) {
    return plugins().create<T>(spec, *this);
  }

  const std::string& name() const override { return name_; }
  Logger& logger() override;
  Time now() const override { return 0; }
  std::uint64_t seed() const override { return seed_; }
  bool real_time() const override { return false; }
  double rate_hz() const override { return 0.0; }
  const std::string& output_dir() const override { return output_dir_; }
  PluginFactory& plugins() override;
  std::unique_ptr<Context> child(std::string_view child) override;
  void request_stop(bool, std::string_view) override {}
  void report(std::string_view key, Value value) override;
  /// What objects reported through this context (and its children).
  const Value& reports() const { return *reports_; }

 private:
  struct Impl;
  StandaloneContext(std::shared_ptr<Impl> impl, std::string name);
  std::shared_ptr<Impl> impl_;
  std::string name_;
  std::uint64_t seed_;
  std::string output_dir_;
  std::shared_ptr<Value> reports_;
  Logger* logger_ = nullptr;
};

}  // namespace osprey
