// mock_sink: records what it receives and checks expectations when the run ends.
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "osprey/component.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/plugin.hpp"

namespace {

class MockSink final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_sink";
    d.version = "1.0.0";
    d.description = "Receives vectors, records them, asserts counts and last value at the end (GXF-style test node)";
    d.default_rate_hz = 100.0;
    d.params = {
        ParamSpec::integer("expect_min_messages", 0).at_least(0).describe("fail unless at least this many arrived"),
        ParamSpec::integer("expect_max_messages", -1).at_least(-1).describe("fail if more arrived (-1: no limit)"),
        ParamSpec::reals("expect_last", std::vector<double>{}).describe("expected last vector (empty: not checked)"),
        ParamSpec::real("tolerance", 1e-9).at_least(0).describe("for expect_last"),
        ParamSpec::integer("stop_after_messages", 0).at_least(0).describe("request a successful stop after N messages"),
        ParamSpec::boolean("drain", true).describe("consume every queued message (true) or only look at the latest"),
    };
    d.reports = {
        {"received", "messages received"},
        {"steps", "steps taken"},
        {"last", "data of the last message"},
        {"dropped", "messages dropped by the input queue"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    min_ = p.get_int("expect_min_messages");
    max_ = p.get_int("expect_max_messages");
    expect_last_ = p.get_doubles("expect_last");
    tolerance_ = p.get_double("tolerance");
    stop_after_ = p.get_int("stop_after_messages");
    drain_ = p.get_bool("drain");
  }
  void DoStep(osprey::Time) override {
    ++steps_;
    if (drain_) {
      while (auto m = in_.take()) record(*m);
    } else if (auto m = in_.latest(); m && m->stamp != last_stamp_) {
      record(*m);
    }
    if (stop_after_ > 0 && received_ >= stop_after_) context().request_stop(true, "stop_after_messages reached");
  }
  void DoDeactivate() override {
    context().report("received", osprey::Value::from_int(received_));
    context().report("steps", osprey::Value::from_int(steps_));
    context().report("last", osprey::Value::from_doubles(last_));
    context().report("dropped", osprey::Value::from_int(static_cast<std::int64_t>(in_.dropped())));
    std::ostringstream why;
    if (received_ < min_)
      why << "received " << received_ << " messages, expected at least " << min_;
    else if (max_ >= 0 && received_ > max_)
      why << "received " << received_ << " messages, expected at most " << max_;
    else if (!expect_last_.empty()) {
      bool ok = last_.size() == expect_last_.size();
      for (std::size_t i = 0; ok && i < last_.size(); ++i) ok = std::abs(last_[i] - expect_last_[i]) <= tolerance_;
      if (!ok) {
        why << "last message [";
        for (std::size_t i = 0; i < last_.size(); ++i) why << (i ? ", " : "") << last_[i];
        why << "] differs from expect_last";
      }
    }
    if (!why.str().empty()) throw std::runtime_error("expectation failed: " + why.str());
  }

 private:
  void record(const osprey::msg::Vector& m) {
    ++received_;
    last_ = m.data;
    last_stamp_ = m.stamp;
  }
  osprey::InputPort<osprey::msg::Vector> in_{*this, "in", "the signal to record"};
  std::int64_t min_ = 0, max_ = -1, stop_after_ = 0, received_ = 0, steps_ = 0;
  std::vector<double> expect_last_, last_;
  double tolerance_ = 1e-9;
  bool drain_ = true;
  osprey::Time last_stamp_ = -1;
};

}  // namespace

OSPREY_PLUGIN(MockSink)
