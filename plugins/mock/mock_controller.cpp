// mock_controller: proportional tracking of a reference, the shape of a real controller node.
#include <algorithm>

#include "osprey/families/node_families.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"

namespace {

class MockController final : public osprey::Controller {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_controller";
    d.version = "1.0.0";
    d.description = "command = clamp(kp (reference - state), +-limit); holds zero until both inputs arrived";
    d.default_rate_hz = 250.0;
    d.params = {
        ParamSpec::real("kp", 1.0).range(0, 1e6).describe("proportional gain"),
        ParamSpec::real("limit", 1e9).at_least(0).describe("command magnitude limit per element"),
    };
    d.reports = {
        {"calls", "steps that computed a command"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    kp_ = p.get_double("kp");
    limit_ = p.get_double("limit");
  }
  void DoStep(osprey::Time t) override {
    ++calls_;
    const auto ref = reference_.latest();
    const auto state = state_.latest();
    auto cmd = std::make_shared<osprey::msg::Vector>();
    cmd->stamp = t;
    if (ref && state) {
      const std::size_t n = std::min(ref->data.size(), state->data.size());
      cmd->data.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        cmd->data[i] = std::clamp(kp_ * (ref->data[i] - state->data[i]), -limit_, limit_);
    }
    command_.publish(std::move(cmd));
  }
  void DoDeactivate() override { context().report("calls", osprey::Value::from_int(calls_)); }

 private:
  osprey::InputPort<osprey::msg::Vector> reference_{*this, "reference", "desired state", osprey::Need::Required};
  osprey::InputPort<osprey::msg::Vector> state_{*this, "state", "estimated state", osprey::Need::Required};
  osprey::OutputPort<osprey::msg::Vector> command_{*this, "command", "actuator command"};
  double kp_ = 1, limit_ = 1e9;
  std::int64_t calls_ = 0;
};

}  // namespace

OSPREY_PLUGIN(MockController)
