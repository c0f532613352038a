// The DDS side of one deployed process (docs/dds.md): for every connection that leaves the
// process a writer that taps the local output, for every connection that enters it a reader that
// delivers into the local input from Cyclone's receive thread. Private to the framework.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "link_monitor.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/port.hpp"
#include "osprey/value.hpp"

namespace osprey::dds {

class BridgeSet {
 public:
  /// `warn` logs; `fail` logs an error and stops the run (QoS mismatch). After a failure the
  /// destructor keeps the endpoints for kFailureLinger, so that the peer's discovery sees the
  /// offending endpoint and fails its run too (otherwise the first side to notice could leave
  /// before the other side matched it).
  static constexpr double kFailureLingerS = 1.0;
  BridgeSet(std::uint32_t domain, const NetworkConfig& config, std::function<void(const std::string&)> warn,
            std::function<void(const std::string&)> fail);
  ~BridgeSet();
  BridgeSet(const BridgeSet&) = delete;
  BridgeSet& operator=(const BridgeSet&) = delete;

  /// Publishes everything `output` publishes on the bridge's topic (one writer per topic).
  void add_output(const Bridge& bridge, OutputBase& output);
  /// Delivers the bridge's topic into `input`.
  void add_input(const Bridge& bridge, InputBase& input);
  /// Starts watching the other processes' heartbeats (LinkMonitor). At most once, before start_link().
  LinkMonitor& add_link_monitor(LinkMonitor::Options options, LinkMonitor::Log info);
  LinkMonitor* link_monitor() const { return link_.get(); }
  /// The outgoing topics that no reader has matched yet (a writer's messages before its readers
  /// match are lost), sorted.
  std::vector<std::string> unmatched_outputs() const;
  /// {topic: {written, write_failures} | {received, rejected}, link: {...}} for the run's reports.
  Value report() const;

 private:
  struct Outgoing;
  struct Incoming;
  Participant participant_;
  std::function<void(const std::string&)> warn_, fail_;
  std::map<std::string, std::unique_ptr<Outgoing>> outgoing_;
  std::vector<std::unique_ptr<Incoming>> incoming_;
  std::unique_ptr<LinkMonitor> link_;
  std::atomic<bool> failed_{false};
};

}  // namespace osprey::dds
