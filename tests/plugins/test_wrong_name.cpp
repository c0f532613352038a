// A library whose descriptor name differs from its file name.
#include "osprey/component.hpp"
#include "osprey/plugin.hpp"
#include "test_plugin.hpp"

namespace {
class WrongName final : public osprey::test_plugins::Idle<osprey::Component> {
 public:
  static osprey::PluginDescriptor describe() { return osprey::test_plugins::named_descriptor("something_else"); }
};
}  // namespace
OSPREY_PLUGIN(WrongName)
