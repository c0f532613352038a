// A controller built against a future Controller interface version: refused before creation.
#include "osprey/families/controller.hpp"
#include "osprey/plugin.hpp"

namespace {
class FutureController final : public osprey::Controller {
 public:
  static constexpr std::uint32_t kInterfaceVersion = 7;
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "test_bad_interface";
    d.version = "0.0.1";
    d.default_rate_hz = 10;
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {}
  void DoStep(osprey::Time) override {}
};
}  // namespace
OSPREY_PLUGIN(FutureController)
