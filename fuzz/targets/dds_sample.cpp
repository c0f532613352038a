// The DDS sample decoder: the bytes a peer sends, through osprey's receive path, then the codec.
// Input: TYPE (1 byte, an index into codec_type_names() modulo their count), the 4-byte CDR
// encapsulation header (CDR_BE/CDR_LE = XCDR1, CDR2_BE/CDR2_LE = XCDR2, ...) and the serialized
// sample. The sample goes the way a received one goes: into the serdata ops of osprey's sertype
// of a topic of the type (ddsi_serdata_from_ser_iov, the entry point Cyclone's receive path and
// local delivery call; framework/src/dds/guarded_sertype.hpp), which refuses every encoding but
// XCDR1 and every length that does not fit the type before Cyclone's dds_stream_normalize checks
// and byte-swaps it; then to_sample (dds_stream_read builds the C sample, what a reader takes),
// the codec's from_sample (the read path of message_endpoint.cpp) and to_json (osprey echo).
// Fuzzing the wire bytes, not a C struct, keeps every C sample one that Cyclone can hand to the
// codec (a fuzzed struct would hold pointers no reader ever sees).
//
// Cyclone DDS 0.10.2 (Debian 12's libddsc) checks an XCDR2 8-byte value against 4 bytes
// (fuzz/README.md, "Fixed findings"); the library is not instrumented, so the target checks what
// ASan cannot see there: a sample osprey's sertype accepts must be XCDR1, and Cyclone's
// normalize of it, run again on a copy followed by as many guard bytes as it is long (the most
// such a defect can overrun), must end within the sample and leave the guard alone.
// fuzz-options: -max_len=4096
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <vector>

#include "fuzz_target.hpp"
#include "osprey/dds/codec.hpp"
#include "osprey/dds/entities.hpp"

namespace {

namespace fz = osprey::fuzz;

constexpr std::uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1 (Cyclone's q_protocol.h)
// A domain of this process alone: its participant only has topics (no reader or writer).
constexpr std::uint32_t kFuzzDomain = 229;

/// One osprey topic per codec type, for the sertypes (made once, kept for the process).
struct Topics {
  osprey::dds::Participant participant{kFuzzDomain};
  std::vector<const osprey::dds::MessageCodec*> codecs;
  std::vector<std::unique_ptr<osprey::dds::Topic>> topics;
  Topics() {
    for (const std::string& type : osprey::dds::codec_type_names()) {
      codecs.push_back(osprey::dds::find_codec(type));
      topics.push_back(std::make_unique<osprey::dds::Topic>(participant, codecs.back()->descriptor(),
                                                            "osprey_fuzz/" + std::to_string(topics.size())));
    }
  }
};

/// Cyclone's normalize of an accepted XCDR1 sample ends within it and writes nothing past it.
void check_normalize(const std::vector<char>& bytes, const osprey::dds::MessageCodec& codec) {
  constexpr char kGuard = '\x5a';
  const auto size = static_cast<std::uint32_t>(bytes.size() - 4);
  std::vector<char> payload(size + std::max<std::size_t>(size, 8), kGuard);
  std::copy(bytes.begin() + 4, bytes.end(), payload.begin());
  const bool big_endian = bytes[1] == 0;
  const bool swap = big_endian != (DDSRT_ENDIAN == DDSRT_BIG_ENDIAN);
  std::uint32_t offset = 0;
  const bool accepted =
      dds_stream_normalize_data(payload.data(), &offset, size, swap, kXcdr1, codec.descriptor().m_ops) != nullptr;
  const bool guard_intact = std::all_of(payload.begin() + size, payload.end(), [](char c) { return c == kGuard; });
  if (!accepted || !guard_intact || offset > size)
    throw fz::Finding("Cyclone's dds_stream_normalize_data " +
                      std::string(!guard_intact ? "wrote past the end of"
                                  : accepted    ? "accepted"
                                                : "refused") +
                      " an XCDR1 " + std::string(codec.type_name()) + " sample of " + std::to_string(size) +
                      " bytes (content " + std::to_string(offset) + ") that osprey's sertype accepted");
}

}  // namespace

OSPREY_FUZZ_TARGET(dds_sample) {
  static const Topics* topics = new Topics;  // reachable until exit (Cyclone's threads use it)
  if (input.size() < 5) return;
  const std::size_t index = static_cast<unsigned char>(input[0]) % topics->codecs.size();
  const osprey::dds::MessageCodec& codec = *topics->codecs[index];
  const ddsi_sertype* type = topics->topics[index]->sertype();
  std::vector<char> bytes(input.begin() + 1, input.end());
  ddsrt_iovec_t iov;
  iov.iov_base = bytes.data();
  iov.iov_len = static_cast<decltype(iov.iov_len)>(bytes.size());
  ddsi_serdata* d = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, bytes.size());
  if (d == nullptr) return;  // refused, by osprey's check or by Cyclone's
  struct Unref {
    ddsi_serdata* d;
    ~Unref() { ddsi_serdata_unref(d); }
  } unref{d};
  if (bytes[0] != 0 || (bytes[1] != 0 && bytes[1] != 1))
    throw fz::Finding("osprey's sertype accepted a " + std::string(codec.type_name()) +
                      " sample whose encoding is not XCDR1");
  check_normalize(bytes, codec);
  const dds_topic_descriptor_t& desc = codec.descriptor();
  std::vector<std::max_align_t> sample(desc.m_size / sizeof(std::max_align_t) + 1);
  std::memset(sample.data(), 0, sample.size() * sizeof(std::max_align_t));
  if (!ddsi_serdata_to_sample(d, sample.data(), nullptr, nullptr))
    throw fz::Finding("Cyclone accepted a " + std::string(codec.type_name()) + " sample it then could not read");
  fz::expect_clean([&] {
    const auto message = codec.from_sample(sample.data());
    codec.to_json(message.get());
  });
  dds_stream_free_sample(sample.data(), desc.m_ops);
}
