// mock_estimator: first-order low-pass of a measurement, flags stale output.
#include "osprey/families/node_families.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"

namespace {

class MockEstimator final : public osprey::Estimator {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_estimator";
    d.version = "1.0.0";
    d.description = "state = alpha * measurement + (1 - alpha) * state; publishes nothing until a measurement arrives";
    d.default_rate_hz = 100.0;
    d.params = {
        ParamSpec::real("alpha", 1.0).range(0, 1).describe("filter weight of a new measurement"),
        ParamSpec::real("stale_after_s", 0.5)
            .at_least(0)
            .describe("count stale steps when no measurement arrived for this long"),
    };
    d.reports = {
        {"stale_steps", "steps without a fresh measurement"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    alpha_ = p.get_double("alpha");
    stale_after_ = osprey::from_seconds(p.get_double("stale_after_s"));
  }
  void DoStep(osprey::Time t) override {
    bool fresh = false;
    while (auto m = measurement_.take()) {
      fresh = true;
      last_measurement_ = m->stamp;
      if (state_.size() != m->data.size()) state_ = m->data;
      for (std::size_t i = 0; i < state_.size(); ++i) state_[i] = alpha_ * m->data[i] + (1 - alpha_) * state_[i];
    }
    if (last_measurement_ < 0) return;
    if (!fresh && t - last_measurement_ > stale_after_) ++stale_steps_;
    auto out = std::make_shared<osprey::msg::Vector>();
    out->stamp = t;
    out->data = state_;
    output_.publish(std::move(out));
  }
  void DoDeactivate() override { context().report("stale_steps", osprey::Value::from_int(stale_steps_)); }

 private:
  osprey::InputPort<osprey::msg::Vector> measurement_{*this, "measurement", "sensor data", osprey::Need::Required};
  osprey::OutputPort<osprey::msg::Vector> output_{*this, "state", "filtered state"};
  double alpha_ = 1;
  osprey::Time stale_after_ = 0, last_measurement_ = -1;
  std::vector<double> state_;
  std::int64_t stale_steps_ = 0;
};

}  // namespace

OSPREY_PLUGIN(MockEstimator)
