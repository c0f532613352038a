#include "link_monitor.hpp"

#include <algorithm>

#include "osprey/dds/heartbeat.hpp"
#include "osprey/format.hpp"
#include "osprey/messages/failsafe.hpp"
#include "osprey/messages/vector.hpp"

namespace osprey::dds {
namespace {

using SteadyClock = std::chrono::steady_clock;

QosSpec heartbeat_qos() {
  // Best effort, latest only: a heartbeat is stale once the next one is due, and a best-effort
  // reader matches any writer.
  QosSpec q;
  q.reliability = QosSpec::Reliability::kBestEffort;
  q.history_depth = 1;
  return q;
}

const char* mode_name(std::int32_t mode) { return mode == Heartbeat::kHold ? "hold" : "normal"; }

std::string seconds(double s) { return format_fixed(s, 3); }

}  // namespace

struct LinkMonitor::StatusTap final : OutputTap {
  std::atomic<std::int32_t>& mode;
  explicit StatusTap(std::atomic<std::int32_t>& m) : mode(m) {}
  void on_message(const OutputBase&, const std::shared_ptr<const void>& message) override {
    const bool holds = static_cast<const msg::FailsafeStatus*>(message.get())->holds();
    mode.store(holds ? Heartbeat::kHold : Heartbeat::kNormal, std::memory_order_relaxed);
  }
};

LinkMonitor::LinkMonitor(const Participant& participant, Options options, Log info, Log warn)
    : options_(std::move(options)),
      info_(std::move(info)),
      warn_(std::move(warn)),
      writer_(participant, options_.topic, Heartbeat::kTypeName, heartbeat_qos()) {
  for (const auto& [peer, topic] : options_.peer_topics)
    readers_.push_back(std::make_unique<MessageReader>(participant, topic, Heartbeat::kTypeName, heartbeat_qos(),
                                                       IncompatibleQosHandler{},
                                                       [this, peer = peer](const std::shared_ptr<const void>& m) {
                                                         on_heartbeat(peer, *static_cast<const Heartbeat*>(m.get()));
                                                       }));
}

LinkMonitor::~LinkMonitor() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  readers_.clear();  // no listener calls after this
}

void LinkMonitor::add_link_input(InputBase& input, std::vector<std::string> peers) {
  input.mark_connected();
  link_inputs_.push_back(LinkInput{&input, std::move(peers)});
}

void LinkMonitor::follow_status(OutputBase& status) {
  status_tap_ = std::make_unique<StatusTap>(mode_);
  status.add_tap(*status_tap_);
}

void LinkMonitor::on_heartbeat(const std::string& topic_process, const Heartbeat& h) {
  if (h.process != topic_process) {
    // Only `topic_process` may write its topic (under DDS Security its permissions say so): a
    // heartbeat there under another name is an impostor's, and never counts for that name.
    std::uint64_t seen = 0;
    {
      std::lock_guard lock(mutex_);
      seen = ++impostors_[topic_process];
    }
    if (seen == 1 && warn_)
      warn_("dropped a heartbeat claiming process '" + h.process + "' on the heartbeat topic of process '" +
            topic_process + "' (" + options_.peer_topics.at(topic_process) + "): a heartbeat counts only on its " +
            "own process's topic");
    return;
  }
  const auto now = SteadyClock::now();
  bool came_up = false;
  {
    std::lock_guard lock(mutex_);
    auto [it, fresh] = peers_.try_emplace(h.process);
    Peer& p = it->second;
    const double gap = fresh ? 0.0 : std::chrono::duration<double>(now - p.last_seen).count();
    p.last_seen = now;
    ++p.heartbeats;
    p.epoch = h.epoch;
    if (!fresh && h.mode != p.mode && info_)
      info_("process '" + h.process + "' reports " + mode_name(h.mode) +
            (h.mode == Heartbeat::kHold ? " (its on-board failsafe holds)" : ""));
    else if (fresh && h.mode == Heartbeat::kHold && info_)
      info_("process '" + h.process + "' reports hold (its on-board failsafe holds)");
    p.mode = h.mode;
    if (!p.up) {
      p.up = true;
      came_up = true;
      if (info_) info_("link to process '" + h.process + "' up" + (fresh ? "" : " again after " + seconds(gap) + " s"));
    }
  }
  if (came_up) changed_.notify_all();
  if (!started_.load()) return;
  std::shared_ptr<msg::Scalar> s;  // one message for every input that hears this peer
  for (const LinkInput& in : link_inputs_) {
    if (!in.peers.empty() && std::find(in.peers.begin(), in.peers.end(), h.process) == in.peers.end()) continue;
    if (!s) {
      s = std::make_shared<msg::Scalar>();
      s->stamp = now_();
      s->value = h.mode;
    }
    in.input->deliver(s);
  }
}

std::optional<std::int64_t> LinkMonitor::wait_for_epoch(const std::string& process, std::chrono::nanoseconds timeout,
                                                        const std::atomic<bool>& stop) {
  const auto deadline = SteadyClock::now() + timeout;
  std::unique_lock lock(mutex_);
  while (true) {
    if (auto it = peers_.find(process); it != peers_.end() && it->second.up) return it->second.epoch;
    if (stop.load() || stopping_ || SteadyClock::now() >= deadline) return std::nullopt;
    changed_.wait_for(lock, std::chrono::milliseconds(20));
  }
}

std::vector<std::string> LinkMonitor::wait_for_peers(const std::vector<std::string>& processes,
                                                     std::chrono::nanoseconds timeout, const std::atomic<bool>& stop) {
  const auto deadline = SteadyClock::now() + timeout;
  std::unique_lock lock(mutex_);
  while (true) {
    std::vector<std::string> missing;
    for (const std::string& p : processes)
      if (auto it = peers_.find(p); it == peers_.end() || !it->second.up) missing.push_back(p);
    if (missing.empty() || stop.load() || stopping_ || SteadyClock::now() >= deadline) return missing;
    changed_.wait_for(lock, std::chrono::milliseconds(20));
  }
}

void LinkMonitor::announce() {
  if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
}

void LinkMonitor::start(std::function<Time()> now, std::int64_t epoch) {
  {
    std::lock_guard lock(mutex_);
    now_ = std::move(now);
    epoch_ = epoch;
  }
  started_.store(true);
  announce();
}

void LinkMonitor::run() {
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(options_.period_s * 1e9));
  auto next = SteadyClock::now();
  Heartbeat h;
  h.process = options_.process;
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    h.stamp = now_ ? now_() : 0;
    h.epoch = epoch_;
    lock.unlock();
    h.mode = mode_.load(std::memory_order_relaxed);
    try {
      writer_.write(&h);
    } catch (const std::exception& e) {
      if (h.count == 0 && warn_) warn_("heartbeat write failed: " + std::string(e.what()));
    }
    ++h.count;
    lock.lock();
    const auto t = SteadyClock::now();
    for (auto& [name, p] : peers_) {
      const double age = std::chrono::duration<double>(t - p.last_seen).count();
      if (p.up && age > options_.timeout_s) {
        p.up = false;
        ++p.losses;
        if (warn_)
          warn_("link to process '" + name + "' LOST: no heartbeat for " + seconds(age) + " s (timeout " +
                seconds(options_.timeout_s) + " s)");
      }
    }
    next += period;
    changed_.wait_until(lock, next, [this] { return stopping_; });
  }
}

Value LinkMonitor::report() const {
  std::lock_guard lock(mutex_);
  Value r = Value::make_map();
  const auto t = SteadyClock::now();
  for (const auto& [name, p] : peers_) {
    Value e = Value::make_map();
    e.set("state", Value::from_string(p.up ? "up" : "lost"));
    e.set("mode", Value::from_string(mode_name(p.mode)));
    e.set("heartbeats", Value::from_int(static_cast<std::int64_t>(p.heartbeats)));
    e.set("losses", Value::from_int(static_cast<std::int64_t>(p.losses)));
    e.set("last_heartbeat_age_s", Value::from_double(std::chrono::duration<double>(t - p.last_seen).count()));
    if (auto it = impostors_.find(name); it != impostors_.end())
      e.set("impostor_heartbeats", Value::from_int(static_cast<std::int64_t>(it->second)));
    r.set(name, std::move(e));
  }
  return r;
}

}  // namespace osprey::dds
