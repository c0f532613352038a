// A component that reports a key its descriptor does not declare: a broken invariant, so the run
// fails at deactivation naming the key and the declared ones.
#include "osprey/component.hpp"
#include "osprey/plugin.hpp"

namespace {
class UndeclaredReport final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "test_undeclared_report";
    d.version = "0.0.1";
    d.default_rate_hz = 10;
    d.reports = {{"steps", "steps taken"}};
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {}
  void DoStep(osprey::Time) override { ++steps_; }
  void DoDeactivate() override {
    context().report("steps", osprey::Value::from_int(steps_));
    context().report("stpes", osprey::Value::from_int(steps_));
  }

 private:
  std::int64_t steps_ = 0;
};
}  // namespace
OSPREY_PLUGIN(UndeclaredReport)
