// A controller built against a future Controller interface version: refused before creation.
#include "osprey/families/node_families.hpp"
#include "osprey/plugin.hpp"
#include "test_plugin.hpp"

namespace {
class FutureController final : public osprey::test_plugins::Idle<osprey::Controller> {
 public:
  static constexpr std::uint32_t kInterfaceVersion = 7;
  static osprey::PluginDescriptor describe() { return osprey::test_plugins::named_descriptor("test_bad_interface"); }
};
}  // namespace
OSPREY_PLUGIN(FutureController)
