#include "deployment.hpp"

#include <chrono>
#include <thread>

#include "osprey/core/text.hpp"
#include "osprey/dds/network_config.hpp"
#include "osprey/dds/topic_name.hpp"
#include "osprey/message.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/vector.hpp"

namespace osprey::dds {
namespace {

std::int64_t system_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Deployment::Deployment(const ValidatedGraph& graph, run::NodeSet& nodes, run::Shared& shared, const RunOptions& options)
    : graph_(graph), shared_(shared), process_(options.process) {
  auto logger = shared.make_logger("dds");
  logger_ = logger;
  NetworkConfig config = network_config_or_loopback(options.dds_config);
  if (const auto& security = graph.spec.deploy->security) {
    config.security = identity_files(security->dir, process_);
    logger_->info("DDS Security ({}): identity '{}' of {}", security->protection, process_, security->dir.string());
    security_events_ = std::make_unique<SecurityEventLog>([logger](const std::string& e) { logger->warn("{}", e); });
  }
  run::Shared* s = &shared;
  bridges_ = std::make_unique<BridgeSet>(
      graph.spec.deploy->domain, config, [logger](const std::string& w) { logger->warn("{}", w); },
      [logger, s](const std::string& e) {
        logger->error("{}", e);
        s->request_stop(false, "dds: " + e);
      });
  add_link_monitor(nodes);
  add_command_input(nodes);
  add_bridges(nodes);
}

Deployment::~Deployment() = default;

void Deployment::add_link_monitor(run::NodeSet& nodes) {
  const DeploySpec& deploy = *graph_.spec.deploy;
  LinkMonitor::Options link;
  link.topic = link_topic(graph_.spec.name, deploy.vehicle_id, process_);
  link.process = process_;
  for (const auto& [name, members] : deploy.processes)
    if (name != process_) link.peer_topics.emplace(name, link_topic(graph_.spec.name, deploy.vehicle_id, name));
  link.timeout_s = deploy.failsafe.timeout_s;
  link.period_s = deploy.failsafe.heartbeat_period_s;
  auto logger = logger_;
  LinkMonitor& monitor = bridges_->add_link_monitor(link, [logger](const std::string& i) { logger->info("{}", i); });
  logger_->info("heartbeats on DDS topic {} every {} s, peers lost after {} s", link.topic, link.period_s,
                link.timeout_s);
  for (const auto& [name, topic] : link.peer_topics) logger_->info("heartbeats of '{}' on DDS topic {}", name, topic);
  // A link input gets the heartbeats of the processes its node exchanges messages with (all
  // others if it exchanges none): a third process must not keep a lost vehicle's link fresh.
  const auto watch = [&](InputBase& in, const std::string& node, const std::string& what) {
    std::vector<std::string> peers = bridge_peers(graph_, node);
    logger_->info("heartbeats of {} -> {}",
                  peers.empty() ? std::string("every other process") : text::quoted_list(peers), what);
    monitor.add_link_input(in, std::move(peers));
  };
  // validate_graph checked that these are msg::Scalar inputs.
  if (!deploy.failsafe.node.empty()) {
    const PortRef link_in{deploy.failsafe.node, "link"};
    watch(nodes.input(link_in, msg::Scalar::kTypeName), link_in.node, link_in.str());
    if (auto* status = dynamic_cast<OutputBase*>(nodes.find(deploy.failsafe.node).component->find_port("status"));
        status && status->type().name == msg::FailsafeStatus::kTypeName)
      monitor.follow_status(*status);
  }
  for (const PortRef& ref : deploy.failsafe.link_inputs)
    watch(nodes.input(ref, msg::Scalar::kTypeName), ref.node, ref.str());
}

void Deployment::add_command_input(run::NodeSet& nodes) {
  const DeploySpec& deploy = *graph_.spec.deploy;
  if (!deploy.failsafe.command) return;
  const PortRef& ref = *deploy.failsafe.command;
  Bridge b;
  b.connection.to = ref;
  b.connection.depth = kMissionCommandDepth;
  b.connection.qos.history_depth = kMissionCommandDepth;
  b.type = std::string(msg::MissionCommand::kTypeName);
  b.topic = mission_command_topic(graph_.spec.name, deploy.vehicle_id);
  bridges_->add_input(b, nodes.input(ref, msg::MissionCommand::kTypeName));
  logger_->info("DDS topic {} (osprey mission resume) -> {}", b.topic, ref.str());
}

void Deployment::add_bridges(run::NodeSet& nodes) {
  for (const Bridge& b : graph_.bridges) {
    if (b.from_process == process_) {
      bridges_->add_output(b, nodes.output(b.connection.from, b.type));
      logger_->info("{} -> DDS topic {} ({}, {})", b.connection.from.str(), b.topic, b.type,
                    to_string(b.connection.qos));
    } else if (b.to_process == process_) {
      bridges_->add_input(b, nodes.input(b.connection.to, b.type));
      logger_->info("DDS topic {} -> {} ({}, {})", b.topic, b.connection.to.str(), b.type, to_string(b.connection.qos));
    }
  }
}

std::string Deployment::start_clock() {
  const std::string& clock = graph_.spec.deploy->clock;
  std::string failure;
  if (clock == process_)
    failure = wait_for_peers();
  else if (!clock.empty())
    failure = adopt_clock();
  if (!failure.empty()) return failure;
  // A process that adopted another's clock starts its executor time at that process's epoch
  // (system clock), so that message times (a reference's start) mean the same in both.
  const std::int64_t epoch = system_now() - shared_.now();
  run::Shared* shared = &shared_;
  bridges_->link_monitor()->start([shared] { return shared->now(); }, epoch);
  return {};
}

// The clock owner starts only when every other process is up: a peer that started later would
// adopt a clock already running and miss the messages of its first instants.
std::string Deployment::wait_for_peers() {
  std::vector<std::string> peers;
  for (const auto& [name, members] : graph_.spec.deploy->processes)
    if (name != process_) peers.push_back(name);
  if (peers.empty()) return {};
  logger_->info("waiting for the heartbeats of {} before the clock starts (deploy 'clock': {})",
                text::quoted_list(peers), process_);
  const auto deadline = run::SteadyClock::now() + std::chrono::seconds(kClockWaitS);
  const std::vector<std::string> missing =
      bridges_->link_monitor()->wait_for_peers(peers, std::chrono::seconds(kClockWaitS), shared_.stop);
  if (!missing.empty())
    return "dds: no heartbeat from " + text::quoted_list(missing) + " within " + std::to_string(kClockWaitS) +
           " s; the clock of process '" + process_ + "' (deploy 'clock') starts when every process is up";
  if (std::string failure = wait_for_readers(deadline); !failure.empty()) return failure;
  logger_->info("every process is up: the clock starts");
  shared_.start = run::SteadyClock::now();
  return {};
}

// A peer is up before discovery has matched every data reader to this process's writers, and a
// message written before its reader matched is lost.
std::string Deployment::wait_for_readers(run::SteadyClock::time_point deadline) {
  std::vector<std::string> unmatched = bridges_->unmatched_outputs();
  while (!unmatched.empty() && !shared_.stop.load() && run::SteadyClock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    unmatched = bridges_->unmatched_outputs();
  }
  if (unmatched.empty()) return {};
  return "dds: no reader matched " + text::quoted_list(unmatched) + " within " + std::to_string(kClockWaitS) +
         " s (deploy 'clock': a process starts when every process is up)";
}

std::string Deployment::adopt_clock() {
  const std::string& clock = graph_.spec.deploy->clock;
  LinkMonitor& link = *bridges_->link_monitor();
  link.announce();  // the clock owner waits for this process's heartbeats
  logger_->info("waiting for the clock of process '{}' (its heartbeats)", clock);
  const auto epoch = link.wait_for_epoch(clock, std::chrono::seconds(kClockWaitS), shared_.stop);
  if (!epoch)
    return "dds: no heartbeat from process '" + clock + "' (deploy 'clock') within " + std::to_string(kClockWaitS) +
           " s";
  const auto steady = run::SteadyClock::now();
  shared_.start = steady - std::chrono::nanoseconds(system_now() - *epoch);
  logger_->info("adopted the clock of process '{}': t = {:.3f} s", clock, to_seconds(shared_.now()));
  return wait_for_readers(steady + std::chrono::seconds(kClockWaitS));
}

Value Deployment::report() const { return bridges_->report(); }

}  // namespace osprey::dds
