// The DDS side of one deployed process's run (graph `deploy:`, docs/dds.md): the bridges of the
// connections that cross the process boundary, the heartbeats and link inputs, the resume-command
// input, and the agreement on the deployment's clock. Private to the framework.
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>
#include <vector>

#include "../core/node_set.hpp"
#include "../core/run_context.hpp"
#include "bridge_set.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/value.hpp"
#include "security_events.hpp"

namespace osprey::dds {

class Deployment {
 public:
  /// How long a process waits for the heartbeats that start its clock (deploy 'clock').
  static constexpr int kClockWaitS = 60;

  /// Creates the DDS writers and readers of process `options.process` and wires them to the
  /// nodes' ports. Before activation.
  Deployment(const ValidatedGraph& graph, run::NodeSet& nodes, run::Shared& shared, const RunOptions& options);
  ~Deployment();
  Deployment(const Deployment&) = delete;
  Deployment& operator=(const Deployment&) = delete;

  /// After activation, before the first step: agrees on the clock and starts the heartbeats.
  /// With `clock: PROCESS`, PROCESS waits for the heartbeats of every other process, and for a
  /// matched reader on each of its outgoing topics, before its clock starts (so that nobody misses
  /// its first messages); the others adopt its clock, then wait for their own readers likewise.
  /// Returns the reason the run cannot start, or an empty string.
  std::string start_clock();
  /// {topic: {...}, link: {...}} for the run's reports.
  Value report() const;

 private:
  void add_link_monitor(run::NodeSet& nodes);
  void add_command_input(run::NodeSet& nodes);
  void add_bridges(run::NodeSet& nodes);
  std::string wait_for_peers();
  std::string adopt_clock();
  /// Waits until every outgoing topic has a matched reader; the failure, or an empty string.
  std::string wait_for_readers(run::SteadyClock::time_point deadline);

  const ValidatedGraph& graph_;
  run::Shared& shared_;
  std::string process_;
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<SecurityEventLog> security_events_;  // before bridges_: outlives the participant
  std::unique_ptr<BridgeSet> bridges_;
};

}  // namespace osprey::dds
