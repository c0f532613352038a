// A component that lists a port in its descriptor as well (the second declaration that the
// member ports replaced): the loader refuses it, naming the rule.
#include "osprey/component.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"

namespace {
class DescriptorPorts final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "test_descriptor_ports";
    d.version = "0.0.1";
    d.default_rate_hz = 10;
    d.ports = {osprey::PortSpec{"out", osprey::PortDirection::Output, "osprey.msg.Vector", false, "listed"}};
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {}
  void DoStep(osprey::Time) override {}

 private:
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "a member port"};
};
}  // namespace
OSPREY_PLUGIN(DescriptorPorts)
