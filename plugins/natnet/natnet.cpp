// natnet: the hardware driver of an OptiTrack (Motive) motion-capture system over NatNet 3.x/4.x
// (README.md). The protocol is osprey's hand-written codec (osprey/natnet/: Debian and npm package
// no NatNet library), the connection osprey::natnet::Client over osprey's UDP transport. It
// publishes the poses of the rigid bodies the graph names, on the ports the MuJoCo plant uses for
// them (msg::Pose: `vehicle` as plant.mocap_pose, `object` as plant.object_pose), converted to
// osprey's z-up world (osprey/natnet/up_axis.hpp) and stamped on osprey's clock at the frame's
// mid-exposure: receive time minus the transmit latency the server reports.
//
// msg::Pose has no validity field: an untracked body (params bit 0 clear) is not published, and a
// body without a tracked pose for stale_timeout is reported stale on `status` and in the log
// (the estimator's own stale timeout and the failsafe act on the missing poses).
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "osprey/families/node_families.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/natnet/client.hpp"
#include "osprey/natnet/protocol.hpp"
#include "osprey/natnet/up_axis.hpp"
#include "osprey/plugin.hpp"

namespace {

namespace nn = osprey::natnet;
using osprey::InputError;
using osprey::Time;

// status: one entry per output port (vehicle, object).
constexpr double kTracked = 0;
constexpr double kUntracked = 1;   ///< the last frame had the body, tracking invalid (within stale_timeout)
constexpr double kStale = 2;       ///< no tracked pose for stale_timeout
constexpr double kConnecting = 3;  ///< no MODELDEF yet (the body's id unknown)
constexpr double kUnmapped = -1;   ///< the port names no rigid body

constexpr std::array<const char*, 2> kPorts = {"vehicle", "object"};

[[noreturn]] void reject(const osprey::Params& p, const std::string& name, const std::string& what) {
  throw InputError(p.where(name), "parameter '" + name + "': " + what);
}

class NatNetDriver final : public osprey::HardwareDriver, private nn::ClientSink {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "natnet";
    d.version = "1.0.0";
    d.description =
        "OptiTrack Motive over NatNet 3.x/4.x (unicast, or multicast on a named interface): the poses of named rigid "
        "bodies in osprey's z-up world on the MuJoCo plant's ports (vehicle ~ mocap_pose, object ~ object_pose), "
        "stamped at mid-exposure; stale streams reported";
    d.default_rate_hz = 250.0;
    d.params = {
        ParamSpec::string("server", std::string("udp://127.0.0.1:1510"))
            .describe("the NatNet server's command port: udp://HOST:PORT (Motive: Local Interface, Command Port 1510)"),
        ParamSpec::string("local_address", std::string("127.0.0.1"))
            .describe("this machine's address on the network that faces the server (the socket binds it)"),
        ParamSpec::integer("local_port", 0)
            .range(0, 65535)
            .describe("the client socket's port (frames arrive on it in unicast); 0: any"),
        ParamSpec::map("bodies", true)
            .describe(
                "output port -> Motive rigid body name, e.g. {vehicle: base, object: bottle}; ports: vehicle, object"),
        ParamSpec::string("up_axis", std::string("y"))
            .one_of({"y", "z"})
            .describe("Motive's Streaming > Up Axis: y (Motive's default) or z; both become osprey's z-up world"),
        ParamSpec::real("stale_timeout", 0.1)
            .range(0.001, 60)
            .describe("a body without a tracked pose this long is reported stale (status 2, a log warning) [s]"),
        ParamSpec::real("keepalive_period", 1.0).range(0.01, 60).describe("NAT_KEEPALIVE period in unicast [s]"),
        ParamSpec::real("retry_period", 0.5)
            .range(0.01, 60)
            .describe("NAT_CONNECT / REQUEST_MODELDEF resent this often until answered [s]"),
        ParamSpec::real("connect_timeout", 3.0)
            .range(0.01, 3600)
            .describe("no SERVERINFO this long: an error in the log naming the server (the driver keeps trying) [s]"),
        ParamSpec::real("server_timeout", 1.0)
            .range(0.01, 3600)
            .describe("nothing from the server this long: connect again (a restarted Motive) [s]"),
        ParamSpec::real("server_clock_hz", 0.0)
            .range(0, 1e12)
            .describe("frame timestamp ticks per second when SERVERINFO has no clock frequency (some 3.x servers); 0: "
                      "no latency correction then"),
        ParamSpec::string("multicast_group", std::string(""))
            .describe("empty: unicast; else the group frames arrive on (Motive's default 239.255.42.99)"),
        ParamSpec::string("multicast_interface", std::string(""))
            .describe(
                "multicast: this machine's address on the interface the group is joined on (never all interfaces)"),
        ParamSpec::integer("data_port", 1511).range(1, 65535).describe("multicast: Motive's Data Port"),
    };
    d.reports = {
        {"server", "the server's application name and version"},
        {"natnet_version", "the stream's NatNet version (from SERVERINFO)"},
        {"clock_hz", "the server's timestamp ticks per second (0: unknown)"},
        {"frames", "frames received while streaming"},
        {"poses_published", "poses published (tracked bodies)"},
        {"untracked", "frames in which a named body was untracked"},
        {"stale_events", "times a named body went stale"},
        {"refused", "datagrams refused (truncated, oversized, malformed, unknown id, unsupported version)"},
        {"truncated", "datagrams shorter than their header or a count says"},
        {"oversized", "datagrams longer than their header says (or than the receive buffer)"},
        {"unknown_ids", "datagrams of a message id NatNet does not define"},
        {"reconnects", "server silences that started the handshake over"},
        {"latency_ms", "the last frame's transmit latency (mid-exposure to transmit) [ms]"},
        {"connect_error", "why no server answered, when none did"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    config_.server = p.get_string("server");
    try {
      (void)nn::parse_server_url(config_.server);
    } catch (const InputError& e) {
      reject(p, "server", e.what());
    }
    config_.local_address = p.get_string("local_address");
    config_.local_port = static_cast<std::uint16_t>(p.get_int("local_port"));
    nn::parse_up_axis(p.get_string("up_axis"), up_axis_);
    const osprey::Value& bodies = p.at("bodies");
    if (bodies.as_map().empty()) reject(p, "bodies", "empty; name at least one rigid body, e.g. {vehicle: base}");
    for (const auto& [port, name] : bodies.as_map()) {
      std::size_t k = 0;
      while (k < kPorts.size() && port != kPorts[k]) ++k;
      if (k == kPorts.size())
        throw InputError(name.key_where(),
                         "parameter 'bodies': no output port '" + port + "' (the ports are vehicle and object)");
      if (!name.is_string() || name.as_string().empty())
        throw InputError(name.where(), "parameter 'bodies." + port + "': expected a Motive rigid body name");
      targets_[k].name = name.as_string();
      targets_[k].mapped = true;
    }
    const auto seconds = [&](const char* name) { return osprey::from_seconds(p.get_double(name)); };
    stale_timeout_ = seconds("stale_timeout");
    config_.keepalive_period = seconds("keepalive_period");
    config_.retry_period = seconds("retry_period");
    config_.server_timeout = seconds("server_timeout");
    connect_timeout_ = seconds("connect_timeout");
    config_.fallback_clock_hz = static_cast<std::uint64_t>(p.get_double("server_clock_hz"));
    config_.multicast_group = p.get_string("multicast_group");
    config_.multicast_interface = p.get_string("multicast_interface");
    config_.data_port = static_cast<std::uint16_t>(p.get_int("data_port"));
    if (!config_.multicast_group.empty()) {
      try {
        (void)nn::multicast_membership(config_.multicast_group, config_.multicast_interface);
      } catch (const InputError& e) {
        reject(p, "multicast_interface", e.what());
      }
    }
    osprey::msg::Vector status;
    status.data.assign(kPorts.size(), kConnecting);
    status_pool_.emplace(status);
  }

  void DoActivate() override {
    client_ = std::make_unique<nn::Client>(config_, static_cast<nn::ClientSink&>(*this));
    for (Target& target : targets_) {
      target.id.reset();
      target.last_tracked.reset();
      target.stale_reported = false;
    }
    connect_error_reported_ = false;
    log().info("NatNet: connecting to " + config_.server + " from port " + std::to_string(client_->local_port()) +
               (client_->multicast()
                    ? " (frames on multicast " + config_.multicast_group + " via " + config_.multicast_interface + ")"
                    : " (unicast)"));
  }

  void DoStep(Time t) override {
    now_ = t;
    client_->poll(t);
    flush();
    if (!model_error_.empty()) throw InputError(model_error_);
    if (!client_->ever_connected() && !connect_error_reported_ && t - client_->connecting_since() >= connect_timeout_) {
      connect_error_reported_ = true;
      connect_error_ = "no SERVERINFO from NatNet server " + config_.server + " within " +
                       std::to_string(osprey::to_seconds(connect_timeout_)) +
                       " s (is Motive streaming, Transmission Type Unicast, the Command Port and Local Interface "
                       "these?); still trying";
      log().error(connect_error_);
    }
    auto m = status_pool_->acquire();
    m->stamp = t;
    for (std::size_t k = 0; k < targets_.size(); ++k) {
      Target& target = targets_[k];
      double s = kUnmapped;
      if (target.mapped) {
        if (!target.id)
          s = kConnecting;
        else if (!target.last_tracked || t - *target.last_tracked > stale_timeout_)
          s = kStale;
        else
          s = target.untracked_now ? kUntracked : kTracked;
        // A body that never had a pose goes stale stale_timeout after its id is known.
        if (target.id && !target.last_tracked && t - target.known_since <= stale_timeout_) s = kConnecting;
        if (s == kStale && !target.stale_reported) {
          target.stale_reported = true;
          ++stale_events_;
          log().warn("NatNet: rigid body '" + target.name + "' (" + kPorts[k] + "): no tracked pose for " +
                     std::to_string(osprey::to_seconds(stale_timeout_)) + " s: stale");
        } else if (s == kTracked && target.stale_reported) {
          target.stale_reported = false;
          log().info("NatNet: rigid body '" + target.name + "' (" + kPorts[k] + ") tracked again");
        }
      }
      m->data[k] = s;
    }
    status_.publish(std::shared_ptr<const osprey::msg::Vector>(std::move(m)));
  }

  void DoDeactivate() override {
    if (!client_) return;
    auto& c = context();
    const nn::Stats& s = client_->parser().stats();
    const nn::Client::Counters& k = client_->counters();
    const auto i = [](std::uint64_t v) { return osprey::Value::from_int(static_cast<std::int64_t>(v)); };
    if (client_->ever_connected()) {
      const nn::ServerInfo& info = client_->server_info();
      c.report("server", osprey::Value::from_string(info.app_name + " " + std::to_string(info.app_version[0]) + "." +
                                                    std::to_string(info.app_version[1]) + "." +
                                                    std::to_string(info.app_version[2])));
      c.report("natnet_version", osprey::Value::from_string(info.natnet.text()));
      c.report("clock_hz", i(client_->clock_hz()));
    }
    c.report("frames", i(k.frames));
    c.report("poses_published", i(poses_published_));
    c.report("untracked", i(untracked_));
    c.report("stale_events", i(stale_events_));
    c.report("refused", i(s.refused() + k.datagrams_cut));
    c.report("truncated", i(s.truncated));
    c.report("oversized", i(s.oversized + k.datagrams_cut));
    c.report("unknown_ids", i(s.unknown_ids));
    c.report("reconnects", i(k.reconnects));
    c.report("latency_ms", osprey::Value::from_double(last_latency_s_ * 1e3));
    if (!connect_error_.empty() && !client_->ever_connected())
      c.report("connect_error", osprey::Value::from_string(connect_error_));
    client_.reset();
  }

 private:
  struct Target {
    bool mapped = false;
    std::string name;
    std::optional<std::int32_t> id;
    Time known_since = 0;
    std::optional<Time> last_tracked;
    bool untracked_now = false;
    bool stale_reported = false;
  };

  void on_server_info(const nn::ServerInfo& s) override {
    log().info("NatNet: " + s.app_name + " at " + config_.server + ", NatNet " + s.natnet.text() +
               (client_->clock_hz() > 0 ? ", clock " + std::to_string(client_->clock_hz()) + " Hz"
                                        : ", clock unknown (no latency correction; see server_clock_hz)"));
    if (!s.natnet.supported())
      log().error("NatNet: the server streams NatNet " + s.natnet.text() + "; this driver reads 3.0 and later");
  }

  void on_model_def(const nn::ModelDef& m) override {
    for (std::size_t k = 0; k < targets_.size(); ++k) {
      Target& target = targets_[k];
      if (!target.mapped) continue;
      const nn::RigidBodyDescription* found = nullptr;
      for (const auto& d : m.rigid_bodies)
        if (d.name == target.name) found = &d;
      if (found == nullptr) {
        std::string names;
        for (const auto& d : m.rigid_bodies) names += (names.empty() ? "" : ", ") + d.name;
        model_error_ = "parameter 'bodies." + std::string(kPorts[k]) + "': the NatNet server " + config_.server +
                       " has no rigid body '" + target.name +
                       "'; its rigid bodies: " + (names.empty() ? "none" : names) +
                       " (Motive names them in the Assets pane)";
        return;
      }
      if (!target.id || *target.id != found->id) {
        target.id = found->id;
        target.known_since = now_;
        log().info("NatNet: rigid body '" + target.name + "' is id " + std::to_string(found->id) + " -> " + kPorts[k]);
      }
    }
  }

  /// Frames of this step wait in `pending_` until the drain is done: each is stamped from the
  /// newest one's receive time back by the transmit ticks between them, so frames that arrived
  /// together (a mocap rate above the node's) keep their own times.
  void on_frame(const nn::Frame& f, double latency_s) override {
    last_latency_s_ = latency_s;
    if (pending_count_ == pending_.size()) flush();  // more frames in one step than kept: stamp these now
    PendingFrame& out = pending_[pending_count_++];
    out.transmit = f.transmit;
    out.latency_s = latency_s;
    for (std::size_t k = 0; k < targets_.size(); ++k) {
      Target& target = targets_[k];
      out.tracked[k] = false;
      if (!target.mapped || !target.id) continue;
      const nn::RigidBody* b = f.find(*target.id);
      if (b == nullptr || !b->tracking_valid()) {
        target.untracked_now = true;
        ++untracked_;
        continue;
      }
      target.untracked_now = false;
      target.last_tracked = now_;
      out.tracked[k] = true;
      out.pose[k] = nn::to_world(up_axis_, *b);
    }
  }

  void flush() {
    if (pending_count_ == 0) return;
    const std::uint64_t newest = pending_[pending_count_ - 1].transmit;
    const std::uint64_t hz = client_->clock_hz();
    for (std::size_t i = 0; i < pending_count_; ++i) {
      const PendingFrame& f = pending_[i];
      double before_s = 0.0;  // transmitted this long before the newest frame
      if (hz > 0 && newest >= f.transmit) before_s = static_cast<double>(newest - f.transmit) / static_cast<double>(hz);
      const Time stamp = now_ - osprey::from_seconds(before_s + f.latency_s);
      for (std::size_t k = 0; k < targets_.size(); ++k) {
        if (!f.tracked[k]) continue;
        auto pose = pose_pools_[k].acquire();
        pose->stamp = stamp;
        pose->position = f.pose[k].position;
        pose->orientation = f.pose[k].orientation;
        outputs_[k]->publish(std::shared_ptr<const osprey::msg::Pose>(std::move(pose)));
        ++poses_published_;
      }
    }
    pending_count_ = 0;
  }

  struct PendingFrame {
    std::uint64_t transmit = 0;
    double latency_s = 0.0;
    std::array<bool, 2> tracked{};
    std::array<nn::WorldPose, 2> pose{};
  };
  std::array<PendingFrame, 16> pending_{};
  std::size_t pending_count_ = 0;

  nn::ClientConfig config_;
  nn::UpAxis up_axis_ = nn::UpAxis::Y;
  Time stale_timeout_ = 0;
  Time connect_timeout_ = 0;
  std::array<Target, 2> targets_{};
  std::unique_ptr<nn::Client> client_;
  Time now_ = 0;
  std::string model_error_;
  std::string connect_error_;
  bool connect_error_reported_ = false;
  double last_latency_s_ = 0.0;
  std::uint64_t poses_published_ = 0;
  std::uint64_t untracked_ = 0;
  std::uint64_t stale_events_ = 0;

  osprey::OutputPort<osprey::msg::Pose> vehicle_{
      *this, "vehicle",
      "pose of the rigid body bodies.vehicle in the world (z up), as plant.mocap_pose: to estimator.mocap, "
      "px4.mocap_pose; stamp = mid-exposure on osprey's clock"};
  osprey::OutputPort<osprey::msg::Pose> object_{
      *this, "object",
      "pose of the rigid body bodies.object in the world (z up), as plant.object_pose: to mission.object"};
  osprey::OutputPort<osprey::msg::Vector> status_{
      *this, "status",
      "per port (vehicle, object): 0 tracked, 1 untracked (within stale_timeout), 2 stale, 3 connecting, -1 unmapped"};
  std::array<osprey::OutputPort<osprey::msg::Pose>*, 2> outputs_{&vehicle_, &object_};
  std::array<osprey::MessagePool<osprey::msg::Pose>, 2> pose_pools_{osprey::MessagePool<osprey::msg::Pose>{{}},
                                                                    osprey::MessagePool<osprey::msg::Pose>{{}}};
  std::optional<osprey::MessagePool<osprey::msg::Vector>> status_pool_;
};

}  // namespace

OSPREY_PLUGIN(NatNetDriver)
