// A component with two member ports of one name: the loader refuses it before it creates a node.
#include "osprey/component.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"
#include "test_plugin.hpp"

namespace {
class PortTwice final : public osprey::test_plugins::Idle<osprey::Component> {
 public:
  static osprey::PluginDescriptor describe() { return osprey::test_plugins::named_descriptor("test_port_twice"); }

 private:
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "first"};
  osprey::OutputPort<osprey::msg::Scalar> also_out_{*this, "out", "second, of another type"};
};
}  // namespace
OSPREY_PLUGIN(PortTwice)
