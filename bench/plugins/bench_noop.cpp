// bench_noop: a node whose step does nothing but count, so BM_ExecutorTick measures the
// sim-time executor's own overhead per node step (release heap, clock store, virtual step).
#include "osprey/component.hpp"
#include "osprey/plugin.hpp"

namespace {

class BenchNoop final : public osprey::Component {
 public:
  static osprey::PluginDescriptor describe() {
    osprey::PluginDescriptor d;
    d.name = "bench_noop";
    d.version = "1.0.0";
    d.description = "Does nothing in step (benchmark of the executor's per-step overhead)";
    d.default_rate_hz = 1000.0;
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params&) override {}
  void DoStep(osprey::Time) override { ++steps_; }

 private:
  std::uint64_t steps_ = 0;
};

}  // namespace

OSPREY_PLUGIN(BenchNoop)
