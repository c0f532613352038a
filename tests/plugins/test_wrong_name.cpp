// A library whose descriptor name differs from its file name.
#include "osprey/component.hpp"
#include "osprey/plugin.hpp"

namespace {
class WrongName final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "something_else";
    d.version = "0.0.1";
    d.default_rate_hz = 10;
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {}
  void DoStep(osprey::Time) override {}
};
}  // namespace
OSPREY_PLUGIN(WrongName)
