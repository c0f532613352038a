// mock_hardware_driver: a simulated integrator plant, x += dt * gain * command, with sensor noise.

#include "osprey/families/node_families.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"
#include "seeded_noise.hpp"

namespace {

class MockHardwareDriver final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_hardware_driver";
    d.version = "1.0.0";
    d.description = "Integrator plant: applies the latest command, publishes the noisy state";
    d.default_rate_hz = 200.0;
    d.params = {
        ParamSpec::reals("initial", std::vector<double>{0.0}).describe("initial state (its length is the state size)"),
        ParamSpec::real("gain", 1.0).describe("x_dot = gain * command"),
        osprey::mock::SeededNoise::param("sensor noise, seeded per node"),
    };
    d.reports = {
        {"final_state", "the simulated state at the end"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    x_ = p.get_doubles("initial");
    gain_ = p.get_double("gain");
    noise_.configure(p, context().seed());
  }
  void DoStep(osprey::Time t) override {
    if (last_t_ >= 0) {
      const double dt = osprey::to_seconds(t - last_t_);
      if (const auto u = command_.latest())
        for (std::size_t i = 0; i < x_.size() && i < u->data.size(); ++i) x_[i] += dt * gain_ * u->data[i];
    }
    last_t_ = t;
    auto m = std::make_shared<osprey::msg::Vector>();
    m->stamp = t;
    m->data = x_;
    noise_.add(m->data);
    sensor_.publish(std::move(m));
  }
  void DoDeactivate() override { context().report("final_state", osprey::Value::from_doubles(x_)); }

 private:
  osprey::InputPort<osprey::msg::Vector> command_{*this, "command", "actuator command"};
  osprey::OutputPort<osprey::msg::Vector> sensor_{*this, "sensor", "measured state"};
  std::vector<double> x_;
  double gain_ = 1;
  osprey::mock::SeededNoise noise_;
  osprey::Time last_t_ = -1;
};

}  // namespace

OSPREY_PLUGIN(MockHardwareDriver)
