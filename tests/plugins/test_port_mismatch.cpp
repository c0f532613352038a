// A component whose ports disagree with its descriptor: the host reports it when creating it.
#include "osprey/component.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"

namespace {
class PortMismatch final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "test_port_mismatch";
    d.version = "0.0.1";
    d.default_rate_hz = 10;
    d.ports = {osprey::output_spec<osprey::msg::Vector>("out", "declared as Vector")};
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {}
  void DoStep(osprey::Time) override {}

 private:
  osprey::OutputPort<osprey::msg::Scalar> out_{*this, "out"};
};
}  // namespace
OSPREY_PLUGIN(PortMismatch)
