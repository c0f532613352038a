// tp_scale: multiplies a vector signal by a gain. A complete third-party component: descriptor
// with a parameter schema and ports, lifecycle hooks, the export macro.
#include <osprey/component.hpp>
#include <osprey/messages/vector.hpp>
#include <osprey/plugin.hpp>

namespace {

class Scale final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "tp_scale";
    d.version = "0.3.0";
    d.description = "out = gain * in (third-party example)";
    d.default_rate_hz = 50.0;
    d.params = {osprey::ParamSpec::real("gain", 1.0).range(-100, 100).describe("multiplier")};
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override { gain_ = p.get_double("gain"); }
  void DoStep(osprey::Time t) override {
    const auto m = in_.latest();
    if (!m) return;
    auto o = std::make_shared<osprey::msg::Vector>();
    o->stamp = t;
    for (double x : m->data) o->data.push_back(gain_ * x);
    out_.publish(std::move(o));
  }

 private:
  osprey::InputPort<osprey::msg::Vector> in_{*this, "in", "signal", osprey::Need::Required};
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "scaled signal"};
  double gain_ = 1.0;
};

}  // namespace

OSPREY_PLUGIN(Scale)
