// natnet_emulator: a NatNet server as a test double of OptiTrack Motive (issue 15), in the
// simulator's process. It answers a unicast client on 127.0.0.1 as Motive does (NAT_CONNECT ->
// SERVERINFO of the configured NatNet version, REQUEST_MODELDEF -> MODELDEF, keep-alives, ECHO)
// and streams the plant's rigid bodies (its mocap_pose as the vehicle, object_pose as the object)
// at the mocap rate, in the configured up axis, with latency, seeded noise, dropouts, and a stop
// at a given time (the mocap stream lost). The codec is osprey's (osprey/natnet/), the socket
// osprey's UDP transport. See README.md, with where it differs from Motive.
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "osprey/families/node_families.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/natnet/protocol.hpp"
#include "osprey/natnet/up_axis.hpp"
#include "osprey/plugin.hpp"
#include "osprey/transport/udp.hpp"

namespace {

namespace nn = osprey::natnet;
using osprey::InputError;
using osprey::Time;

constexpr int kMaxDatagramsPerStep = 64;
/// Frames held for the latency at most (a latency longer than this many frame periods is refused).
constexpr std::size_t kQueue = 64;
constexpr std::int32_t kVehicleId = 1;
constexpr std::int32_t kObjectId = 2;

class NatNetEmulator final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "natnet_emulator";
    d.version = "1.0.0";
    d.description =
        "OptiTrack Motive emulator: a unicast NatNet server on 127.0.0.1 (SERVERINFO, MODELDEF, frames of NatNet "
        "3.0/3.1/4.1) streaming the plant's vehicle and object poses at the mocap rate with latency, noise, dropouts "
        "and a stop time";
    d.default_rate_hz = 500.0;
    d.params = {
        ParamSpec::integer("port", 1510)
            .range(0, 65535)
            .describe("command port on 127.0.0.1 (frames go to the client that connected); 0: a free port, written "
                      "to <out>/<node>.natnet_port and reported"),
        ParamSpec::string("version", std::string("4.1"))
            .one_of({"3.0", "3.1", "4.1"})
            .describe("the NatNet version SERVERINFO gives and frames are laid out in"),
        ParamSpec::boolean("connection_info", true)
            .describe("SERVERINFO carries the connection info (clock frequency, data port); false: 264 bytes, as "
                      "some 3.x servers"),
        ParamSpec::string("up_axis", std::string("y"))
            .one_of({"y", "z"})
            .describe("the streamed up axis (Motive's default y)"),
        ParamSpec::real("rate", 120.0).range(1, 1000).describe("frames per second (the mocap rate)"),
        ParamSpec::real("latency", 0.005)
            .range(0, 0.5)
            .describe("mid-exposure to transmit: frames are sent this late and say so in their timestamps [s]"),
        ParamSpec::real("position_noise", 0.0).range(0, 1).describe("std. dev. of the position noise [m]"),
        ParamSpec::real("orientation_noise", 0.0).range(0, 1).describe("std. dev. of the orientation noise [rad]"),
        ParamSpec::real("dropout", 0.0).range(0, 1).describe("probability that a frame is not sent"),
        ParamSpec::real("stop_at", -1.0)
            .range(-1, 1e9)
            .describe(
                "from this time no frame is sent (the mocap stream lost; commands still answered) [s]; < 0: never"),
        ParamSpec::string("vehicle_name", std::string("vehicle")).describe("rigid body name of the vehicle (id 1)"),
        ParamSpec::string("object_name", std::string("object")).describe("rigid body name of the object (id 2)"),
        ParamSpec::real("clock_hz", 10e6).range(1, 1e12).describe("the server's timestamp ticks per second"),
    };
    d.reports = {
        {"natnet_port", "the command port the server is on"},
        {"frames_sampled", "frames sampled (sent, dropped, or before a client connected)"},
        {"frames_sent", "frames sent"},
        {"frames_dropped", "frames dropped on purpose (dropout)"},
        {"connects", "NAT_CONNECT answered"},
        {"keepalives", "NAT_KEEPALIVE received"},
        {"refused", "datagrams refused by the parser"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    port_ = static_cast<std::uint16_t>(p.get_int("port"));
    nn::parse_version(p.get_string("version"), version_);
    connection_info_ = p.get_bool("connection_info");
    nn::parse_up_axis(p.get_string("up_axis"), up_axis_);
    period_ = osprey::from_seconds(1.0 / p.get_double("rate"));
    latency_ = osprey::from_seconds(p.get_double("latency"));
    if (latency_ >= period_ * static_cast<Time>(kQueue))
      throw InputError(p.where("latency"), "parameter 'latency': at most " + std::to_string(kQueue - 1) +
                                               " frame periods (" + std::to_string(kQueue - 1) + " / rate)");
    position_noise_ = p.get_double("position_noise");
    orientation_noise_ = p.get_double("orientation_noise");
    dropout_ = p.get_double("dropout");
    const double stop = p.get_double("stop_at");
    stop_at_ = stop < 0 ? std::nullopt : std::optional<Time>(osprey::from_seconds(stop));
    clock_hz_ = p.get_double("clock_hz");
    bodies_[0] = {p.get_string("vehicle_name"), kVehicleId, -1, {0, 0, 0}};
    bodies_[1] = {p.get_string("object_name"), kObjectId, -1, {0, 0, 0}};
    if (bodies_[0].name.empty() || bodies_[1].name.empty() || bodies_[0].name == bodies_[1].name)
      throw InputError(p.where("object_name"), "vehicle_name and object_name: two different, non-empty names");
    rng_.seed(context().seed() ^ 0x6e61746e6574ull);
  }

  void DoActivate() override {
    udp_ = std::make_unique<osprey::transport::UdpTransport>("udp://127.0.0.1:" + std::to_string(port_));
    const std::uint16_t port = udp_->local_port();
    context().report("natnet_port", osprey::Value::from_int(port));
    log().info("NatNet emulator (NatNet " + version_.text() + ", " + (up_axis_ == nn::UpAxis::Y ? "Y" : "Z") +
               "-up) on udp://127.0.0.1:" + std::to_string(port));
    const std::string& dir = context().output_dir();
    if (!dir.empty()) {
      const std::filesystem::path file = std::filesystem::path(dir) / (context().name() + ".natnet_port");
      std::ofstream out(file);
      out << port << "\n";
      if (!out) log().warn("could not write " + file.string());
    }
    next_frame_ = 0;
    started_ = false;
  }

  void DoStep(Time t) override {
    if (!started_) {
      started_ = true;
      start_ = t;
      next_frame_ = t;
    }
    serve(t);
    while (auto m = vehicle_in_.take()) vehicle_ = *m;
    while (auto m = object_in_.take()) object_ = *m;
    const bool stopped = stop_at_ && t >= *stop_at_;
    if (t >= next_frame_) {
      next_frame_ += period_;
      if (next_frame_ <= t) next_frame_ = t + period_;
      if (!stopped) sample(t);
    }
    // Frames whose latency has passed go out, each stamped with its transmit time.
    while (queued_ > 0) {
      Pending& f = queue_[head_];
      if (f.due > t) break;
      if (!stopped && client_known_) {
        f.frame.transmit = ticks(t);
        f.frame.data_received = f.frame.mid_exposure + (f.frame.transmit - f.frame.mid_exposure) / 2;
        const std::size_t n = nn::encode_frame(out_, f.frame, version_);
        if (n > 0 && udp_->write(std::span<const std::uint8_t>(out_.data(), n))) ++frames_sent_;
      }
      head_ = (head_ + 1) % kQueue;
      --queued_;
    }
  }

  void DoDeactivate() override {
    if (!udp_) return;
    auto& c = context();
    const auto i = [](std::uint64_t v) { return osprey::Value::from_int(static_cast<std::int64_t>(v)); };
    c.report("frames_sampled", i(static_cast<std::uint64_t>(frame_number_)));
    c.report("frames_sent", i(frames_sent_));
    c.report("frames_dropped", i(frames_dropped_));
    c.report("connects", i(connects_));
    c.report("keepalives", i(keepalives_));
    c.report("refused", i(parser_.stats().refused()));
    udp_.reset();
  }

 private:
  struct Pending {
    Time due = 0;
    nn::Frame frame;
  };

  std::uint64_t ticks(Time t) const {
    return static_cast<std::uint64_t>(osprey::to_seconds(t - start_) * clock_hz_) + 1'000'000;
  }

  /// Commands from the client (bounded); replies go to the sender (the transport's remote).
  void serve(Time) {
    std::array<std::uint8_t, 2048> in{};
    for (int k = 0; k < kMaxDatagramsPerStep; ++k) {
      const std::size_t n = udp_->read(in);
      if (n == 0) break;
      std::size_t reply = 0;
      switch (parser_.parse({in.data(), n})) {
        case nn::Kind::Connect: {
          nn::ServerInfo s;
          s.app_name = "osprey natnet_emulator";
          s.app_version = {3, 1, 0, 0};
          s.natnet = version_;
          s.has_connection_info = connection_info_;
          s.clock_frequency = static_cast<std::uint64_t>(clock_hz_);
          s.data_port = nn::kDefaultDataPort;
          reply = nn::encode_server_info(out_, s);
          client_known_ = true;
          ++connects_;
          break;
        }
        case nn::Kind::RequestModelDef: reply = nn::encode_model_def(out_, bodies_, version_); break;
        case nn::Kind::KeepAlive: ++keepalives_; break;
        case nn::Kind::EchoRequest:
          reply = nn::encode_echo_response(out_, parser_.echo_client(), ticks(context().now()));
          break;
        case nn::Kind::Request:
        case nn::Kind::RequestFrame: {
          const std::array<std::uint8_t, 4> unrecognized = {nn::kUnrecognizedRequest, 0, 0, 0};
          udp_->write(unrecognized);
          break;
        }
        default: break;
      }
      if (reply > 0) udp_->write(std::span<const std::uint8_t>(out_.data(), reply));
    }
  }

  void body(const std::optional<osprey::msg::Pose>& pose, std::int32_t id, nn::RigidBody& b) {
    b = nn::RigidBody{};
    b.id = id;
    if (!pose) return;  // not yet seen: untracked, zeros, as Motive sends a lost body
    Eigen::Vector3d p = pose->position;
    Eigen::Quaterniond q(pose->orientation[0], pose->orientation[1], pose->orientation[2], pose->orientation[3]);
    if (position_noise_ > 0)
      for (int k = 0; k < 3; ++k) p[k] += position_noise_ * normal_(rng_);
    if (orientation_noise_ > 0) {
      const Eigen::Vector3d r(orientation_noise_ * normal_(rng_), orientation_noise_ * normal_(rng_),
                              orientation_noise_ * normal_(rng_));
      if (r.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(r.norm(), r.normalized()));
    }
    q.normalize();
    nn::from_world(up_axis_, p, Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()), b);
    b.mean_error = static_cast<float>(position_noise_);
    b.params = 1;
  }

  void sample(Time t) {
    ++frame_number_;
    if (dropout_ > 0 && uniform_(rng_) < dropout_) {
      ++frames_dropped_;
      return;
    }
    if (queued_ == kQueue) return;  // cannot happen: latency < kQueue periods
    Pending& f = queue_[(head_ + queued_) % kQueue];
    ++queued_;
    f.due = t + latency_;
    nn::Frame& frame = f.frame;
    frame.frame_number = frame_number_;
    frame.rigid_bodies_kept = 2;
    body(vehicle_, kVehicleId, frame.rigid_bodies[0]);
    body(object_, kObjectId, frame.rigid_bodies[1]);
    frame.timestamp = osprey::to_seconds(t - start_);
    frame.mid_exposure = ticks(t);
    frame.precision_seconds = static_cast<std::uint32_t>(osprey::to_seconds(t - start_));
    frame.has_eod = true;
  }

  std::uint16_t port_ = 0;
  nn::Version version_{4, 1, 0, 0};
  bool connection_info_ = true;
  nn::UpAxis up_axis_ = nn::UpAxis::Y;
  Time period_ = 0;
  Time latency_ = 0;
  double position_noise_ = 0;
  double orientation_noise_ = 0;
  double dropout_ = 0;
  std::optional<Time> stop_at_;
  double clock_hz_ = 10e6;
  std::array<nn::RigidBodyDescription, 2> bodies_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};

  std::unique_ptr<osprey::transport::UdpTransport> udp_;
  nn::Parser parser_;
  std::array<std::uint8_t, 2048> out_{};
  bool client_known_ = false;
  bool started_ = false;
  Time start_ = 0;
  Time next_frame_ = 0;
  std::int32_t frame_number_ = 0;
  std::array<Pending, kQueue> queue_{};
  std::size_t head_ = 0;
  std::size_t queued_ = 0;
  std::optional<osprey::msg::Pose> vehicle_;
  std::optional<osprey::msg::Pose> object_;
  std::uint64_t frames_sent_ = 0;
  std::uint64_t frames_dropped_ = 0;
  std::uint64_t connects_ = 0;
  std::uint64_t keepalives_ = 0;

  osprey::InputPort<osprey::msg::Pose> vehicle_in_{*this, "mocap_pose",
                                                   "the plant's mocap_pose: the vehicle's rigid body"};
  osprey::InputPort<osprey::msg::Pose> object_in_{*this, "object_pose",
                                                  "the plant's object_pose: the object's rigid body"};
};

}  // namespace

OSPREY_PLUGIN(NatNetEmulator)
