// A component with two member ports of one name: the loader refuses it before it creates a node.
#include "osprey/component.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"

namespace {
class PortTwice final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "test_port_twice";
    d.version = "0.0.1";
    d.default_rate_hz = 10;
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {}
  void DoStep(osprey::Time) override {}

 private:
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "first"};
  osprey::OutputPort<osprey::msg::Scalar> also_out_{*this, "out", "second, of another type"};
};
}  // namespace
OSPREY_PLUGIN(PortTwice)
