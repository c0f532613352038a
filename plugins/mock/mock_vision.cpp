// mock_vision: reports a scripted object position, with noise and dropped frames.

#include "osprey/families/vision.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"
#include "seeded_noise.hpp"

namespace {

class MockVision final : public osprey::Vision {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_vision";
    d.version = "1.0.0";
    d.description = "Publishes a fixed object position plus seeded noise; drops every k-th frame";
    d.default_rate_hz = 30.0;
    d.params = {
        ParamSpec::reals("position", std::vector<double>{1.0, 0.0, 1.0}).length(3).describe("object position [m]"),
        osprey::mock::SeededNoise::param("position noise [m]"),
        ParamSpec::integer("drop_every", 0).at_least(0).describe("drop every k-th frame (0: never)"),
    };
    d.reports = {
        {"frames", "frames received"},
        {"detections", "detections published"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    position_ = p.get_doubles("position");
    drop_every_ = p.get_int("drop_every");
    noise_.configure(p, context().seed());
  }
  void DoStep(osprey::Time t) override {
    ++frames_;
    if (drop_every_ > 0 && frames_ % drop_every_ == 0) return;
    auto m = std::make_shared<osprey::msg::Vector>();
    m->stamp = t;
    m->data = position_;
    noise_.add(m->data);
    detection_.publish(std::move(m));
    ++published_;
  }
  void DoDeactivate() override {
    context().report("frames", osprey::Value::from_int(frames_));
    context().report("detections", osprey::Value::from_int(published_));
  }

 private:
  osprey::OutputPort<osprey::msg::Vector> detection_{*this, "detection", "object position [m]"};
  std::vector<double> position_;
  osprey::mock::SeededNoise noise_;
  std::int64_t drop_every_ = 0, frames_ = 0, published_ = 0;
};

}  // namespace

OSPREY_PLUGIN(MockVision)
