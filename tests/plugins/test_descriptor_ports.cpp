// A component that lists a port in its descriptor as well (the second declaration that the
// member ports replaced): the loader refuses it, naming the rule.
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"
#include "test_plugin.hpp"

namespace {
struct DescriptorPorts final : osprey::test_plugins::Idle<> {
  static osprey::PluginDescriptor describe() {
    auto d = osprey::test_plugins::named_descriptor("test_descriptor_ports");
    d.ports = {osprey::PortSpec{"out", osprey::PortDirection::Output, "osprey.msg.Vector", false, "listed"}};
    return d;
  }
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "a member port"};
};
}  // namespace
OSPREY_PLUGIN(DescriptorPorts)
