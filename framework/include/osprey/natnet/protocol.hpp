// NaturalPoint NatNet 3.x / 4.x (framework/src/natnet/README.md): datagrams to checked messages and
// messages to datagrams, sans I/O. Written by hand from the protocol's published description (the
// NatNet SDK's documentation and its depacketization sample): Debian packages no NatNet library and
// npm has none either, and no code of another project is used.
//
//   Every datagram: message_id u16 LE | n_bytes u16 LE | payload (n_bytes)
//
// FRAMEOFDATA's layout depends on the stream's NatNet version, which only SERVERINFO tells: a
// Parser decodes frames by the version it was given (set_version) or by the last SERVERINFO it
// decoded. 3.0, 3.1 and 4.x are understood; older streams are refused (counted unsupported).
//
//   Parser parser;
//   switch (parser.parse(datagram)) {            // one datagram, whole (UDP keeps boundaries)
//     case Kind::ServerInfo: parser.server_info().natnet ...
//     case Kind::Frame: for (const RigidBody& b : parser.frame().bodies()) ...
//     case Kind::Refused: ...                     // counted in parser.stats()
//   }
//
// Nothing in Parser::parse allocates except MODELDEF (names, at connection time): a frame's rigid
// bodies go to a fixed array of kMaxRigidBodies (more are counted dropped), every other section is
// skipped by its size, and every read is bounds-checked (a count that would read past the datagram
// refuses it as truncated, never reads past it).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace osprey::natnet {

// Message ids (NatNetTypes.h).
inline constexpr std::uint16_t kConnect = 0;
inline constexpr std::uint16_t kServerInfo = 1;
inline constexpr std::uint16_t kRequest = 2;
inline constexpr std::uint16_t kResponse = 3;
inline constexpr std::uint16_t kRequestModelDef = 4;
inline constexpr std::uint16_t kModelDef = 5;
inline constexpr std::uint16_t kRequestFrameOfData = 6;
inline constexpr std::uint16_t kFrameOfData = 7;
inline constexpr std::uint16_t kMessageString = 8;
inline constexpr std::uint16_t kDisconnect = 9;
inline constexpr std::uint16_t kKeepAlive = 10;
inline constexpr std::uint16_t kDisconnectByTimeout = 11;
inline constexpr std::uint16_t kEchoRequest = 12;
inline constexpr std::uint16_t kEchoResponse = 13;
inline constexpr std::uint16_t kDiscovery = 14;
inline constexpr std::uint16_t kUnrecognizedRequest = 100;

inline constexpr std::uint16_t kDefaultCommandPort = 1510;
inline constexpr std::uint16_t kDefaultDataPort = 1511;

inline constexpr std::size_t kHeaderSize = 4;
/// n_bytes is a u16: no message is longer.
inline constexpr std::size_t kMaxPacketSize = kHeaderSize + 0xFFFF;
/// Rigid bodies of one frame kept at most (the rest counted dropped).
inline constexpr std::size_t kMaxRigidBodies = 64;
/// MAX_NAMELENGTH: SERVERINFO's application name field.
inline constexpr std::size_t kNameLength = 256;
/// NAT_CONNECT's payload (a 4.1 client): "Ping", zeros, the requested version at 265..268, a 0.
inline constexpr std::size_t kConnectPayloadSize = 271;
/// SERVERINFO: name[256], app version u8[4], NatNet version u8[4]...
inline constexpr std::size_t kServerInfoCommonSize = kNameLength + 8;
/// ... then (sSender_Server) clock frequency u64, data port u16, multicast u8, group u8[4].
inline constexpr std::size_t kServerInfoSize = kServerInfoCommonSize + 15;
/// Bytes of one rigid body in a frame of NatNet >= 3: id, x y z, qx qy qz qw, mean error, params.
inline constexpr std::size_t kRigidBodySize = 38;
/// Bytes of one labeled marker (>= 3): id, x y z, size, params i16, residual.
inline constexpr std::size_t kLabeledMarkerSize = 26;

struct Version {
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t build = 0;
  std::uint8_t revision = 0;
  bool at_least(int ma, int mi) const { return major > ma || (major == ma && minor >= mi); }
  /// 4.1 and later carry a byte count after each section's count.
  bool has_section_sizes() const { return at_least(4, 1); }
  bool supported() const { return major >= 3; }
  /// "4.1.0.0"
  std::string text() const;
  friend bool operator==(const Version&, const Version&) = default;
};
/// "3.0", "3.1", "4.1" (or 4 numbers); false when it is not one.
bool parse_version(std::string_view text, Version& out);

struct ServerInfo {
  std::string app_name;  ///< up to the first NUL of the 256-byte field
  std::array<std::uint8_t, 4> app_version{};
  Version natnet;
  /// The sSender_Server part (absent from a 264-byte SERVERINFO, as some 3.x servers send it).
  bool has_connection_info = false;
  std::uint64_t clock_frequency = 0;  ///< HighResClockFrequency: the frame timestamps' ticks per second
  std::uint16_t data_port = 0;
  bool multicast = false;
  std::array<std::uint8_t, 4> multicast_group{};
};

/// A rigid body's description (MODELDEF dataset type 1).
struct RigidBodyDescription {
  std::string name;
  std::int32_t id = 0;
  std::int32_t parent_id = -1;
  std::array<float, 3> offset{};  ///< from the parent [m]
};

struct ModelDef {
  std::vector<RigidBodyDescription> rigid_bodies;  ///< at most kMaxRigidBodies
  std::uint32_t datasets = 0;                      ///< every dataset, rigid bodies or not
  std::uint32_t rigid_bodies_dropped = 0;          ///< beyond kMaxRigidBodies
};

/// One rigid body of a frame, in the stream's axes (Motive's up axis: see up_axis.hpp).
struct RigidBody {
  std::int32_t id = 0;
  std::array<float, 3> position{};     ///< [m]
  std::array<float, 4> orientation{};  ///< qx qy qz qw, as sent
  float mean_error = 0.0f;             ///< mean marker error [m]
  std::int16_t params = 0;
  bool tracking_valid() const { return (params & 0x01) != 0; }
};

struct Frame {
  std::int32_t frame_number = 0;
  std::int32_t marker_sets = 0;        ///< skipped
  std::int32_t unlabeled_markers = 0;  ///< the legacy "other markers", skipped
  std::int32_t rigid_body_count = 0;   ///< as sent
  std::size_t rigid_bodies_kept = 0;   ///< min(count, kMaxRigidBodies)
  std::array<RigidBody, kMaxRigidBodies> rigid_bodies{};
  std::int32_t skeletons = 0;        ///< skipped
  std::int32_t assets = 0;           ///< skipped (4.1+)
  std::int32_t labeled_markers = 0;  ///< skipped
  std::int32_t force_plates = 0;     ///< skipped
  std::int32_t devices = 0;          ///< skipped
  std::uint32_t timecode = 0;
  std::uint32_t timecode_sub = 0;
  double timestamp = 0.0;  ///< [s] since the server started
  // High-resolution timestamps (NatNet >= 3), in the server's clock ticks (ServerInfo::clock_frequency).
  std::uint64_t mid_exposure = 0;
  std::uint64_t data_received = 0;
  std::uint64_t transmit = 0;
  // Precision timestamp (NatNet >= 4; 0 when the server has none).
  std::uint32_t precision_seconds = 0;
  std::uint32_t precision_fraction = 0;
  std::int16_t params = 0;  ///< bit 0 recording, bit 1 tracked models changed
  bool has_eod = false;     ///< the 4-byte end-of-data tag was there

  std::span<const RigidBody> bodies() const { return {rigid_bodies.data(), rigid_bodies_kept}; }
  bool recording() const { return (params & 0x01) != 0; }
  bool models_changed() const { return (params & 0x02) != 0; }
  /// The kept rigid body with `id`, or nullptr.
  const RigidBody* find(std::int32_t id) const;
};

enum class Kind {
  Refused,  ///< counted in Stats (truncated, oversized, malformed, unknown id, unsupported version)
  Connect,
  ServerInfo,
  RequestModelDef,
  ModelDef,
  RequestFrame,
  Frame,
  KeepAlive,
  EchoRequest,
  EchoResponse,
  Request,        ///< NAT_REQUEST (a command string; not decoded)
  Response,       ///< NAT_RESPONSE
  MessageString,  ///< NAT_MESSAGESTRING
  Disconnect,
  Unrecognized,  ///< the other side's NAT_UNRECOGNIZED_REQUEST
};
const char* kind_name(Kind k);

struct Stats {
  std::uint64_t datagrams = 0;
  std::uint64_t frames = 0;
  std::uint64_t truncated = 0;             ///< shorter than its header or a count says
  std::uint64_t oversized = 0;             ///< longer than its header says (or than any NatNet message)
  std::uint64_t malformed = 0;             ///< negative counts, section sizes that disagree, unknown datasets (< 4.1)
  std::uint64_t unknown_ids = 0;           ///< message ids NatNet does not define
  std::uint64_t unsupported = 0;           ///< frames of a version < 3 (or before any SERVERINFO and set_version)
  std::uint64_t rigid_bodies_dropped = 0;  ///< beyond kMaxRigidBodies
  std::uint64_t trailing_bytes = 0;        ///< frames with bytes after the suffix (other than the eod tag)
  std::uint64_t refused() const { return truncated + oversized + malformed + unknown_ids + unsupported; }
};

class Parser {
 public:
  /// The version frames and MODELDEF are decoded by, until a SERVERINFO says another.
  void set_version(const Version& v) { version_ = v; }
  const Version& version() const { return version_; }
  /// Whether a SERVERINFO is followed (default): its NatNet version becomes the parser's.
  void set_follow_server_info(bool follow) { follow_server_info_ = follow; }

  /// One whole datagram. The decoded message stays in the parser until the next call of its kind.
  Kind parse(std::span<const std::uint8_t> datagram);

  const ServerInfo& server_info() const { return server_info_; }
  const ModelDef& model_def() const { return model_def_; }
  const Frame& frame() const { return frame_; }
  /// NAT_CONNECT: the version the client asks for (0.0 when it says none).
  const Version& requested_version() const { return requested_; }
  /// ECHO request/response: the client's u64, and (response) the server's.
  std::uint64_t echo_client() const { return echo_client_; }
  std::uint64_t echo_server() const { return echo_server_; }
  /// The message id of the last datagram (refused or not, when it had a header).
  std::uint16_t last_id() const { return last_id_; }
  /// Why the last refused datagram was refused, in words.
  const char* last_refusal() const { return last_refusal_; }
  const Stats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }

 private:
  Kind refuse(std::uint64_t& counter, const char* why);
  Kind parse_frame(std::span<const std::uint8_t> payload);
  Kind parse_model_def(std::span<const std::uint8_t> payload);
  Kind parse_server_info(std::span<const std::uint8_t> payload);

  Version version_{};
  bool follow_server_info_ = true;
  ServerInfo server_info_;
  ModelDef model_def_;
  Frame frame_;
  Version requested_{};
  std::uint64_t echo_client_ = 0;
  std::uint64_t echo_server_ = 0;
  std::uint16_t last_id_ = 0;
  const char* last_refusal_ = "";
  Stats stats_;
};

// Encoders: the byte count written to `out`, 0 when it does not fit (in `out` or in n_bytes).

std::size_t encode_connect(std::span<std::uint8_t> out, const Version& requested);
std::size_t encode_keep_alive(std::span<std::uint8_t> out);
std::size_t encode_request_model_def(std::span<std::uint8_t> out);
std::size_t encode_echo_request(std::span<std::uint8_t> out, std::uint64_t client_stamp);
std::size_t encode_echo_response(std::span<std::uint8_t> out, std::uint64_t client_stamp, std::uint64_t server_stamp);
/// SERVERINFO; the connection info is written when info.has_connection_info.
std::size_t encode_server_info(std::span<std::uint8_t> out, const ServerInfo& info);
/// MODELDEF of rigid bodies only, laid out for `version` (4.1+: each dataset with its size).
std::size_t encode_model_def(std::span<std::uint8_t> out, std::span<const RigidBodyDescription> bodies,
                             const Version& version);

/// What encode_frame adds besides the rigid bodies (benchmarks, tests): sections a client skips.
struct FrameExtras {
  int markers_per_set = 0;  ///< > 0: one marker set "all" with this many markers
  int unlabeled_markers = 0;
  int labeled_markers = 0;
};
/// FRAMEOFDATA of `frame`'s kept rigid bodies and suffix for `version`, with `extras`; the other
/// sections empty; the eod tag when frame.has_eod.
std::size_t encode_frame(std::span<std::uint8_t> out, const Frame& frame, const Version& version,
                         const FrameExtras& extras = {});

}  // namespace osprey::natnet
