// The NatNet parser (osprey/natnet/protocol.hpp), sans I/O: its refusals are counted, never thrown.
// Input: one mode byte, then datagrams, each a u16 LE length and that many bytes (the last takes
// what is left). Mode bits 0..1: the version the parser starts with (3.0, 3.1, 4.0, 4.1); bit 2:
// SERVERINFO does not change it. Findings besides crashes: a delivered frame whose rigid bodies do
// not encode and parse back to themselves, more bodies kept than the count or the maximum, and
// counters that do not add up (every datagram delivered or refused exactly once).
// fuzz-options: -max_len=16384
#include <algorithm>
#include <array>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "osprey/natnet/protocol.hpp"
#include "osprey/natnet/up_axis.hpp"

namespace {

namespace nn = osprey::natnet;
using osprey::fuzz::Finding;

constexpr std::array<nn::Version, 4> kVersions = {nn::Version{3, 0, 0, 0}, nn::Version{3, 1, 0, 0},
                                                  nn::Version{4, 0, 0, 0}, nn::Version{4, 1, 0, 0}};

bool same(const nn::RigidBody& a, const nn::RigidBody& b) {
  return a.id == b.id && a.params == b.params && std::memcmp(a.position.data(), b.position.data(), 12) == 0 &&
         std::memcmp(a.orientation.data(), b.orientation.data(), 16) == 0 &&
         std::memcmp(&a.mean_error, &b.mean_error, 4) == 0;
}

void check_frame(const nn::Frame& f, const nn::Version& v) {
  const auto count = static_cast<std::size_t>(std::max(0, f.rigid_body_count));
  if (f.rigid_bodies_kept != std::min(count, nn::kMaxRigidBodies))
    throw Finding("kept rigid bodies disagree with the frame's count");
  static std::vector<std::uint8_t> out(nn::kMaxPacketSize);
  const std::size_t n = nn::encode_frame(out, f, v);
  if (n == 0) return;  // 64 bodies and a long suffix still fit; only a pathological frame would not
  nn::Parser again;
  again.set_version(v);
  if (again.parse({out.data(), n}) != nn::Kind::Frame)
    throw Finding("a delivered frame does not encode and parse back");
  const nn::Frame& g = again.frame();
  if (g.rigid_bodies_kept != f.rigid_bodies_kept || g.frame_number != f.frame_number || g.transmit != f.transmit ||
      g.mid_exposure != f.mid_exposure)
    throw Finding("a re-encoded frame differs");
  for (std::size_t i = 0; i < f.rigid_bodies_kept; ++i)
    if (!same(f.rigid_bodies[i], g.rigid_bodies[i])) throw Finding("a re-encoded rigid body differs");
  for (const nn::RigidBody& b : f.bodies()) (void)nn::to_world(nn::UpAxis::Y, b);  // NaN and inf included
}

}  // namespace

OSPREY_FUZZ_TARGET(natnet) {
  if (input.empty()) return;
  const auto mode = static_cast<unsigned char>(input[0]);
  nn::Parser parser;
  parser.set_version(kVersions[mode & 3]);
  parser.set_follow_server_info((mode & 4) == 0);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(input.data()) + 1;
  std::size_t left = input.size() - 1;
  std::uint64_t delivered = 0;
  while (left > 0) {
    std::size_t n = left;
    if (left >= 2) {
      n = std::min<std::size_t>(static_cast<std::size_t>(bytes[0] | (bytes[1] << 8)), left - 2);
      bytes += 2;
      left -= 2;
    }
    const nn::Kind k = parser.parse({bytes, n});
    if (k != nn::Kind::Refused) ++delivered;
    if (k == nn::Kind::Frame) check_frame(parser.frame(), parser.version());
    if (k == nn::Kind::ModelDef && parser.model_def().rigid_bodies.size() > nn::kMaxRigidBodies)
      throw Finding("more rigid body descriptions kept than the maximum");
    bytes += n;
    left -= n;
  }
  if (delivered + parser.stats().refused() != parser.stats().datagrams)
    throw Finding("datagrams not delivered or refused exactly once");
}
