// Liveliness between the processes of one deployment (docs/dds.md, "Failsafe"): every process
// writes a Heartbeat every period on its own topic (osprey/<graph>/<vehicle_id>/_link/<process>)
// and watches the topics of the others. One topic per process lets DDS Security's permissions
// bind a heartbeat to the process's identity; a heartbeat whose `process` is not its topic's
// process is dropped and logged (a permitted writer claiming another's name).
// A peer is lost after `timeout_s` without one and up again with the next. The peers' heartbeats
// are also handed to local inputs (msg::Scalar: stamp = arrival on this process's clock, value =
// the sender's mode), so that an on-board failsafe node can time out on them itself. The
// heartbeat carries the sender's clock epoch, which `deploy: {clock: PROCESS}` adopts, and its
// mode: hold while the sender's on-board failsafe holds (follow_status), so that the other side
// (the ground station) sees the vehicle's state in its link report and log.
// Private to the framework.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "osprey/dds/heartbeat.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/port.hpp"
#include "osprey/value.hpp"

namespace osprey::dds {

class LinkMonitor {
 public:
  struct Options {
    std::string topic;    ///< this process's heartbeats: osprey/<graph>/<vehicle_id>/_link/<process>
    std::string process;  ///< this process's deploy name
    /// The other processes of the deployment and their heartbeat topics.
    std::map<std::string, std::string> peer_topics;
    double timeout_s = 1.0;
    double period_s = 0.1;
  };
  using Log = std::function<void(const std::string&)>;

  LinkMonitor(const Participant& participant, Options options, Log info, Log warn);
  ~LinkMonitor();
  LinkMonitor(const LinkMonitor&) = delete;
  LinkMonitor& operator=(const LinkMonitor&) = delete;

  /// Hands the heartbeats of the processes in `peers` (all other processes when empty) to `input`
  /// (msg::Scalar) once started. Before start().
  void add_link_input(InputBase& input, std::vector<std::string> peers = {});
  /// Sends mode hold while the failsafe's `status` output (msg::FailsafeStatus) reports hold or
  /// land, normal otherwise. Before start().
  void follow_status(OutputBase& status);
  /// Blocks until a heartbeat of `process` arrives (its epoch), `stop` is set or the timeout passes.
  std::optional<std::int64_t> wait_for_epoch(const std::string& process, std::chrono::nanoseconds timeout,
                                             const std::atomic<bool>& stop);
  /// Blocks until every process in `processes` is up, `stop` is set or the timeout passes;
  /// returns the processes not heard from (empty: all up).
  std::vector<std::string> wait_for_peers(const std::vector<std::string>& processes, std::chrono::nanoseconds timeout,
                                          const std::atomic<bool>& stop);
  /// Starts heartbeats before this process's clock is known (stamp 0, epoch 0), so that the
  /// deployment's clock owner hears it while it waits; link inputs get nothing yet.
  void announce();
  /// Starts heartbeats (stamped by `now`, carrying `epoch`; after announce(): from now on), the
  /// loss watchdog and the delivery of heartbeats to the link inputs.
  void start(std::function<Time()> now, std::int64_t epoch);
  /// {peer: {state: up | lost, mode: normal | hold, heartbeats, losses, last_heartbeat_age_s}};
  /// a peer on whose topic heartbeats under another name came also has `impostor_heartbeats`.
  Value report() const;

 private:
  struct Peer {
    std::chrono::steady_clock::time_point last_seen;
    std::uint64_t heartbeats = 0, losses = 0;
    std::int64_t epoch = 0;
    std::int32_t mode = 0;
    bool up = false;
  };
  struct StatusTap;
  void on_heartbeat(const std::string& topic_process, const Heartbeat& h);
  void run();

  Options options_;
  Log info_, warn_;
  MessageWriter writer_;
  std::vector<std::unique_ptr<MessageReader>> readers_;
  struct LinkInput {
    InputBase* input;
    std::vector<std::string> peers;  // empty: every other process
  };
  std::vector<LinkInput> link_inputs_;
  std::unique_ptr<StatusTap> status_tap_;
  std::atomic<std::int32_t> mode_{0};  // Heartbeat::kNormal
  std::atomic<bool> started_{false};   // link inputs get heartbeats

  mutable std::mutex mutex_;  // guards peers_, stopping_, now_, epoch_ (now_ is fixed once started_)
  std::function<Time()> now_;
  std::int64_t epoch_ = 0;
  std::condition_variable changed_;
  std::map<std::string, Peer> peers_;
  std::map<std::string, std::uint64_t> impostors_;  // heartbeats on a peer's topic under another name
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace osprey::dds
