// mock_source: publishes a scripted or generated vector signal.
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "osprey/component.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"
#include "seeded_noise.hpp"

namespace {

class MockSource final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_source";
    d.version = "1.0.0";
    d.description = "Publishes a constant, ramp, sine or scripted vector; can fail or stop on cue";
    d.default_rate_hz = 100.0;
    d.params = {
        ParamSpec::integer("size", 1).range(1, 100000).describe("vector length"),
        ParamSpec::string("waveform", "constant")
            .one_of({"constant", "ramp", "sine", "script"})
            .describe("signal shape"),
        ParamSpec::real("offset", 0.0).describe("added to every element"),
        ParamSpec::real("amplitude", 1.0).describe("ramp slope [1/s] or sine amplitude"),
        ParamSpec::real("frequency_hz", 1.0).at_least(0).describe("sine frequency"),
        ParamSpec::reals("script", std::vector<double>{}).describe("values published in turn (waveform: script)"),
        osprey::mock::SeededNoise::param("Gaussian noise, seeded per node"),
        ParamSpec::real("fail_at_s", -1.0).describe("throw from step at this time (< 0: never)"),
        ParamSpec::integer("stop_after_steps", 0)
            .at_least(0)
            .describe("request a successful stop after N steps (0: never)"),
    };
    d.reports = {
        {"published", "messages published"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    size_ = static_cast<std::size_t>(p.get_int("size"));
    waveform_ = p.get_string("waveform");
    offset_ = p.get_double("offset");
    amplitude_ = p.get_double("amplitude");
    frequency_ = p.get_double("frequency_hz");
    script_ = p.get_doubles("script");
    fail_at_ = p.get_double("fail_at_s");
    stop_after_ = p.get_int("stop_after_steps");
    if (waveform_ == "script" && script_.empty())
      throw osprey::InputError(p.where("script"), "waveform 'script' needs a non-empty 'script' list");
    noise_.configure(p, context().seed());
  }
  void DoStep(osprey::Time t) override {
    const double s = osprey::to_seconds(t);
    if (fail_at_ >= 0 && s >= fail_at_) throw std::runtime_error("scripted failure (fail_at_s)");
    double value = offset_;
    if (waveform_ == "ramp")
      value += amplitude_ * s;
    else if (waveform_ == "sine")
      value += amplitude_ * std::sin(2 * std::numbers::pi * frequency_ * s);
    else if (waveform_ == "script")
      value += script_[static_cast<std::size_t>(steps_) % script_.size()];
    auto m = std::make_shared<osprey::msg::Vector>();
    m->stamp = t;
    m->data.assign(size_, value);
    noise_.add(m->data);
    out_.publish(std::move(m));
    ++steps_;
    if (stop_after_ > 0 && steps_ >= stop_after_) context().request_stop(true, "stop_after_steps reached");
  }
  void DoDeactivate() override { context().report("published", osprey::Value::from_int(steps_)); }

 private:
  osprey::OutputPort<osprey::msg::Vector> out_{*this, "out", "the signal"};
  std::size_t size_ = 1;
  std::string waveform_;
  double offset_ = 0, amplitude_ = 1, frequency_ = 1, fail_at_ = -1;
  osprey::mock::SeededNoise noise_;
  std::vector<double> script_;
  std::int64_t stop_after_ = 0;
  std::int64_t steps_ = 0;
};

}  // namespace

OSPREY_PLUGIN(MockSource)
