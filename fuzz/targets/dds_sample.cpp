// The DDS sample decoder: the bytes Cyclone DDS would deserialize for a reader, then the codec.
// Input: TYPE (1 byte, an index into codec_type_names() modulo their count), the 4-byte CDR
// encapsulation header (CDR_BE/CDR_LE = XCDR1, CDR2_BE/CDR2_LE = XCDR2) and the serialized sample.
// The sample goes the way a received one goes in Cyclone (dds_stream_normalize_data checks and
// byte-swaps it against the generated type's ops, dds_stream_read builds the C sample), then the
// codec's from_sample turns it into the C++ message (the read path of message_endpoint.cpp) and
// to_json prints it (osprey echo). Fuzzing the wire bytes, not a C struct, keeps every C sample one
// that Cyclone can hand to the codec (a fuzzed struct would hold pointers no reader ever sees).
//
// Open finding (fuzz/README.md): Cyclone DDS 0.10.2 (Debian 12's libddsc) checks an XCDR2 8-byte
// value against 4 bytes, and an array or sequence of n of them against 4n bytes, so it accepts a
// sample up to 4n bytes shorter than its content, byte-swaps (writes) those bytes in place past the
// end when the sample is big-endian, and dds_stream_read reads them. An osprey reader gets such a
// sample whatever its data representation QoS (tests/unit/dds_xcdr2_defect_test.cpp). The target
// reports it as a Finding rather than refusing it: the sample is followed by as many guard bytes as
// it is long (the most the defect can overrun, as n <= size / 4), filled with a pattern, so the
// uninstrumented library cannot corrupt the heap, and the target checks that normalize ended within
// the sample and left the guard alone. `osprey-dev fuzz-smoke` skips this target until the defect
// is fixed.
// fuzz-options: -max_len=4096
#include <dds/ddsi/ddsi_cdrstream.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "fuzz_target.hpp"
#include "osprey/dds/codec.hpp"

namespace {

constexpr std::uint32_t kXcdr1 = 1, kXcdr2 = 2;  // CDR_ENC_VERSION_1, _2 (Cyclone's q_protocol.h)

/// The XCDR version of an encapsulation identifier (0: not one Cyclone accepts for a plain type)
/// and whether the data is big-endian.
std::uint32_t xcdr_version(unsigned char hi, unsigned char lo, bool& big_endian) {
  big_endian = (lo & 1) == 0;
  if (hi != 0) return 0;
  if (lo <= 1) return kXcdr1;             // CDR_BE, CDR_LE
  if (lo == 6 || lo == 7) return kXcdr2;  // CDR2_BE, CDR2_LE
  return 0;
}

}  // namespace

OSPREY_FUZZ_TARGET(dds_sample) {
  namespace fz = osprey::fuzz;
  static const std::vector<std::string> types = osprey::dds::codec_type_names();
  if (input.size() < 5) return;
  const osprey::dds::MessageCodec& codec =
      *osprey::dds::find_codec(types[static_cast<unsigned char>(input[0]) % types.size()]);
  bool big_endian = false;
  const std::uint32_t version =
      xcdr_version(static_cast<unsigned char>(input[1]), static_cast<unsigned char>(input[2]), big_endian);
  if (version == 0) return;
  // Normalize works in place, on `size` bytes followed by the guard (see the top of the file).
  constexpr char kGuard = '\x5a';
  const std::uint32_t size = static_cast<std::uint32_t>(input.size() - 5);
  const std::size_t guard = std::max<std::size_t>(size, 8);
  std::vector<char> payload(size + guard, kGuard);
  std::copy(input.begin() + 5, input.end(), payload.begin());
  const bool swap = big_endian != (DDSRT_ENDIAN == DDSRT_BIG_ENDIAN);
  const dds_topic_descriptor_t& desc = codec.descriptor();
  std::uint32_t offset = 0;
  const bool accepted = dds_stream_normalize_data(payload.data(), &offset, size, swap, version, desc.m_ops) != nullptr;
  const bool guard_intact = std::all_of(payload.begin() + size, payload.end(), [](char c) { return c == kGuard; });
  if (!guard_intact || (accepted && offset > size))
    throw fz::Finding("Cyclone's dds_stream_normalize_data " +
                      std::string(guard_intact ? "accepted" : "wrote past the end of") + " an XCDR" +
                      std::to_string(version) + " " + std::string(codec.type_name()) + " sample of " +
                      std::to_string(size) + " bytes whose content needs " + std::to_string(offset) +
                      " (the open Cyclone 0.10.2 finding, fuzz/README.md)");
  if (!accepted) return;
  dds_istream_t is;
  dds_istream_init(&is, size, payload.data(), version);
  std::vector<char> sample(desc.m_size, 0);
  dds_stream_read(&is, sample.data(), desc.m_ops);
  dds_istream_fini(&is);
  fz::expect_clean([&] {
    const auto message = codec.from_sample(sample.data());
    codec.to_json(message.get());
  });
  dds_stream_free_sample(sample.data(), desc.m_ops);
}
