// osprey topics / echo (introspection of a running deployment), and the hidden dds-echo (the
// far end of round-trip tests and benchmarks). All on the loopback config unless --dds-config.
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "command.hpp"
#include "numbers.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/core/text.hpp"
#include "osprey/dds/codec.hpp"
#include "osprey/dds/introspection.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/dds/security.hpp"
#include "osprey/dds/topic_name.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/value.hpp"

namespace osprey::cli {
namespace {

using namespace std::chrono_literals;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

void install_stop_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

struct DomainArgs {
  std::uint32_t domain = 0;
  std::string dds_config;
  std::string identity;
};

constexpr const char* kIdentityHelp =
    "DDS Security identity DIR/NAME (DIR/NAME.cert.pem, ... made by scripts/osprey-dev certs; docs/security.md)";

/// The network config with the identity's security files (none: an unsecured participant).
dds::NetworkConfig with_identity(dds::NetworkConfig config, const std::string& identity) {
  if (!identity.empty()) config.security = dds::identity_from_argument(identity);
  return config;
}

void add_domain_options(CLI::App& sub, DomainArgs& a) {
  sub.add_option("--domain", a.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 230));
  sub.add_option("--dds-config", a.dds_config, "DDS network config (configs/dds/*.yaml); default: loopback only")
      ->check(CLI::ExistingFile);
  sub.add_option("--identity", a.identity, kIdentityHelp);
}

dds::NetworkConfig network_config(const DomainArgs& a) {
  return with_identity(dds::network_config_or_loopback(a.dds_config), a.identity);
}

std::string qos_text(const std::vector<dds::EndpointInfo>& endpoints) {
  std::string out;
  for (const auto& e : endpoints) {
    const std::string q = dds::to_string(e.qos);
    if (out.find(q) == std::string::npos) out += (out.empty() ? "" : " | ") + q;
  }
  return out;
}

// ---- osprey topics ----
struct TopicsArgs {
  DomainArgs domain;
  double wait_s = 1.0;
  std::string prefix;
  bool json = false;
};

int topics(const TopicsArgs& a) {
  const dds::Participant participant(a.domain.domain, network_config(a.domain));
  auto found = dds::discover_topics(participant, std::chrono::nanoseconds(static_cast<std::int64_t>(a.wait_s * 1e9)));
  std::erase_if(found, [&](const dds::TopicInfo& t) { return t.name.rfind(a.prefix, 0) != 0; });
  if (a.json) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const auto& t : found) {
      nlohmann::ordered_json j;
      j["topic"] = t.name;
      j["dds_type"] = t.dds_type;
      j["type"] = t.message_type;
      const auto endpoints = [](const std::vector<dds::EndpointInfo>& es) {
        nlohmann::ordered_json arr = nlohmann::ordered_json::array();
        for (const auto& e : es) arr.push_back({{"participant", e.participant}, {"qos", dds::to_string(e.qos)}});
        return arr;
      };
      j["writers"] = endpoints(t.writers);
      j["readers"] = endpoints(t.readers);
      list.push_back(j);
    }
    std::cout << list.dump(2) << "\n";
    return 0;
  }
  if (found.empty()) {
    std::cout << "no topics on domain " << a.domain.domain << "\n";
    return 0;
  }
  for (const auto& t : found) {
    std::cout << t.name << "\n  type: " << (t.message_type.empty() ? t.dds_type : t.message_type)
              << "\n  writers: " << t.writers.size() << (t.writers.empty() ? "" : " (" + qos_text(t.writers) + ")")
              << "\n  readers: " << t.readers.size() << (t.readers.empty() ? "" : " (" + qos_text(t.readers) + ")")
              << "\n";
  }
  return 0;
}

// ---- osprey echo ----
struct EchoArgs {
  DomainArgs domain;
  std::string topic;
  std::string type;
  std::size_t count = 0;
  double duration_s = 0;
  double wait_s = 5.0;
  double timeout_s = 10.0;  ///< the longest wait for a sample; 0: forever
};

/// The message type of `topic` from its writers (osprey topics carry osprey types).
std::string type_of_topic(const dds::Participant& participant, const std::string& topic, double wait_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  std::vector<std::string> names;
  while (true) {
    const auto found = dds::discover_topics(participant, 200ms);
    names.clear();
    for (const auto& t : found) {
      if (t.name == topic) {
        if (t.message_type.empty())
          throw InputError("topic '" + topic + "' carries '" + t.dds_type + "', not an osprey message type");
        return t.message_type;
      }
      names.push_back(t.name);
    }
    if (std::chrono::steady_clock::now() >= deadline || g_stop.load()) break;
  }
  throw InputError("no writer of topic '" + topic + "' found on the domain within " + std::to_string(wait_s) + " s" +
                   text::did_you_mean(topic, names) + "; give --type to wait for one");
}

int echo(const EchoArgs& a) {
  install_stop_handlers();
  if (!dds::valid_topic_name(a.topic)) throw InputError("'" + a.topic + "' is not a DDS topic name ([A-Za-z0-9_/])");
  const dds::Participant participant(a.domain.domain, network_config(a.domain));
  const std::string type = a.type.empty() ? type_of_topic(participant, a.topic, a.wait_s) : a.type;
  // Requests the least (best effort, volatile, no deadline): matches any writer.
  dds::QosSpec qos;
  qos.reliability = dds::QosSpec::Reliability::kBestEffort;
  qos.history_depth = 100;
  dds::MessageReader reader(participant, a.topic, type, qos);
  const auto start = std::chrono::steady_clock::now();
  auto last_sample = start;
  std::size_t printed = 0;
  bool timed_out = false;
  while (!g_stop.load() && (a.count == 0 || printed < a.count)) {
    const auto now = std::chrono::steady_clock::now();
    if (a.duration_s > 0 && now - start > std::chrono::duration<double>(a.duration_s)) break;
    if (a.timeout_s > 0 && now - last_sample > std::chrono::duration<double>(a.timeout_s)) {
      timed_out = true;
      break;
    }
    reader.wait(100ms);
    const std::size_t before = printed;
    reader.take([&](std::shared_ptr<const void> m) {
      if (a.count != 0 && printed >= a.count) return;
      std::cout << reader.codec().to_json(m.get()) << "\n";
      ++printed;
    });
    if (printed != before) last_sample = std::chrono::steady_clock::now();
    std::cout.flush();
  }
  if (reader.rejected() > 0)
    std::cerr << "echo: rejected " << reader.rejected() << " invalid sample(s): " << reader.last_rejection() << "\n";
  if (timed_out) {
    std::cerr << "error: no sample on topic '" << a.topic << "' for " << format_significant(a.timeout_s) << " s ("
              << printed << (a.count ? " of " + std::to_string(a.count) : std::string()) << " received): is its writer "
              << "running? (--timeout S sets the wait, 0 waits forever)\n";
    return 1;
  }
  return 0;
}

// ---- osprey dds-echo (hidden) ----
struct DdsEchoArgs {
  DomainArgs domain;
  std::string in;
  std::string out;
  std::string type;
  double idle_timeout_s = 30.0;
  std::int32_t history = 1;
};

int dds_echo(const DdsEchoArgs& a) {
  install_stop_handlers();
  const dds::Participant participant(a.domain.domain, network_config(a.domain));
  dds::QosSpec qos;  // reliable; keep last 1 suits a ping-pong (one message in flight)
  qos.history_depth = a.history;
  dds::MessageWriter writer(participant, a.out, a.type, qos);
  const auto reply = [&](std::shared_ptr<const void> m) { writer.write(m.get()); };
  std::atomic<std::int64_t> last_ns{std::chrono::steady_clock::now().time_since_epoch().count()};
  const auto idle = [&] {
    const auto since = std::chrono::steady_clock::now().time_since_epoch() - std::chrono::nanoseconds(last_ns.load());
    if (since <= std::chrono::duration<double>(a.idle_timeout_s)) return false;
    std::cerr << "dds-echo: no message for " << a.idle_timeout_s << " s, exiting\n";
    return true;
  };
  const auto touch = [&] { last_ns.store(std::chrono::steady_clock::now().time_since_epoch().count()); };
  if (a.history > 0) {
    // Keep-last (ping-pong): reply from Cyclone's receive thread, no thread handoff (as ddsperf's
    // pong). A keep-last writer never waits for acknowledgements, so this cannot block receiving.
    const dds::MessageReader reader(participant, a.in, a.type, qos, dds::IncompatibleQosHandler{},
                                    [&](std::shared_ptr<const void> m) {
                                      reply(std::move(m));
                                      touch();
                                    });
    std::cout << "ready" << std::endl;
    while (!g_stop.load() && !idle()) std::this_thread::sleep_for(50ms);
  } else {
    // Keep-all: a reliable writer may wait for acknowledgements, which the receive thread brings;
    // reply from this thread.
    dds::MessageReader reader(participant, a.in, a.type, qos);
    std::cout << "ready" << std::endl;
    while (!g_stop.load() && !idle())
      if (reader.wait(100ms) && reader.take(reply) > 0) touch();
  }
  return g_stop.load() ? 0 : 1;
}

// ---- osprey mission resume ----
struct ResumeArgs {
  std::string graph;
  std::string vehicle;
  std::optional<std::uint32_t> domain;
  std::string dds_config;
  std::string identity;
  double wait_s = 10.0;
};

/// Publishes one resume command (msg::MissionCommand kResume) on osprey/<graph>/<vehicle>/_mission/command, the
/// topic the deployed process feeds into `deploy.failsafe.command`; waits for its reader and for
/// the acknowledgement.
int mission_resume(const ResumeArgs& a) {
  const GraphSpec spec = parse_graph(a.graph);
  if (!spec.deploy) throw InputError(a.graph + ": 'mission resume' needs a graph with a 'deploy:' section");
  if (!spec.deploy->failsafe.command)
    throw InputError(a.graph + ": its deploy section names no 'failsafe: {command: NODE.PORT}' input to resume");
  const std::string vehicle = a.vehicle.empty() ? spec.deploy->vehicle_id : a.vehicle;
  const std::uint32_t domain = a.domain ? *a.domain : spec.deploy->domain;
  const std::string topic = dds::mission_command_topic(spec.name, vehicle);
  if (spec.deploy->security && a.identity.empty()) {
    std::string owner = "PROCESS";
    for (const auto& [process, nodes] : spec.deploy->processes)
      for (const auto& n : nodes)
        if (n.first == spec.deploy->failsafe.command->node) owner = process;
    throw InputError(a.graph + ": the deployment is secured (deploy 'security'): give --identity DIR/NAME, the " +
                     "identity of the process that runs " + spec.deploy->failsafe.command->str() + " (--identity " +
                     (spec.deploy->security->dir / owner).string() + ")");
  }
  const dds::Participant participant(domain, with_identity(dds::network_config_or_loopback(a.dds_config), a.identity));
  dds::QosSpec qos;
  qos.history_depth = dds::kMissionCommandDepth;
  const dds::MessageWriter writer(participant, topic, msg::MissionCommand::kTypeName, qos);
  const auto wait = std::chrono::nanoseconds(static_cast<std::int64_t>(a.wait_s * 1e9));
  if (!writer.writer().wait_for_readers(1, wait)) {
    std::cerr << "error: no process reads " << topic << " (domain " << domain << ") within " << a.wait_s
              << " s: is the process with " << spec.deploy->failsafe.command->str() << " running for vehicle '"
              << vehicle << "'?\n";
    return 1;
  }
  msg::MissionCommand command;
  command.command = msg::MissionCommand::kResume;
  command.stamp =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  writer.write(&command);
  if (dds_wait_for_acks(writer.writer().handle(), static_cast<dds_duration_t>(wait.count())) != DDS_RETCODE_OK) {
    std::cerr << "error: the resume command on " << topic << " was not acknowledged within " << a.wait_s << " s\n";
    return 1;
  }
  std::cout << "resume sent to " << topic << " (" << spec.deploy->failsafe.command->str() << ")\n";
  return 0;
}

}  // namespace

void add_dds_commands(CLI::App& app, Action& selected) {
  static ResumeArgs resume_args;
  CLI::App* mission_cmd = app.add_subcommand("mission", "Commands to a deployed mission (docs/dds.md)");
  mission_cmd->require_subcommand(1);
  CLI::App* resume_cmd = add_command(
      *mission_cmd, "resume", "Resume a mission whose vehicle holds on board after a lost link (deploy failsafe)",
      selected, [] { return mission_resume(resume_args); });
  resume_cmd->add_option("graph", resume_args.graph, "The deployed graph (its name, domain and vehicle_id)")
      ->required()
      ->check(CLI::ExistingFile);
  resume_cmd->add_option("--vehicle", resume_args.vehicle, "Vehicle id (default: the graph's deploy vehicle_id)");
  resume_cmd->add_option("--domain", resume_args.domain, "DDS domain id (default: the graph's deploy domain)")
      ->check(CLI::Range(0, 230));
  resume_cmd
      ->add_option("--dds-config", resume_args.dds_config,
                   "DDS network config (configs/dds/*.yaml); default: loopback only")
      ->check(CLI::ExistingFile);
  resume_cmd->add_option("--identity", resume_args.identity, kIdentityHelp);
  resume_cmd->add_option("--wait", resume_args.wait_s, "Seconds to wait for the mission's reader (default 10)")
      ->check(seconds_option(limits::kMaxWaitSeconds));

  static TopicsArgs topics_args;
  CLI::App* topics_cmd =
      add_command(app, "topics", "List the DDS topics of a running deployment (types, QoS, writers, readers)", selected,
                  [] { return topics(topics_args); });
  add_domain_options(*topics_cmd, topics_args.domain);
  topics_cmd->add_option("--wait", topics_args.wait_s, "Seconds to discover the domain first (default 1)")
      ->check(seconds_option(60.0, true));
  topics_cmd->add_option("--prefix", topics_args.prefix,
                         "Only topics whose name starts with this (e.g. osprey/GRAPH/)");
  topics_cmd->add_flag("--json", topics_args.json, "Print JSON");

  static EchoArgs echo_args;
  CLI::App* echo_cmd = add_command(app, "echo", "Print the samples of a DDS topic as JSON lines", selected,
                                   [] { return echo(echo_args); });
  echo_cmd->add_option("topic", echo_args.topic, "Topic name, e.g. osprey/GRAPH/VEHICLE/NODE/PORT")->required();
  add_domain_options(*echo_cmd, echo_args.domain);
  echo_cmd->add_option("--type", echo_args.type, "Message type (default: from the topic's writers)");
  echo_cmd->add_option("--count", echo_args.count, "Exit after this many samples")
      ->check(integer_option(1, 1000000000));
  echo_cmd->add_option("--duration", echo_args.duration_s, "Exit after this many seconds")
      ->check(seconds_option(limits::kMaxRunSeconds));
  echo_cmd->add_option("--wait", echo_args.wait_s, "Seconds to wait for a writer when --type is not given (default 5)")
      ->check(seconds_option(limits::kMaxWaitSeconds));
  echo_cmd
      ->add_option("--timeout", echo_args.timeout_s,
                   "Exit 1 when no sample arrives for this many seconds (default 10; 0: wait forever)")
      ->check(seconds_option(limits::kMaxWaitSeconds, true));

  static DdsEchoArgs dds_echo_args;
  CLI::App* dds_echo_cmd = add_command(app, "dds-echo", "", selected, [] { return dds_echo(dds_echo_args); });
  dds_echo_cmd->group("");  // hidden: the far end of round-trip tests and benchmarks
  add_domain_options(*dds_echo_cmd, dds_echo_args.domain);
  dds_echo_cmd->add_option("--in", dds_echo_args.in, "Topic to read")->required();
  dds_echo_cmd->add_option("--out", dds_echo_args.out, "Topic to write every message back to")->required();
  dds_echo_cmd->add_option("--type", dds_echo_args.type, "Message type, e.g. osprey.msg.MultibodyState")->required();
  dds_echo_cmd->add_option("--idle-timeout", dds_echo_args.idle_timeout_s, "Exit 1 after this long without a message")
      ->check(seconds_option(limits::kMaxWaitSeconds));
  dds_echo_cmd->add_option("--history", dds_echo_args.history, "History depth of both ends, 0: keep all (default 1)")
      ->check(CLI::Range(0, 100000));
}

}  // namespace osprey::cli
