// A component that adds a port while it configures: its ports then disagree with the descriptor
// the loader built from a fresh instance, and the host refuses it at creation (run and check).
#include <memory>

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
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {
    late_ = std::make_unique<osprey::OutputPort<osprey::msg::Scalar>>(*this, "late", "created in DoConfigure");
  }
  void DoStep(osprey::Time) override {}

 private:
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "a member port"};
  std::unique_ptr<osprey::OutputPort<osprey::msg::Scalar>> late_;
};
}  // namespace
OSPREY_PLUGIN(PortMismatch)
