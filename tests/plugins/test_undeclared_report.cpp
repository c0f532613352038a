// A component that reports a key its descriptor does not declare: a broken invariant, so the run
// fails at deactivation naming the key and the declared ones.
#include "osprey/plugin.hpp"
#include "test_plugin.hpp"

namespace {
struct UndeclaredReport final : osprey::test_plugins::Idle<> {
  static osprey::PluginDescriptor describe() {
    auto d = osprey::test_plugins::named_descriptor("test_undeclared_report");
    d.reports = {{"steps", "steps taken"}};
    return d;
  }
  void DoStep(osprey::Time) override { ++steps_; }
  void DoDeactivate() override {
    context().report("steps", osprey::Value::from_int(steps_));
    context().report("stpes", osprey::Value::from_int(steps_));
  }
  std::int64_t steps_ = 0;
};
}  // namespace
OSPREY_PLUGIN(UndeclaredReport)
