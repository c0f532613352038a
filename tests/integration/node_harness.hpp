// Drives one graph-node plugin in process: loads it through the real loader, validates its
// parameters against its schema exactly as a graph would, connects test-side ports to its inputs
// and outputs, and steps it by hand at chosen times. Used by the estimator and controller tests.
#pragma once

#include <filesystem>
#include <list>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "../support/graph_run.hpp"
#include "osprey/component.hpp"
#include "osprey/context.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/plugin_ptr.hpp"
#include "osprey/port.hpp"

namespace osprey::test {

/// Host services for a node stepped by hand: records reports and warnings.
class HarnessContext final : public Context {
 public:
  HarnessContext(std::string name, double rate_hz) : name_(std::move(name)), rate_(rate_hz), logger_(*this) {}
  const std::string& name() const override { return name_; }
  Logger& logger() override { return logger_; }
  Time now() const override { return now_; }
  std::uint64_t seed() const override { return 1; }
  bool real_time() const override { return false; }
  double rate_hz() const override { return rate_; }
  const std::string& output_dir() const override { return output_dir_; }
  PluginFactory& plugins() override { throw std::logic_error("no nested plugins in this harness"); }
  std::unique_ptr<Context> child(std::string_view) override {
    throw std::logic_error("no nested plugins in this harness");
  }
  void request_stop(bool, std::string_view) override {}
  void report(std::string_view key, Value value) override { reports.set(key, std::move(value)); }

  Time now_ = 0;
  Value reports = Value::make_map();
  std::vector<std::string> warnings;

 private:
  class RecordingLogger final : public Logger {
   public:
    explicit RecordingLogger(HarnessContext& c) : context_(c) {}
    void log(LogLevel level, std::string_view message) override {
      if (level >= LogLevel::Warn) context_.warnings.emplace_back(message);
    }
    bool enabled(LogLevel level) const override { return level >= LogLevel::Info; }

   private:
    HarnessContext& context_;
  };
  std::string name_;
  double rate_;
  std::string output_dir_;
  RecordingLogger logger_;
};

/// One node of plugin `plugin` with parameters `params_yaml` (a YAML map), configured.
/// Throws InputError when validation or configuration rejects the parameters.
class NodeHarness {
 public:
  NodeHarness(const std::string& plugin, const std::string& params_yaml, double rate_hz = 250.0)
      : loader_({built_plugins()}), context_(plugin, rate_hz) {
    const LoadedPlugin& loaded = loader_.load(plugin);
    const Value given = load_yaml_string(params_yaml, "params");
    std::vector<std::string> errors;
    params_ =
        validate_params(given, loaded.descriptor->params, "node '" + plugin + "'", given.where(), loader_, errors);
    if (!errors.empty()) {
      std::string message = errors.front();
      for (std::size_t i = 1; i < errors.size(); ++i) message += "\n" + errors[i];
      throw InputError(message);
    }
    RawPluginObject raw = loader_.create(plugin, Component::kInterfaceName, Component::kInterfaceVersion);
    node_ = PluginPtr<Component>(static_cast<Component*>(raw.object), PluginDeleter<Component>{raw.library});
    // Rethrow a copy made here: the exception's code is the plugin's, and unwinding this
    // constructor unloads the plugin before a caller could read it (the Runtime does the same).
    try {
      node_->configure(Params(params_), context_);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()));
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string(e.what()));
    }
  }
  ~NodeHarness() {
    for (PortBase* p : node_->ports())
      if (auto* in = dynamic_cast<InputBase*>(p)) in->clear();
  }
  NodeHarness(const NodeHarness&) = delete;
  NodeHarness& operator=(const NodeHarness&) = delete;

  /// A writer connected to the node's input `input` (queue depth `depth`).
  template <Message T>
  OutputPort<T>& writer(const std::string& input, std::size_t depth = 256) {
    auto* in = dynamic_cast<InputBase*>(node_->find_port(input));
    if (!in || in->type().name != T::kTypeName)
      throw std::logic_error("node has no input '" + input + "' of that type");
    auto& out = ports_.emplace_back(std::make_unique<OutputPort<T>>(owner_, "to_" + input));
    auto* typed = static_cast<OutputPort<T>*>(out.get());
    in->set_depth(depth);
    typed->connect(*in);
    return *typed;
  }
  /// A reader of the node's output `output`, keeping up to `depth` unread messages.
  template <Message T>
  InputPort<T>& reader(const std::string& output, std::size_t depth = 1024) {
    auto* out = dynamic_cast<OutputBase*>(node_->find_port(output));
    if (!out || out->type().name != T::kTypeName)
      throw std::logic_error("node has no output '" + output + "' of that type");
    auto& in = ports_.emplace_back(std::make_unique<InputPort<T>>(owner_, "from_" + output));
    auto* typed = static_cast<InputPort<T>*>(in.get());
    typed->set_depth(depth);
    out->connect(*typed);
    return *typed;
  }

  void activate() { node_->activate(); }
  void step(Time t) {
    context_.now_ = t;
    node_->step(t);
  }
  void deactivate() { node_->deactivate(); }
  const Value& reports() const { return context_.reports; }
  std::int64_t report_int(const std::string& key) const {
    const Value* v = context_.reports.find(key);
    if (!v) throw std::logic_error("no report '" + key + "'");
    return v->as_int();
  }
  const std::vector<std::string>& warnings() const { return context_.warnings; }

 private:
  PluginLoader loader_;
  HarnessContext context_;
  Value params_ = Value::make_map();
  PluginPtr<Component> node_;
  PortOwner owner_;
  std::list<std::unique_ptr<PortBase>> ports_;  // destroyed before the node and its library
};

/// The error a node's validation or configuration gives for `params_yaml` ("" if none).
inline std::string configure_error(const std::string& plugin, const std::string& params_yaml) {
  try {
    NodeHarness node(plugin, params_yaml);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

}  // namespace osprey::test
