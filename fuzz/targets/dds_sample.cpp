// The DDS sample decoder: the bytes Cyclone DDS would deserialize for a reader, then the codec.
// Input: TYPE (1 byte, an index into codec_type_names() modulo their count), the 4-byte CDR
// encapsulation header (CDR_BE/CDR_LE = XCDR1, CDR2_BE/CDR2_LE = XCDR2) and the serialized sample.
// The sample goes the way a received one goes in Cyclone (dds_stream_normalize_data checks and
// byte-swaps it against the generated type's ops, dds_stream_read builds the C sample), then the
// codec's from_sample turns it into the C++ message (the read path of message_endpoint.cpp) and
// to_json prints it (osprey echo). Fuzzing the wire bytes, not a C struct, keeps every C sample one
// that Cyclone can hand to the codec (a fuzzed struct would hold pointers no reader ever sees).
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
  // Normalize works in place. kSlack zero bytes follow the sample: Cyclone's defect below also
  // byte-swaps (writes) past the end, which would corrupt the heap outside ASan's view.
  constexpr std::size_t kSlack = 64;
  const std::uint32_t size = static_cast<std::uint32_t>(input.size() - 5);
  std::vector<char> payload(size + kSlack, 0);
  std::copy(input.begin() + 5, input.end(), payload.begin());
  const bool swap = big_endian != (DDSRT_ENDIAN == DDSRT_BIG_ENDIAN);
  const dds_topic_descriptor_t& desc = codec.descriptor();
  std::uint32_t offset = 0;
  if (!dds_stream_normalize_data(payload.data(), &offset, size, swap, version, desc.m_ops)) return;
  // Cyclone 0.10.2 accepts an XCDR2 array of 8-byte values that runs past the end (offset > size;
  // an Imu of 44..55 bytes for its 56), byte-swapping it in place when the sample is big-endian,
  // and dds_stream_read then reads beyond the buffer: a defect of Cyclone's, not of the codec
  // (fuzz/README.md). Refused here as a correct normalize would.
  if (offset > size) return;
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
