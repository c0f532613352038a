#include "osprey/framework/runtime.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <list>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "../dds/bridge_set.hpp"
#include "osprey/component.hpp"
#include "osprey/framework/dds/topic_name.hpp"
#include "osprey/framework/plugin_loader.hpp"
#include "osprey/framework/recorder.hpp"
#include "osprey/framework/text.hpp"
#include "osprey/message.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/vector.hpp"

namespace osprey {
namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

namespace {

spdlog::level::level_enum to_spdlog(const std::string& level) {
  if (level == "trace") return spdlog::level::trace;
  if (level == "debug") return spdlog::level::debug;
  if (level == "warn") return spdlog::level::warn;
  if (level == "error") return spdlog::level::err;
  if (level == "off") return spdlog::level::off;
  return spdlog::level::info;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

/// Everything the contexts of one run share.
struct Shared {
  bool real_time = false;
  std::atomic<Time> sim_now{0};
  SteadyClock::time_point start = SteadyClock::now();
  std::uint64_t seed = 0;
  std::string output_dir;
  std::vector<spdlog::sink_ptr> sinks;
  PluginLoader* loader = nullptr;

  std::mutex mutex;  // guards the fields below
  std::atomic<bool> stop{false};
  bool stop_success = true;
  std::string stop_reason;
  Value reports = Value::make_map();

  Time now() const {
    if (!real_time) return sim_now.load(std::memory_order_relaxed);
    return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now() - start).count();
  }
  void request_stop(bool success, std::string reason) {
    std::lock_guard lock(mutex);
    if (stop.load()) return;  // the first reason wins
    stop_success = success;
    stop_reason = std::move(reason);
    stop.store(true);
  }
};

class SpdLogger final : public Logger {
 public:
  SpdLogger(std::shared_ptr<spdlog::logger> logger, const Shared& shared)
      : logger_(std::move(logger)), shared_(shared) {}
  void log(LogLevel level, std::string_view message) override {
    const auto l = static_cast<spdlog::level::level_enum>(static_cast<int>(level));
    if (!logger_->should_log(l)) return;
    // Every line carries the executor's clock, never only the wall clock.
    logger_->log(l, "t={:.3f} {}", to_seconds(shared_.now()), message);
  }
  bool enabled(LogLevel level) const override {
    return logger_->should_log(static_cast<spdlog::level::level_enum>(static_cast<int>(level)));
  }

 private:
  std::shared_ptr<spdlog::logger> logger_;
  const Shared& shared_;
};

class Factory final : public PluginFactory {
 public:
  explicit Factory(PluginLoader& loader) : loader_(loader) {}

 protected:
  // Specs from the graph were validated at load; specs a plugin builds itself (a problem file's
  // model) are validated here. Validation is idempotent.
  RawPluginObject create_raw(const Value& spec, std::string_view interface_name,
                             std::uint32_t interface_version) override {
    std::lock_guard lock(mutex_);
    return create_validated_plugin(loader_, spec, interface_name, interface_version, validated_);
  }

 private:
  PluginLoader& loader_;
  std::mutex mutex_;
  std::list<Value> validated_;  // params handed to plugins; stable addresses
};

class ContextImpl final : public Context {
 public:
  ContextImpl(std::string name, Shared& shared, spdlog::level::level_enum level, double rate_hz)
      : name_(std::move(name)), shared_(shared), factory_(*shared.loader), level_(level), rate_hz_(rate_hz) {
    auto logger = std::make_shared<spdlog::logger>(name_, shared.sinks.begin(), shared.sinks.end());
    logger->set_level(level);
    logger_ = std::make_unique<SpdLogger>(std::move(logger), shared);
    seed_ = splitmix64(shared.seed ^ fnv1a(name_));
  }
  const std::string& name() const override { return name_; }
  Logger& logger() override { return *logger_; }
  Time now() const override { return shared_.now(); }
  std::uint64_t seed() const override { return seed_; }
  bool real_time() const override { return shared_.real_time; }
  double rate_hz() const override { return rate_hz_; }
  const std::string& output_dir() const override { return shared_.output_dir; }
  PluginFactory& plugins() override { return factory_; }
  std::unique_ptr<Context> child(std::string_view child) override {
    return std::make_unique<ContextImpl>(name_ + "." + std::string(child), shared_, level_, rate_hz_);
  }
  void request_stop(bool success, std::string_view reason) override {
    shared_.request_stop(success, name_ + ": " + std::string(reason));
  }
  void report(std::string_view key, Value value) override {
    std::lock_guard lock(shared_.mutex);
    Value* mine = shared_.reports.find(name_);
    if (!mine) mine = &shared_.reports.set(name_, Value::make_map());
    mine->set(key, std::move(value));
  }

 private:
  std::string name_;
  Shared& shared_;
  Factory factory_;
  spdlog::level::level_enum level_;
  double rate_hz_;
  std::unique_ptr<SpdLogger> logger_;
  std::uint64_t seed_ = 0;
};

struct Node {
  const ResolvedNode* resolved = nullptr;
  std::unique_ptr<ContextImpl> context;
  PluginPtr<Component> component;
  NodeStats stats;
  double total_step_s = 0.0;
};

std::string describe(const Node& n) {
  return "node '" + n.resolved->spec->name + "' (plugin '" + n.resolved->plugin->descriptor->name + "')";
}

void check_ports(const Node& n) {
  const PluginDescriptor& d = *n.resolved->plugin->descriptor;
  for (const PortSpec& p : d.ports) {
    const PortBase* port = n.component->find_port(p.name);
    if (!port || port->direction() != p.direction || port->type().name != p.type)
      throw std::runtime_error(describe(n) + " is inconsistent with its descriptor: port '" + p.name + "' (" + p.type +
                               ") is declared but the component " +
                               (port ? "has it with another type or direction" : "does not have it"));
  }
  for (const PortBase* port : n.component->ports())
    if (!d.find_port(port->name()))
      throw std::runtime_error(describe(n) + " has port '" + port->name() + "' that its descriptor does not declare");
}

}  // namespace

struct Runtime::Impl {
  ValidatedGraph graph;
  RunOptions options;
  Shared shared;
  std::vector<Node> nodes;  // declaration order
  std::unique_ptr<Recorder> recorder;
  std::unique_ptr<dds::BridgeSet> bridges;  // before the nodes go: its readers deliver into inputs
  std::shared_ptr<spdlog::logger> dds_logger;
  bool activated = false;

  RunResult run_sim(Time end);
  RunResult run_real_time(Time end);
  void deactivate_all(RunResult& result);
};

Runtime::Runtime(ValidatedGraph graph, PluginLoader& loader, RunOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.graph = std::move(graph);
  m.options = std::move(options);
  m.shared.real_time = m.options.real_time;
  m.shared.seed = m.graph.spec.seed;
  m.shared.loader = &loader;
  m.shared.output_dir = m.options.output_dir.string();
  if (m.options.log_to_stderr) {
    auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    sink->set_pattern("[%^%l%$] [%n] %v");
    m.shared.sinks.push_back(sink);
  }
  if (!m.options.output_dir.empty()) {
    std::error_code ec;
    fs::create_directories(m.options.output_dir, ec);
    if (ec) throw InputError("cannot create output directory '" + m.options.output_dir.string() + "': " + ec.message());
    auto file_sink =
        std::make_shared<spdlog::sinks::basic_file_sink_mt>((m.options.output_dir / "osprey.log").string(), true);
    file_sink->set_pattern("[%l] [%n] %v");
    m.shared.sinks.push_back(file_sink);
  }

  m.nodes.resize(m.graph.nodes.size());
  for (std::size_t i = 0; i < m.graph.nodes.size(); ++i) {
    Node& n = m.nodes[i];
    n.resolved = &m.graph.nodes[i];
    const NodeSpec& spec = *n.resolved->spec;
    std::string level = m.options.log_level;
    if (!spec.log_level.empty()) level = spec.log_level;
    if (auto it = m.options.node_log_levels.find(spec.name); it != m.options.node_log_levels.end()) level = it->second;
    n.context = std::make_unique<ContextImpl>(spec.name, m.shared, to_spdlog(level), n.resolved->rate_hz);
    n.stats.name = spec.name;
    n.stats.plugin = spec.plugin;
    RawPluginObject raw = loader.create(spec.plugin, Component::kInterfaceName, Component::kInterfaceVersion);
    n.component = PluginPtr<Component>(static_cast<Component*>(raw.object), PluginDeleter<Component>{raw.library});
    check_ports(n);
    try {
      n.component->configure(Params(n.resolved->params), *n.context);
    } catch (const InputError& e) {
      throw InputError(describe(n) + ": " + e.what());
    } catch (const std::exception& e) {
      throw std::runtime_error(describe(n) + " failed to configure: " + e.what());
    }
  }
  const auto find = [&](const std::string& name) -> Node& {
    for (Node& n : m.nodes)
      if (n.resolved->spec->name == name) return n;
    throw std::logic_error("validated graph names unknown node " + name);
  };
  // Ports the validated graph names (check_ports made the components match their descriptors):
  // a missing one, or one of another type, is a bug here, not bad input.
  const auto input = [&](const PortRef& ref, std::string_view type = {}) -> InputBase& {
    auto* in = dynamic_cast<InputBase*>(find(ref.node).component->find_port(ref.port));
    if (!in || (!type.empty() && in->type().name != type))
      throw std::logic_error("validated graph names no input " + ref.str());
    return *in;
  };
  const auto output = [&](const PortRef& ref, std::string_view type = {}) -> OutputBase& {
    auto* out = dynamic_cast<OutputBase*>(find(ref.node).component->find_port(ref.port));
    if (!out || (!type.empty() && out->type().name != type))
      throw std::logic_error("validated graph names no output " + ref.str());
    return *out;
  };
  for (const ConnectionSpec& c : m.graph.spec.connections) {
    InputBase& in = input(c.to);
    in.set_depth(c.depth);
    output(c.from).connect(in);
  }
  if (!m.options.process.empty() && m.graph.spec.deploy) {
    auto logger = std::make_shared<spdlog::logger>("dds", m.shared.sinks.begin(), m.shared.sinks.end());
    m.dds_logger = logger;
    const dds::NetworkConfig config = dds::network_config_or_loopback(m.options.dds_config);
    Shared* shared = &m.shared;
    m.bridges = std::make_unique<dds::BridgeSet>(
        m.graph.spec.deploy->domain, config, [logger](const std::string& w) { logger->warn("{}", w); },
        [logger, shared](const std::string& e) {
          logger->error("{}", e);
          shared->request_stop(false, "dds: " + e);
        });
    const DeploySpec& deploy = *m.graph.spec.deploy;
    {
      dds::LinkMonitor::Options link;
      link.topic = dds::link_topic(m.graph.spec.name, deploy.vehicle_id);
      link.process = m.options.process;
      link.timeout_s = deploy.failsafe.timeout_s;
      link.period_s = deploy.failsafe.heartbeat_period_s;
      dds::LinkMonitor& monitor =
          m.bridges->add_link_monitor(link, [logger](const std::string& i) { logger->info("{}", i); });
      logger->info("heartbeats on DDS topic {} every {} s, peers lost after {} s", link.topic, link.period_s,
                   link.timeout_s);
      // A link input gets the heartbeats of the processes its node exchanges messages with (all
      // others if it exchanges none): a third process must not keep a lost vehicle's link fresh.
      const auto watch = [&](InputBase& in, const std::string& node, const std::string& what) {
        std::vector<std::string> peers = bridge_peers(m.graph, node);
        logger->info("heartbeats of {} -> {}",
                     peers.empty() ? std::string("every other process") : text::quoted_list(peers), what);
        monitor.add_link_input(in, std::move(peers));
      };
      // validate_graph checked that these are msg::Scalar inputs (and the command a msg::MissionCommand).
      if (!deploy.failsafe.node.empty()) {
        const PortRef link_in{deploy.failsafe.node, "link"};
        watch(input(link_in, msg::Scalar::kTypeName), link_in.node, link_in.str());
        if (auto* status = dynamic_cast<OutputBase*>(find(deploy.failsafe.node).component->find_port("status"));
            status && status->type().name == msg::FailsafeStatus::kTypeName)
          monitor.follow_status(*status);
      }
      for (const PortRef& ref : deploy.failsafe.link_inputs)
        watch(input(ref, msg::Scalar::kTypeName), ref.node, ref.str());
    }
    if (deploy.failsafe.command) {
      const PortRef& ref = *deploy.failsafe.command;
      Bridge b;
      b.connection.to = ref;
      b.connection.depth = dds::kMissionCommandDepth;
      b.connection.qos.history_depth = dds::kMissionCommandDepth;
      b.type = std::string(msg::MissionCommand::kTypeName);
      b.topic = dds::mission_command_topic(m.graph.spec.name, deploy.vehicle_id);
      m.bridges->add_input(b, input(ref, msg::MissionCommand::kTypeName));
      logger->info("DDS topic {} (osprey mission resume) -> {}", b.topic, ref.str());
    }
    for (const Bridge& b : m.graph.bridges) {
      if (b.from_process == m.options.process) {
        m.bridges->add_output(b, output(b.connection.from, b.type));
        logger->info("{} -> DDS topic {} ({}, {})", b.connection.from.str(), b.topic, b.type,
                     dds::to_string(b.connection.qos));
      } else if (b.to_process == m.options.process) {
        m.bridges->add_input(b, input(b.connection.to, b.type));
        logger->info("DDS topic {} -> {} ({}, {})", b.topic, b.connection.to.str(), b.type,
                     dds::to_string(b.connection.qos));
      }
    }
  }
  if (!m.options.output_dir.empty() && !m.graph.recorded.empty()) {
    m.recorder = std::make_unique<Recorder>(m.options.output_dir / "log");
    for (const PortRef& r : m.graph.recorded) {
      auto* out = dynamic_cast<OutputBase*>(find(r.node).component->find_port(r.port));
      if (out) m.recorder->add(*out, r.str());
    }
  }
}

Runtime::~Runtime() {
  Impl& m = *impl_;
  RunResult ignored;
  m.deactivate_all(ignored);
  m.bridges.reset();
  m.recorder.reset();
  // Messages are destroyed by code of the library that created them: drop every held message
  // while all libraries are still loaded, then the nodes in reverse order.
  for (Node& n : m.nodes)
    if (n.component)
      for (PortBase* p : n.component->ports())
        if (auto* in = dynamic_cast<InputBase*>(p)) in->clear();
  for (auto it = m.nodes.rbegin(); it != m.nodes.rend(); ++it) it->component.reset();
}

const ValidatedGraph& Runtime::graph() const { return impl_->graph; }

Component* Runtime::node(const std::string& name) const {
  for (const Node& n : impl_->nodes)
    if (n.resolved->spec->name == name) return n.component.get();
  return nullptr;
}

void Runtime::Impl::deactivate_all(RunResult& result) {
  if (!activated) return;
  activated = false;
  for (auto it = graph.step_order.rbegin(); it != graph.step_order.rend(); ++it) {
    Node& n = nodes[static_cast<std::size_t>(*it)];
    try {
      n.component->deactivate();
    } catch (const std::exception& e) {
      if (result.success) {
        result.success = false;
        result.failed_node = n.resolved->spec->name;
        result.stop_reason = describe(n) + " failed to deactivate: " + e.what();
      }
    }
  }
  if (recorder) recorder->flush();
}

RunResult Runtime::run() {
  Impl& m = *impl_;
  const std::optional<double> duration = m.options.duration_s ? m.options.duration_s : m.graph.spec.duration_s;
  if (!duration)
    throw InputError(m.graph.spec.file.string() +
                     ": no run duration; give 'duration: SECONDS' in the graph or --duration");
  const Time end = from_seconds(*duration);

  const auto wall_start = SteadyClock::now();
  RunResult result;
  result.real_time = m.options.real_time;
  m.shared.start = SteadyClock::now();
  for (int i : m.graph.step_order) {
    Node& n = m.nodes[static_cast<std::size_t>(i)];
    try {
      n.component->activate();
    } catch (const std::exception& e) {
      result.success = false;
      result.failed_node = n.resolved->spec->name;
      result.stop_reason = describe(n) + " failed to activate: " + e.what();
      m.activated = true;
      m.deactivate_all(result);
      return result;
    }
  }
  m.activated = true;
  m.shared.start = SteadyClock::now();
  if (m.bridges && m.bridges->link_monitor()) {
    // A process that adopts another's clock starts its executor time at that process's epoch
    // (system clock), so that message times (a reference's start) mean the same in both.
    const DeploySpec& deploy = *m.graph.spec.deploy;
    const auto system_now = [] {
      return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
    };
    if (!deploy.clock.empty() && deploy.clock != m.options.process) {
      m.dds_logger->info("waiting for the clock of process '{}' (its heartbeats)", deploy.clock);
      const auto epoch =
          m.bridges->link_monitor()->wait_for_epoch(deploy.clock, std::chrono::seconds(60), m.shared.stop);
      if (!epoch) {
        result.success = false;
        result.stop_reason = "dds: no heartbeat from process '" + deploy.clock + "' (deploy 'clock') within 60 s";
        m.deactivate_all(result);
        return result;
      }
      const auto steady = SteadyClock::now();
      m.shared.start = steady - std::chrono::nanoseconds(system_now() - *epoch);
      m.dds_logger->info("adopted the clock of process '{}': t = {:.3f} s", deploy.clock, to_seconds(m.shared.now()));
    }
    const std::int64_t epoch = system_now() - m.shared.now();
    Shared* shared = &m.shared;
    m.bridges->link_monitor()->start([shared] { return shared->now(); }, epoch);
  }
  RunResult r = m.options.real_time ? m.run_real_time(end) : m.run_sim(end);
  result.success = r.success;
  result.failed_node = r.failed_node;
  result.stop_reason = r.stop_reason;
  result.sim_time_s = r.sim_time_s;
  m.deactivate_all(result);
  result.wall_time_s = std::chrono::duration<double>(SteadyClock::now() - wall_start).count();
  for (Node& n : m.nodes) {
    if (n.stats.steps > 0) n.stats.mean_step_s = n.total_step_s / static_cast<double>(n.stats.steps);
    result.nodes.push_back(n.stats);
  }
  {
    std::lock_guard lock(m.shared.mutex);
    result.reports = m.shared.reports;
  }
  if (m.bridges) result.reports.set("dds", m.bridges->report());
  return result;
}

RunResult Runtime::Impl::run_sim(Time end) {
  RunResult result;
  // Nodes with the same rate are released at the same instants (all start at t = 0), so the
  // schedule is kept per rate group: at each instant the due groups' nodes (each group sorted by
  // step order) are merged by step-order position. Cheaper than a heap over nodes.
  struct Group {
    const ResolvedNode* timing = nullptr;
    std::uint64_t k = 0;
    Time next = 0;
    std::vector<int> positions;  // into graph.step_order, ascending
    std::size_t cursor = 0;
  };
  std::vector<Group> groups;
  for (std::size_t position = 0; position < graph.step_order.size(); ++position) {
    const ResolvedNode& r = graph.nodes[static_cast<std::size_t>(graph.step_order[position])];
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.timing->rate_hz == r.rate_hz; });
    if (it == groups.end()) {
      groups.push_back(Group{&r, 0, 0, {}, 0});
      it = groups.end() - 1;
    }
    it->positions.push_back(static_cast<int>(position));
  }
  std::vector<Group*> due;
  due.reserve(groups.size());
  const auto step_node = [&](int position, Time t) -> bool {
    const int index = graph.step_order[static_cast<std::size_t>(position)];
    Node& n = nodes[static_cast<std::size_t>(index)];
    try {
      n.component->step(t);
    } catch (const std::exception& e) {
      result.success = false;
      result.failed_node = n.resolved->spec->name;
      result.stop_reason = describe(n) + " failed at t=" + std::to_string(to_seconds(t)) + " s: " + e.what();
      result.sim_time_s = to_seconds(t);
      return false;
    }
    ++n.stats.steps;
    if (shared.stop.load(std::memory_order_relaxed)) {
      std::lock_guard lock(shared.mutex);
      result.success = shared.stop_success;
      result.stop_reason = shared.stop_reason;
      result.sim_time_s = to_seconds(t);
      return false;
    }
    return true;
  };
  while (!groups.empty()) {
    Time t = groups.front().next;
    for (const Group& g : groups) t = std::min(t, g.next);
    if (t >= end) break;
    shared.sim_now.store(t, std::memory_order_relaxed);
    due.clear();
    for (Group& g : groups)
      if (g.next == t) {
        g.cursor = 0;
        due.push_back(&g);
      }
    if (due.size() == 1) {
      for (int position : due.front()->positions)
        if (!step_node(position, t)) return result;
    } else {
      while (true) {
        Group* best = nullptr;
        for (Group* g : due)
          if (g->cursor < g->positions.size() && (!best || g->positions[g->cursor] < best->positions[best->cursor]))
            best = g;
        if (!best) break;
        if (!step_node(best->positions[best->cursor++], t)) return result;
      }
    }
    for (Group* g : due) g->next = g->timing->release_time(++g->k);
  }
  result.stop_reason = "duration reached";
  result.sim_time_s = to_seconds(end);
  return result;
}

RunResult Runtime::Impl::run_real_time(Time end) {
  RunResult result;
  std::mutex failure_mutex;
  std::vector<std::thread> threads;
  const auto start = shared.start;
  const Time start_now = shared.now();
  for (int index : graph.step_order) {
    Node& n = nodes[static_cast<std::size_t>(index)];
    threads.emplace_back([&, start] {
      const Time period = n.resolved->period;
      // The first release at or after the clock's current time (a process that adopted another's
      // clock starts late).
      std::uint64_t k = start_now > period ? static_cast<std::uint64_t>(start_now / period) : 0;
      while (!shared.stop.load()) {
        const Time release = n.resolved->release_time(k);
        if (release >= end) break;
        const auto release_time = start + std::chrono::nanoseconds(release);
        std::this_thread::sleep_until(release_time);
        if (shared.stop.load()) break;
        const auto begin = SteadyClock::now();
        try {
          n.component->step(shared.now());
        } catch (const std::exception& e) {
          std::lock_guard lock(failure_mutex);
          if (result.success) {
            result.success = false;
            result.failed_node = n.resolved->spec->name;
            result.stop_reason =
                describe(n) + " failed at t=" + std::to_string(to_seconds(shared.now())) + " s: " + e.what();
          }
          shared.request_stop(false, result.stop_reason);
          break;
        }
        const auto finish = SteadyClock::now();
        ++n.stats.steps;
        n.total_step_s += std::chrono::duration<double>(finish - begin).count();
        n.stats.worst_latency_s =
            std::max(n.stats.worst_latency_s, std::chrono::duration<double>(finish - release_time).count());
        // Skip releases that already passed; each skipped period is an overrun.
        const Time elapsed = std::chrono::duration_cast<std::chrono::nanoseconds>(finish - start).count();
        std::uint64_t next = k + 1;
        if (elapsed >= n.resolved->release_time(next)) {
          const auto late_to = static_cast<std::uint64_t>(elapsed / period) + 1;
          n.stats.overruns += late_to - next;
          next = late_to;
        }
        k = next;
      }
    });
  }
  for (auto& th : threads) th.join();
  const Time stopped_at = shared.now();
  result.sim_time_s = to_seconds(std::min(stopped_at, end));
  if (result.success) {
    std::lock_guard lock(shared.mutex);
    if (shared.stop.load()) {
      result.success = shared.stop_success;
      result.stop_reason = shared.stop_reason;
    } else {
      result.stop_reason = "duration reached";
    }
  }
  return result;
}

namespace {
nlohmann::ordered_json to_json(const Value& v) {
  switch (v.kind()) {
    case Value::Kind::Null: return nullptr;
    case Value::Kind::Bool: return v.as_bool();
    case Value::Kind::Int: return v.as_int();
    case Value::Kind::Double: return v.as_double();
    case Value::Kind::String: return v.as_string();
    case Value::Kind::List: {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const Value& e : v.as_list()) j.push_back(to_json(e));
      return j;
    }
    case Value::Kind::Map: {
      nlohmann::ordered_json j = nlohmann::ordered_json::object();
      for (const auto& [k, e] : v.as_map()) j[k] = to_json(e);
      return j;
    }
  }
  return nullptr;
}
}  // namespace

std::string run_result_to_json(const RunResult& r, const std::string& graph_name) {
  nlohmann::ordered_json j;
  j["graph"] = graph_name;
  j["success"] = r.success;
  j["stop_reason"] = r.stop_reason;
  if (!r.failed_node.empty()) j["failed_node"] = r.failed_node;
  j["clock"] = r.real_time ? "real_time" : "sim_time";
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
  for (const NodeStats& n : r.nodes) {
    nlohmann::ordered_json e;
    e["name"] = n.name;
    e["plugin"] = n.plugin;
    e["steps"] = n.steps;
    if (r.real_time) {
      e["overruns"] = n.overruns;
      e["worst_latency_s"] = n.worst_latency_s;
      e["mean_step_s"] = n.mean_step_s;
    }
    nodes.push_back(e);
  }
  j["nodes"] = nodes;
  j["reports"] = to_json(r.reports);
  return j.dump(2) + "\n";
}

std::string run_summary_to_json(const RunResult& r, const GraphSpec& spec, std::string* text) {
  nlohmann::ordered_json j;
  j["graph"] = spec.name;
  j["success"] = r.success;
  j["stop_reason"] = r.stop_reason;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["real_time_factor"] = r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0;
  for (const auto& [key, entry] : spec.summary) {
    const PortRef& ref = entry.first;
    const Value* node = r.reports.is_map() ? r.reports.find(ref.node) : nullptr;
    const Value* value = node && node->is_map() ? node->find(ref.port) : nullptr;
    j[key] = value ? to_json(*value) : nlohmann::ordered_json();
  }
  // A deployed process's link to the others (docs/dds.md): "ground: up, 1 loss(es)".
  if (const Value* d = r.reports.is_map() ? r.reports.find("dds") : nullptr; d && d->is_map())
    if (const Value* link = d->find("link"); link && link->is_map()) {
      nlohmann::ordered_json l = nlohmann::ordered_json::object();
      for (const auto& [peer, e] : link->as_map()) l[peer] = to_json(e);
      j["link"] = l;
    }
  if (text) {
    for (const auto& [key, value] : j.items()) {
      if (key == "graph") continue;
      *text += "  " + key + ": " + (value.is_string() ? value.get<std::string>() : value.dump()) + "\n";
    }
  }
  return j.dump(2) + "\n";
}

}  // namespace osprey
