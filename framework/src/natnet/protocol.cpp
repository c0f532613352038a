// The NatNet codec (osprey/natnet/protocol.hpp). Hand-written: no packaged NatNet library exists
// (Debian, npm); the layouts are the NatNet SDK's, per version, as framework/src/natnet/README.md
// lists them.
#include "osprey/natnet/protocol.hpp"

#include <charconv>
#include <cstring>

namespace osprey::natnet {

namespace {

/// A bounds-checked little-endian cursor over one payload: every read says whether the bytes were
/// there; a failed read leaves the cursor where it was.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::size_t left() const { return bytes_.size() - at_; }
  std::size_t at() const { return at_; }
  bool skip(std::size_t n) {
    if (n > left()) return false;
    at_ += n;
    return true;
  }
  template <class T>
  bool get(T& out) {
    if (sizeof(T) > left()) return false;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(bytes_[at_ + i]) << (8 * i);
    if constexpr (std::is_floating_point_v<T>) {
      if constexpr (sizeof(T) == 4) {
        const auto u = static_cast<std::uint32_t>(v);
        std::memcpy(&out, &u, 4);
      } else {
        std::memcpy(&out, &v, 8);
      }
    } else {
      out = static_cast<T>(v);
    }
    at_ += sizeof(T);
    return true;
  }
  /// A NUL-terminated string; false when no NUL comes before the end.
  bool get_cstring(std::string_view& out) {
    const std::size_t begin = at_;
    for (std::size_t i = begin; i < bytes_.size(); ++i)
      if (bytes_[i] == 0) {
        out = std::string_view(reinterpret_cast<const char*>(bytes_.data() + begin), i - begin);
        at_ = i + 1;
        return true;
      }
    return false;
  }
  bool skip_cstring() {
    std::string_view ignored;
    return get_cstring(ignored);
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

/// A little-endian writer into `out`; `ok()` false once anything did not fit.
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  template <class T>
  void put(T value) {
    if (sizeof(T) > out_.size() - at_) {
      ok_ = false;
      return;
    }
    std::uint64_t v = 0;
    if constexpr (std::is_floating_point_v<T>) {
      if constexpr (sizeof(T) == 4) {
        std::uint32_t u = 0;
        std::memcpy(&u, &value, 4);
        v = u;
      } else {
        std::memcpy(&v, &value, 8);
      }
    } else {
      v = static_cast<std::uint64_t>(value);
    }
    for (std::size_t i = 0; i < sizeof(T); ++i) out_[at_ + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
    at_ += sizeof(T);
  }
  void put_bytes(const void* data, std::size_t n) {
    if (n > out_.size() - at_) {
      ok_ = false;
      return;
    }
    if (n > 0) std::memcpy(out_.data() + at_, data, n);
    at_ += n;
  }
  void put_zeros(std::size_t n) {
    if (n > out_.size() - at_) {
      ok_ = false;
      return;
    }
    std::memset(out_.data() + at_, 0, n);
    at_ += n;
  }
  void put_cstring(std::string_view s) {
    put_bytes(s.data(), s.size());
    put<std::uint8_t>(0);
  }
  /// Writes a u32 at `position` (a size filled in afterwards).
  void patch_i32(std::size_t position, std::int32_t value) {
    if (position + 4 > at_) return;
    for (std::size_t i = 0; i < 4; ++i)
      out_[position + i] = static_cast<std::uint8_t>((static_cast<std::uint32_t>(value) >> (8 * i)) & 0xFF);
  }
  std::size_t at() const { return at_; }
  bool ok() const { return ok_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

/// Header + payload written by `body`, with n_bytes filled in; 0 when it did not fit.
template <class Body>
std::size_t encode_message(std::span<std::uint8_t> out, std::uint16_t id, Body&& body) {
  Writer w(out);
  w.put<std::uint16_t>(id);
  w.put<std::uint16_t>(0);
  body(w);
  if (!w.ok() || w.at() - kHeaderSize > 0xFFFF) return 0;
  const auto n = static_cast<std::uint16_t>(w.at() - kHeaderSize);
  out[2] = static_cast<std::uint8_t>(n & 0xFF);
  out[3] = static_cast<std::uint8_t>(n >> 8);
  return w.at();
}

/// The outcome of reading one section: fine, or refused with a counter and a reason.
enum class Section { Ok, Truncated, Malformed };

/// A section's count (and byte count in 4.1+). A negative count is malformed; the byte count, when
/// there, must fit in what is left.
Section read_count(Reader& r, const Version& v, std::int32_t& count, std::int32_t& bytes) {
  bytes = -1;
  if (!r.get(count)) return Section::Truncated;
  if (count < 0) return Section::Malformed;
  if (v.has_section_sizes()) {
    if (!r.get(bytes)) return Section::Truncated;
    if (bytes < 0) return Section::Malformed;
    if (static_cast<std::size_t>(bytes) > r.left()) return Section::Truncated;
  }
  return Section::Ok;
}

/// Skips `count` records of `size` bytes (count already checked non-negative).
Section skip_records(Reader& r, std::int32_t count, std::size_t size) {
  const std::size_t n = static_cast<std::size_t>(count);
  if (size != 0 && n > r.left() / size) return Section::Truncated;
  r.skip(n * size);
  return Section::Ok;
}

/// In 4.1+, a section's byte count must be what its records took.
Section check_size(const Reader& r, std::size_t begin, std::int32_t bytes) {
  if (bytes < 0) return Section::Ok;
  return r.at() - begin == static_cast<std::size_t>(bytes) ? Section::Ok : Section::Malformed;
}

/// Force plates and devices: per item id, channel count, per channel a frame count and floats.
Section skip_channels(Reader& r, std::int32_t count) {
  for (std::int32_t i = 0; i < count; ++i) {
    std::int32_t id = 0;
    std::int32_t channels = 0;
    if (!r.get(id) || !r.get(channels)) return Section::Truncated;
    if (channels < 0) return Section::Malformed;
    for (std::int32_t c = 0; c < channels; ++c) {
      std::int32_t frames = 0;
      if (!r.get(frames)) return Section::Truncated;
      if (frames < 0) return Section::Malformed;
      if (skip_records(r, frames, 4) != Section::Ok) return Section::Truncated;
    }
  }
  return Section::Ok;
}

bool read_rigid_body(Reader& r, RigidBody& b) {
  return r.get(b.id) && r.get(b.position[0]) && r.get(b.position[1]) && r.get(b.position[2]) &&
         r.get(b.orientation[0]) && r.get(b.orientation[1]) && r.get(b.orientation[2]) && r.get(b.orientation[3]) &&
         r.get(b.mean_error) && r.get(b.params);
}

/// A rigid body description (MODELDEF type 1; also the bones of skeletons and assets).
Section read_rigid_body_description(Reader& r, const Version& v, RigidBodyDescription* out) {
  std::string_view name;
  RigidBodyDescription d;
  if (!r.get_cstring(name)) return Section::Truncated;
  if (!r.get(d.id) || !r.get(d.parent_id) || !r.get(d.offset[0]) || !r.get(d.offset[1]) || !r.get(d.offset[2]))
    return Section::Truncated;
  // NatNet >= 3: the markers' offsets (3 f32) and active labels (i32); >= 4 also their names.
  std::int32_t markers = 0;
  if (!r.get(markers)) return Section::Truncated;
  if (markers < 0) return Section::Malformed;
  if (skip_records(r, markers, 16) != Section::Ok) return Section::Truncated;
  if (v.major >= 4)
    for (std::int32_t m = 0; m < markers; ++m)
      if (!r.skip_cstring()) return Section::Truncated;
  if (out != nullptr) {
    d.name.assign(name);
    *out = std::move(d);
  }
  return Section::Ok;
}

}  // namespace

std::string Version::text() const {
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(build) + "." +
         std::to_string(revision);
}

bool parse_version(std::string_view text, Version& out) {
  std::array<unsigned, 4> parts{};
  std::size_t n = 0;
  const char* p = text.data();
  const char* end = text.data() + text.size();
  while (p < end && n < 4) {
    unsigned value = 0;
    const auto [next, ec] = std::from_chars(p, end, value);
    if (ec != std::errc() || value > 255) return false;
    parts[n++] = value;
    p = next;
    if (p == end) break;
    if (*p != '.') return false;
    ++p;
    if (p == end) return false;
  }
  if (p != end || n < 2) return false;
  out = Version{static_cast<std::uint8_t>(parts[0]), static_cast<std::uint8_t>(parts[1]),
                static_cast<std::uint8_t>(parts[2]), static_cast<std::uint8_t>(parts[3])};
  return true;
}

const RigidBody* Frame::find(std::int32_t id) const {
  for (const RigidBody& b : bodies())
    if (b.id == id) return &b;
  return nullptr;
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Refused: return "refused";
    case Kind::Connect: return "NAT_CONNECT";
    case Kind::ServerInfo: return "NAT_SERVERINFO";
    case Kind::RequestModelDef: return "NAT_REQUEST_MODELDEF";
    case Kind::ModelDef: return "NAT_MODELDEF";
    case Kind::RequestFrame: return "NAT_REQUEST_FRAMEOFDATA";
    case Kind::Frame: return "NAT_FRAMEOFDATA";
    case Kind::KeepAlive: return "NAT_KEEPALIVE";
    case Kind::EchoRequest: return "NAT_ECHOREQUEST";
    case Kind::EchoResponse: return "NAT_ECHORESPONSE";
    case Kind::Request: return "NAT_REQUEST";
    case Kind::Response: return "NAT_RESPONSE";
    case Kind::MessageString: return "NAT_MESSAGESTRING";
    case Kind::Disconnect: return "NAT_DISCONNECT";
    case Kind::Unrecognized: return "NAT_UNRECOGNIZED_REQUEST";
  }
  return "?";
}

Kind Parser::refuse(std::uint64_t& counter, const char* why) {
  ++counter;
  last_refusal_ = why;
  return Kind::Refused;
}

Kind Parser::parse(std::span<const std::uint8_t> datagram) {
  ++stats_.datagrams;
  if (datagram.size() < kHeaderSize) return refuse(stats_.truncated, "shorter than the 4-byte header");
  if (datagram.size() > kMaxPacketSize) return refuse(stats_.oversized, "longer than any NatNet message");
  last_id_ = static_cast<std::uint16_t>(datagram[0] | (datagram[1] << 8));
  const std::size_t n = static_cast<std::size_t>(datagram[2] | (datagram[3] << 8));
  if (datagram.size() - kHeaderSize < n) return refuse(stats_.truncated, "shorter than its header's size");
  if (datagram.size() - kHeaderSize > n) return refuse(stats_.oversized, "longer than its header's size");
  const std::span<const std::uint8_t> payload = datagram.subspan(kHeaderSize, n);
  Reader r(payload);
  switch (last_id_) {
    case kConnect:
      requested_ = {};
      if (payload.size() >= 269) {
        requested_ = Version{payload[265], payload[266], payload[267], payload[268]};
      }
      return Kind::Connect;
    case kServerInfo: return parse_server_info(payload);
    case kRequestModelDef: return Kind::RequestModelDef;
    case kModelDef: return parse_model_def(payload);
    case kRequestFrameOfData: return Kind::RequestFrame;
    case kFrameOfData: return parse_frame(payload);
    case kKeepAlive: return Kind::KeepAlive;
    case kEchoRequest:
      if (!r.get(echo_client_)) return refuse(stats_.truncated, "ECHOREQUEST without its 8-byte stamp");
      return Kind::EchoRequest;
    case kEchoResponse:
      if (!r.get(echo_client_) || !r.get(echo_server_))
        return refuse(stats_.truncated, "ECHORESPONSE without its two 8-byte stamps");
      return Kind::EchoResponse;
    case kRequest: return Kind::Request;
    case kResponse: return Kind::Response;
    case kMessageString: return Kind::MessageString;
    case kDisconnect:
    case kDisconnectByTimeout: return Kind::Disconnect;
    case kUnrecognizedRequest: return Kind::Unrecognized;
    default: return refuse(stats_.unknown_ids, "unknown message id");
  }
}

Kind Parser::parse_server_info(std::span<const std::uint8_t> payload) {
  if (payload.size() < kServerInfoCommonSize)
    return refuse(stats_.truncated, "SERVERINFO shorter than name, versions (264 bytes)");
  ServerInfo s;
  const auto* name = reinterpret_cast<const char*>(payload.data());
  s.app_name.assign(name, strnlen(name, kNameLength));
  std::memcpy(s.app_version.data(), payload.data() + kNameLength, 4);
  s.natnet =
      Version{payload[kNameLength + 4], payload[kNameLength + 5], payload[kNameLength + 6], payload[kNameLength + 7]};
  if (payload.size() >= kServerInfoSize) {
    Reader r(payload.subspan(kServerInfoCommonSize));
    std::uint8_t multicast = 0;
    r.get(s.clock_frequency);
    r.get(s.data_port);
    r.get(multicast);
    s.multicast = multicast != 0;
    for (auto& b : s.multicast_group) r.get(b);
    s.has_connection_info = true;
  }
  server_info_ = std::move(s);
  if (follow_server_info_) version_ = server_info_.natnet;
  return Kind::ServerInfo;
}

Kind Parser::parse_model_def(std::span<const std::uint8_t> payload) {
  if (!version_.supported()) return refuse(stats_.unsupported, "MODELDEF before any SERVERINFO of NatNet >= 3");
  Reader r(payload);
  std::int32_t count = 0;
  if (!r.get(count)) return refuse(stats_.truncated, "MODELDEF without its dataset count");
  if (count < 0) return refuse(stats_.malformed, "MODELDEF with a negative dataset count");
  ModelDef out;
  out.datasets = static_cast<std::uint32_t>(count);
  for (std::int32_t i = 0; i < count; ++i) {
    std::int32_t type = 0;
    if (!r.get(type)) return refuse(stats_.truncated, "MODELDEF cut in a dataset's type");
    std::int32_t size = -1;
    if (version_.has_section_sizes()) {
      if (!r.get(size)) return refuse(stats_.truncated, "MODELDEF cut in a dataset's size");
      if (size < 0) return refuse(stats_.malformed, "MODELDEF dataset with a negative size");
      if (static_cast<std::size_t>(size) > r.left()) return refuse(stats_.truncated, "MODELDEF dataset past the end");
    }
    const std::size_t begin = r.at();
    Section s = Section::Ok;
    if (type == 1) {
      RigidBodyDescription d;
      s = read_rigid_body_description(r, version_, &d);
      if (s == Section::Ok) {
        if (out.rigid_bodies.size() < kMaxRigidBodies)
          out.rigid_bodies.push_back(std::move(d));
        else
          ++out.rigid_bodies_dropped;
      }
    } else if (size >= 0) {
      r.skip(static_cast<std::size_t>(size));  // 4.1+: any other dataset by its size
    } else if (type == 0) {
      // < 4.1 without sizes: walk the kinds whose layout is known. Marker set: name, n names.
      std::int32_t markers = 0;
      if (!r.skip_cstring() || !r.get(markers))
        s = Section::Truncated;
      else if (markers < 0)
        s = Section::Malformed;
      for (std::int32_t m = 0; s == Section::Ok && m < markers; ++m)
        if (!r.skip_cstring()) s = Section::Truncated;
    } else if (type == 2) {
      // Skeleton: name, id, bone count, bones (rigid body descriptions).
      std::int32_t id = 0;
      std::int32_t bones = 0;
      if (!r.skip_cstring() || !r.get(id) || !r.get(bones))
        s = Section::Truncated;
      else if (bones < 0)
        s = Section::Malformed;
      for (std::int32_t b = 0; s == Section::Ok && b < bones; ++b)
        s = read_rigid_body_description(r, version_, nullptr);
    } else if (type == 5) {
      // Camera: name, position (3 f32), orientation (4 f32).
      if (!r.skip_cstring() || !r.skip(28)) s = Section::Truncated;
    } else if (type == 3) {
      // Force plate: id, serial, width, length, origin (3 f32), calibration matrix (12 x 12 f32),
      // corners (4 x 3 f32), plate type, channel data type, channel count, channel names.
      std::int32_t channels = 0;
      if (!r.skip(4) || !r.skip_cstring() || !r.skip(4 * (2 + 3 + 144 + 12) + 8) || !r.get(channels))
        s = Section::Truncated;
      else if (channels < 0)
        s = Section::Malformed;
      for (std::int32_t c = 0; s == Section::Ok && c < channels; ++c)
        if (!r.skip_cstring()) s = Section::Truncated;
    } else if (type == 4) {
      // Device: id, name, serial, device type, channel data type, channel count, channel names.
      std::int32_t channels = 0;
      if (!r.skip(4) || !r.skip_cstring() || !r.skip_cstring() || !r.skip(8) || !r.get(channels))
        s = Section::Truncated;
      else if (channels < 0)
        s = Section::Malformed;
      for (std::int32_t c = 0; s == Section::Ok && c < channels; ++c)
        if (!r.skip_cstring()) s = Section::Truncated;
    } else {
      // A kind this parser does not know, without a size (< 4.1): where the next dataset begins
      // cannot be found.
      return refuse(stats_.malformed, "MODELDEF dataset of an unknown kind without a size (< 4.1)");
    }
    if (s == Section::Truncated) return refuse(stats_.truncated, "MODELDEF cut inside a dataset");
    if (s == Section::Malformed) return refuse(stats_.malformed, "MODELDEF dataset with a negative count");
    if (size >= 0 && r.at() - begin != static_cast<std::size_t>(size)) {
      // A rigid body whose description is shorter than its size (a newer server's added fields):
      // the size decides where the next dataset begins.
      if (r.at() - begin > static_cast<std::size_t>(size))
        return refuse(stats_.malformed, "MODELDEF rigid body longer than its dataset size");
      r.skip(static_cast<std::size_t>(size) - (r.at() - begin));
    }
  }
  model_def_ = std::move(out);
  return Kind::ModelDef;
}

Kind Parser::parse_frame(std::span<const std::uint8_t> payload) {
  if (!version_.supported()) return refuse(stats_.unsupported, "FRAMEOFDATA of NatNet < 3 (or before SERVERINFO)");
  const Version& v = version_;
  Reader r(payload);
  Frame& f = frame_;
  f.rigid_bodies_kept = 0;
  f.has_eod = false;
  f.assets = 0;
  const auto refused = [&](Section s, const char* what) {
    return s == Section::Truncated ? refuse(stats_.truncated, what) : refuse(stats_.malformed, what);
  };
  std::int32_t bytes = -1;
  std::size_t begin = 0;
  Section s = Section::Ok;
  if (!r.get(f.frame_number)) return refuse(stats_.truncated, "FRAMEOFDATA without its frame number");

  // Marker sets: name, count, count x (x y z).
  if ((s = read_count(r, v, f.marker_sets, bytes)) != Section::Ok) return refused(s, "frame cut in marker sets");
  begin = r.at();
  for (std::int32_t i = 0; i < f.marker_sets; ++i) {
    std::int32_t markers = 0;
    if (!r.skip_cstring() || !r.get(markers)) return refuse(stats_.truncated, "frame cut in a marker set");
    if (markers < 0) return refuse(stats_.malformed, "marker set with a negative count");
    if (skip_records(r, markers, 12) != Section::Ok) return refuse(stats_.truncated, "frame cut in a marker set");
  }
  if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "marker sets' size disagrees");

  // Legacy unlabeled ("other") markers.
  if ((s = read_count(r, v, f.unlabeled_markers, bytes)) != Section::Ok) return refused(s, "frame cut in markers");
  begin = r.at();
  if (skip_records(r, f.unlabeled_markers, 12) != Section::Ok) return refuse(stats_.truncated, "frame cut in markers");
  if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "markers' size disagrees");

  // Rigid bodies.
  if ((s = read_count(r, v, f.rigid_body_count, bytes)) != Section::Ok) return refused(s, "frame cut in rigid bodies");
  begin = r.at();
  if (static_cast<std::size_t>(f.rigid_body_count) > r.left() / kRigidBodySize)
    return refuse(stats_.truncated, "frame cut in rigid bodies");
  for (std::int32_t i = 0; i < f.rigid_body_count; ++i) {
    if (f.rigid_bodies_kept < kMaxRigidBodies) {
      read_rigid_body(r, f.rigid_bodies[f.rigid_bodies_kept++]);
    } else {
      r.skip(kRigidBodySize);
      ++stats_.rigid_bodies_dropped;
    }
  }
  if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "rigid bodies' size disagrees");

  // Skeletons: id, rigid body count, rigid bodies.
  if ((s = read_count(r, v, f.skeletons, bytes)) != Section::Ok) return refused(s, "frame cut in skeletons");
  begin = r.at();
  for (std::int32_t i = 0; i < f.skeletons; ++i) {
    std::int32_t id = 0;
    std::int32_t bones = 0;
    if (!r.get(id) || !r.get(bones)) return refuse(stats_.truncated, "frame cut in a skeleton");
    if (bones < 0) return refuse(stats_.malformed, "skeleton with a negative count");
    if (skip_records(r, bones, kRigidBodySize) != Section::Ok)
      return refuse(stats_.truncated, "frame cut in a skeleton");
  }
  if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "skeletons' size disagrees");

  // Assets (4.1+): id, rigid bodies (38 bytes each), markers (26 bytes each).
  if (v.has_section_sizes()) {
    if ((s = read_count(r, v, f.assets, bytes)) != Section::Ok) return refused(s, "frame cut in assets");
    begin = r.at();
    for (std::int32_t i = 0; i < f.assets; ++i) {
      std::int32_t id = 0;
      std::int32_t n = 0;
      if (!r.get(id) || !r.get(n)) return refuse(stats_.truncated, "frame cut in an asset");
      if (n < 0) return refuse(stats_.malformed, "asset with a negative count");
      if (skip_records(r, n, kRigidBodySize) != Section::Ok) return refuse(stats_.truncated, "frame cut in an asset");
      if (!r.get(n)) return refuse(stats_.truncated, "frame cut in an asset");
      if (n < 0) return refuse(stats_.malformed, "asset with a negative count");
      if (skip_records(r, n, kLabeledMarkerSize) != Section::Ok)
        return refuse(stats_.truncated, "frame cut in an asset");
    }
    if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "assets' size disagrees");
  }

  // Labeled markers.
  if ((s = read_count(r, v, f.labeled_markers, bytes)) != Section::Ok)
    return refused(s, "frame cut in labeled markers");
  begin = r.at();
  if (skip_records(r, f.labeled_markers, kLabeledMarkerSize) != Section::Ok)
    return refuse(stats_.truncated, "frame cut in labeled markers");
  if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "labeled markers' size disagrees");

  // Force plates, then devices: id, channels, per channel a frame count and that many f32.
  if ((s = read_count(r, v, f.force_plates, bytes)) != Section::Ok) return refused(s, "frame cut in force plates");
  begin = r.at();
  if ((s = skip_channels(r, f.force_plates)) != Section::Ok) return refused(s, "frame cut in force plates");
  if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "force plates' size disagrees");
  if ((s = read_count(r, v, f.devices, bytes)) != Section::Ok) return refused(s, "frame cut in devices");
  begin = r.at();
  if ((s = skip_channels(r, f.devices)) != Section::Ok) return refused(s, "frame cut in devices");
  if (check_size(r, begin, bytes) != Section::Ok) return refuse(stats_.malformed, "devices' size disagrees");

  // The suffix: timecode, subframe, timestamp (f64), the three high-resolution stamps (>= 3), the
  // precision timestamp (>= 4), params; then, from Motive, the end-of-data tag.
  if (!r.get(f.timecode) || !r.get(f.timecode_sub) || !r.get(f.timestamp) || !r.get(f.mid_exposure) ||
      !r.get(f.data_received) || !r.get(f.transmit))
    return refuse(stats_.truncated, "frame cut in its suffix");
  f.precision_seconds = 0;
  f.precision_fraction = 0;
  if (v.major >= 4 && (!r.get(f.precision_seconds) || !r.get(f.precision_fraction)))
    return refuse(stats_.truncated, "frame cut in its precision timestamp");
  if (!r.get(f.params)) return refuse(stats_.truncated, "frame cut in its parameters");
  if (r.left() == 4) {
    std::int32_t eod = 0;
    r.get(eod);
    f.has_eod = true;
  } else if (r.left() != 0) {
    ++stats_.trailing_bytes;  // a newer server's additions: what is known is kept
  }
  ++stats_.frames;
  return Kind::Frame;
}

std::size_t encode_connect(std::span<std::uint8_t> out, const Version& requested) {
  return encode_message(out, kConnect, [&](Writer& w) {
    std::array<std::uint8_t, kConnectPayloadSize> p{};
    p[0] = 'P';
    p[1] = 'i';
    p[2] = 'n';
    p[3] = 'g';
    p[265] = requested.major;
    p[266] = requested.minor;
    p[267] = requested.build;
    p[268] = requested.revision;
    w.put_bytes(p.data(), p.size());
  });
}

std::size_t encode_keep_alive(std::span<std::uint8_t> out) {
  return encode_message(out, kKeepAlive, [](Writer&) {});
}

std::size_t encode_request_model_def(std::span<std::uint8_t> out) {
  return encode_message(out, kRequestModelDef, [](Writer&) {});
}

std::size_t encode_echo_request(std::span<std::uint8_t> out, std::uint64_t client_stamp) {
  return encode_message(out, kEchoRequest, [&](Writer& w) { w.put(client_stamp); });
}

std::size_t encode_echo_response(std::span<std::uint8_t> out, std::uint64_t client_stamp, std::uint64_t server_stamp) {
  return encode_message(out, kEchoResponse, [&](Writer& w) {
    w.put(client_stamp);
    w.put(server_stamp);
  });
}

std::size_t encode_server_info(std::span<std::uint8_t> out, const ServerInfo& info) {
  return encode_message(out, kServerInfo, [&](Writer& w) {
    std::array<char, kNameLength> name{};
    std::memcpy(name.data(), info.app_name.data(), std::min(info.app_name.size(), kNameLength - 1));
    w.put_bytes(name.data(), name.size());
    w.put_bytes(info.app_version.data(), 4);
    w.put(info.natnet.major);
    w.put(info.natnet.minor);
    w.put(info.natnet.build);
    w.put(info.natnet.revision);
    if (info.has_connection_info) {
      w.put(info.clock_frequency);
      w.put(info.data_port);
      w.put<std::uint8_t>(info.multicast ? 1 : 0);
      w.put_bytes(info.multicast_group.data(), 4);
    }
  });
}

std::size_t encode_model_def(std::span<std::uint8_t> out, std::span<const RigidBodyDescription> bodies,
                             const Version& version) {
  return encode_message(out, kModelDef, [&](Writer& w) {
    w.put(static_cast<std::int32_t>(bodies.size()));
    for (const RigidBodyDescription& b : bodies) {
      w.put<std::int32_t>(1);
      std::size_t size_at = 0;
      if (version.has_section_sizes()) {
        size_at = w.at();
        w.put<std::int32_t>(0);
      }
      const std::size_t begin = w.at();
      w.put_cstring(b.name);
      w.put(b.id);
      w.put(b.parent_id);
      for (float x : b.offset) w.put(x);
      w.put<std::int32_t>(0);  // no markers described
      if (version.has_section_sizes()) w.patch_i32(size_at, static_cast<std::int32_t>(w.at() - begin));
    }
  });
}

std::size_t encode_frame(std::span<std::uint8_t> out, const Frame& frame, const Version& version,
                         const FrameExtras& extras) {
  const bool sizes = version.has_section_sizes();
  return encode_message(out, kFrameOfData, [&](Writer& w) {
    std::size_t size_at = 0;
    std::size_t begin = 0;
    const auto open = [&](std::int32_t count) {
      w.put(count);
      if (sizes) {
        size_at = w.at();
        w.put<std::int32_t>(0);
      }
      begin = w.at();
    };
    const auto close = [&] {
      if (sizes) w.patch_i32(size_at, static_cast<std::int32_t>(w.at() - begin));
    };
    w.put(frame.frame_number);
    open(extras.markers_per_set > 0 ? 1 : 0);
    if (extras.markers_per_set > 0) {
      w.put_cstring("all");
      w.put(static_cast<std::int32_t>(extras.markers_per_set));
      for (int m = 0; m < extras.markers_per_set; ++m)
        for (int k = 0; k < 3; ++k) w.put(0.1f * static_cast<float>(m + k));
    }
    close();
    open(extras.unlabeled_markers);
    for (int m = 0; m < extras.unlabeled_markers; ++m)
      for (int k = 0; k < 3; ++k) w.put(-0.1f * static_cast<float>(m + k));
    close();
    open(static_cast<std::int32_t>(frame.rigid_bodies_kept));
    for (const RigidBody& b : frame.bodies()) {
      w.put(b.id);
      for (float x : b.position) w.put(x);
      for (float x : b.orientation) w.put(x);
      w.put(b.mean_error);
      w.put(b.params);
    }
    close();
    open(0);  // skeletons
    close();
    if (sizes) {
      open(0);  // assets
      close();
    }
    open(extras.labeled_markers);
    for (int m = 0; m < extras.labeled_markers; ++m) {
      w.put(static_cast<std::int32_t>((1 << 16) | m));
      for (int k = 0; k < 3; ++k) w.put(0.01f * static_cast<float>(m * 3 + k));
      w.put(0.014f);
      w.put<std::int16_t>(0);
      w.put(0.0002f);
    }
    close();
    open(0);  // force plates
    close();
    open(0);  // devices
    close();
    w.put(frame.timecode);
    w.put(frame.timecode_sub);
    w.put(frame.timestamp);
    w.put(frame.mid_exposure);
    w.put(frame.data_received);
    w.put(frame.transmit);
    if (version.major >= 4) {
      w.put(frame.precision_seconds);
      w.put(frame.precision_fraction);
    }
    w.put(frame.params);
    if (frame.has_eod) w.put<std::int32_t>(0);
  });
}

}  // namespace osprey::natnet
