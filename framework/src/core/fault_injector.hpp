// Injected faults at run time (osprey/core/faults.hpp; docs/reliability.md, "Fault injection"),
// applied by the host around a node, whatever its plugin: the executors ask a node's NodeFaults
// before and after each step, and a faulted output's PortGate stands between the node's own port
// and everything connected to it. Private to the framework.
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include "osprey/context.hpp"
#include "osprey/core/faults.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/port.hpp"
#include "run_context.hpp"

namespace osprey::run {

/// A faulted output: taps the node's own port and republishes, after the faults, on a host-owned
/// output of the same type. Readers, the recorder and DDS bridges connect to output(), so they
/// all see what the fault leaves. Runs on the node's thread (its publications and after_step).
class PortGate final : public OutputTap {
 public:
  PortGate(OutputBase& port, const ResolvedNode& node, const Shared& shared, Logger& log);
  void add(FaultRecord& fault) { faults_.push_back(&fault); }
  OutputBase& output() { return proxy_; }
  const std::string& port_name() const { return port_.name(); }

  void on_message(const OutputBase& port, const std::shared_ptr<const void>& message) override;
  /// Publishes the delayed messages that are due at t (after the node's step at t).
  void after_step(Time t);

 private:
  struct Owner final : PortOwner {};
  struct Delayed {
    Time due;
    std::shared_ptr<const void> message;
  };

  OutputBase& port_;
  Owner owner_;
  OutputBase proxy_;
  const ResolvedNode& node_;
  const Shared& shared_;
  Logger& log_;
  std::vector<FaultRecord*> faults_;
  std::vector<Time> next_pass_;  // wrong_rate: per fault, the earliest time the next message passes
  std::deque<Delayed> delayed_;
};

/// A node's faults: the node-level ones (throw_in_step, stall) and its gates.
class NodeFaults {
 public:
  NodeFaults(const Shared& shared, Logger& log) : shared_(shared), log_(log) {}
  void add(FaultRecord& fault) { faults_.push_back(&fault); }
  /// Before the step at t: throws std::runtime_error for throw_in_step; false for a step that a
  /// stall skips (sim time); in real time a stall blocks here (until its end or a stop request).
  bool before_step(Time t);
  void after_step(Time t) {
    for (auto& g : gates) g->after_step(t);
  }
  std::vector<std::unique_ptr<PortGate>> gates;

 private:
  const Shared& shared_;
  Logger& log_;
  std::vector<FaultRecord*> faults_;
};

/// Marks `fault` as having acted at t (the first time: logs "injected fault: ...") and counts it.
void fault_acted(FaultRecord& fault, Time t, Logger& log);

}  // namespace osprey::run
