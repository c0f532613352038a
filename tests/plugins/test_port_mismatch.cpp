// A component that adds a port while it configures: its ports then disagree with the descriptor
// the loader built from a fresh instance, and the host refuses it at creation (run and check).
#include <memory>

#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"
#include "test_plugin.hpp"

namespace {
struct PortMismatch final : osprey::test_plugins::Idle<> {
  static osprey::PluginDescriptor describe() { return osprey::test_plugins::named_descriptor("test_port_mismatch"); }
  void DoConfigure(const osprey::Params&) override {
    late_ = std::make_unique<osprey::OutputPort<osprey::msg::Scalar>>(*this, "late", "created in DoConfigure");
  }
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "a member port"};
  std::unique_ptr<osprey::OutputPort<osprey::msg::Scalar>> late_;
};
}  // namespace
OSPREY_PLUGIN(PortMismatch)
