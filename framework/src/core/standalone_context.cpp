#include "osprey/core/standalone_context.hpp"

#include <iostream>
#include <mutex>

#include "osprey/core/graph.hpp"

namespace osprey {

namespace {
class StderrLogger final : public Logger {
 public:
  StderrLogger(std::string name, LogLevel level) : name_(std::move(name)), level_(level) {}
  void log(LogLevel level, std::string_view message) override {
    if (!enabled(level)) return;
    static const char* names[] = {"trace", "debug", "info", "warn", "error", "off"};
    std::cerr << "[" << names[static_cast<int>(level)] << "] [" << name_ << "] " << message << "\n";
  }
  bool enabled(LogLevel level) const override { return level >= level_ && level != LogLevel::Off; }

 private:
  std::string name_;
  LogLevel level_;
};
}  // namespace

struct StandaloneContext::Impl final : PluginFactory {
  PluginLoader* loader = nullptr;
  LogLevel level = LogLevel::Warn;
  std::mutex mutex;
  std::list<Value> validated;  // params handed to plugins; stable addresses
  std::list<StderrLogger> loggers;

 protected:
  RawPluginObject create_raw(const Value& spec, std::string_view interface_name,
                             std::uint32_t interface_version) override {
    std::lock_guard lock(mutex);
    return create_validated_plugin(*loader, spec, interface_name, interface_version, validated);
  }
  friend class StandaloneContext;
};

StandaloneContext::StandaloneContext(PluginLoader& loader, std::string name, LogLevel level, std::uint64_t seed)
    : impl_(std::make_shared<Impl>()),
      name_(std::move(name)),
      seed_(seed),
      reports_(std::make_shared<Value>(Value::make_map())) {
  impl_->loader = &loader;
  impl_->level = level;
}

StandaloneContext::StandaloneContext(std::shared_ptr<Impl> impl, std::string name)
    : impl_(std::move(impl)), name_(std::move(name)), seed_(1), reports_(std::make_shared<Value>(Value::make_map())) {}

StandaloneContext::~StandaloneContext() = default;

Logger& StandaloneContext::logger() {
  std::lock_guard lock(impl_->mutex);
  if (!logger_) {
    impl_->loggers.emplace_back(name_, impl_->level);
    logger_ = &impl_->loggers.back();
  }
  return *logger_;
}

PluginFactory& StandaloneContext::plugins() { return *impl_; }

std::unique_ptr<Context> StandaloneContext::child(std::string_view child) {
  auto c = std::unique_ptr<StandaloneContext>(new StandaloneContext(impl_, name_ + "." + std::string(child)));
  c->seed_ = seed_ ^ std::hash<std::string>{}(c->name_);
  c->reports_ = reports_;
  return c;
}

void StandaloneContext::report(std::string_view key, Value value) {
  std::lock_guard lock(impl_->mutex);
  Value* mine = reports_->find(name_);
  if (!mine) mine = &reports_->set(name_, Value::make_map());
  mine->set(key, std::move(value));
}

}  // namespace osprey
