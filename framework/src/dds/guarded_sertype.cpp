#include "guarded_sertype.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_serdata_default.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>
#include <dds/ddsrt/heap.h>
#include <dds/ddsrt/string.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "osprey/dds/entities.hpp"
#include "osprey/dds/error.hpp"

namespace osprey::dds {
namespace detail {
namespace {

// The encoding identifier, the first 2 bytes of a serialized sample (big-endian on the wire), and
// the XCDR versions (DDSI-RTPS 2.5 10.2, XTypes 1.3 7.6.3.1.2; q_protocol.h).
constexpr unsigned char kCdrBe = 0x00, kCdrLe = 0x01;
constexpr std::uint32_t kXcdr1 = 1, kXcdr2 = 2;
constexpr std::size_t kHeaderBytes = 4;
// A fixed-size type's sample may carry up to 3 bytes of padding to a multiple of 4.
constexpr std::uint32_t kMaxPadding = 3;

/// What a type's received samples are checked against, and its refusals. One per type name in
/// the process, never freed (Cyclone's receive threads may use it until the process ends).
struct Guard {
  std::string type_name;
  std::uint32_t min_payload = 0;  ///< XCDR1 bytes after the header of the smallest sample
  std::uint32_t max_payload = 0;  ///< of the largest (0: no bound, the type is not of fixed size)
  std::atomic<std::uint64_t> refused{0};
  std::mutex mutex;  // last_reason
  std::string last_reason;
};

std::mutex guards_mutex;
std::map<std::string, Guard*>& guards() {
  static auto* g = new std::map<std::string, Guard*>;  // outlives every Cyclone thread
  return *g;
}

/// osprey's sertype: Cyclone's default layout (its serdata ops cast the type to it) and the guard.
struct GuardedSertype {
  ddsi_sertype_default d;
  Guard* guard;
};
static_assert(offsetof(GuardedSertype, d) == 0);

void refuse(const ddsi_sertype* type, const std::string& reason) {
  Guard& g = *reinterpret_cast<const GuardedSertype*>(type)->guard;
  const std::uint64_t n = g.refused.fetch_add(1) + 1;
  {
    std::lock_guard lock(g.mutex);
    g.last_reason = reason;
  }
  if (n == 1)  // Cyclone's receive thread: once per type, the counter has the rest
    std::fprintf(stderr, "osprey dds: refused a received sample of %s: %s (refusals of this type are counted)\n",
                 g.type_name.c_str(), reason.c_str());
}

std::string hex2(unsigned char a, unsigned char b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x%02x", a, b);
  return buf;
}

/// Whether a received sample of `size` bytes (header included) whose first bytes are `header`
/// may go to Cyclone's deserializer; if not, counts it and says why.
bool admit(const ddsi_sertype* type, ddsi_serdata_kind kind, const unsigned char* header, std::size_t size) {
  if (size < kHeaderBytes || header == nullptr) {
    refuse(type, "a sample of " + std::to_string(size) + " bytes, shorter than its 4-byte encoding header");
    return false;
  }
  if (header[0] != 0 || (header[1] != kCdrBe && header[1] != kCdrLe)) {
    const bool xcdr2 = header[0] == 0 && header[1] >= 0x06 && header[1] <= 0x0b;
    refuse(type, "encoding " + hex2(header[0], header[1]) + (xcdr2 ? " (XCDR2)" : "") +
                     " is not XCDR1 (CDR_BE 0x0000 or CDR_LE 0x0001); osprey writes and reads XCDR1 only "
                     "(Cyclone DDS 0.10.2 checks XCDR2 samples against too few bytes)");
    return false;
  }
  if (kind != SDK_DATA) return true;  // a key (osprey's types have none): Cyclone's XCDR1 check
  const Guard& g = *reinterpret_cast<const GuardedSertype*>(type)->guard;
  const std::size_t payload = size - kHeaderBytes;
  if (payload < g.min_payload || (g.max_payload > 0 && payload > g.max_payload)) {
    refuse(type, std::to_string(payload) + " bytes of XCDR1 data, where the type needs " +
                     (g.max_payload > 0 ? std::to_string(g.min_payload) + " to " + std::to_string(g.max_payload)
                                        : "at least " + std::to_string(g.min_payload)));
    return false;
  }
  return true;
}

// The four serdata ops Cyclone's default sertype uses, and osprey's checked copy of each.
constexpr std::size_t kOpsCount = 4;
const std::array<const ddsi_serdata_ops*, kOpsCount> kCycloneOps = {
    &ddsi_serdata_ops_cdr, &ddsi_serdata_ops_cdr_nokey, &ddsi_serdata_ops_xcdr2, &ddsi_serdata_ops_xcdr2_nokey};

/// The first header bytes of a fragment chain: Cyclone guarantees that the first fragment holds
/// the encoding header whole (ddsi_serdata.h); null if it does not.
const unsigned char* chain_header(const nn_rdata* fragchain) {
  if (fragchain == nullptr || fragchain->min != 0 || fragchain->maxp1 < kHeaderBytes) return nullptr;
  // NN_RMSG_PAYLOADOFF(rmsg, NN_RDATA_PAYLOAD_OFF(rdata)): the packet follows its nn_rmsg.
  return reinterpret_cast<const unsigned char*>(fragchain->rmsg + 1) + fragchain->payload_zoff;
}

template <std::size_t I>
ddsi_serdata* checked_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* fragchain,
                               std::size_t size) {
  if (!admit(type, kind, chain_header(fragchain), size)) return nullptr;
  return kCycloneOps[I]->from_ser(type, kind, fragchain, size);
}

template <std::size_t I>
ddsi_serdata* checked_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                                   const ddsrt_iovec_t* iov, std::size_t size) {
  // The header may be split over the first vectors.
  std::array<unsigned char, kHeaderBytes> header{};
  std::size_t have = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && have < kHeaderBytes; ++i) {
    const std::size_t n = std::min<std::size_t>(kHeaderBytes - have, iov[i].iov_len);
    std::memcpy(header.data() + have, iov[i].iov_base, n);
    have += n;
  }
  if (!admit(type, kind, have == kHeaderBytes ? header.data() : nullptr, size)) return nullptr;
  return kCycloneOps[I]->from_ser_iov(type, kind, niov, iov, size);
}

template <std::size_t I>
ddsi_serdata_ops checked_ops() {
  ddsi_serdata_ops ops = *kCycloneOps[I];
  ops.from_ser = checked_from_ser<I>;
  ops.from_ser_iov = checked_from_ser_iov<I>;
  return ops;
}

const std::array<ddsi_serdata_ops, kOpsCount> kCheckedOps = {checked_ops<0>(), checked_ops<1>(), checked_ops<2>(),
                                                             checked_ops<3>()};

/// osprey's ops for Cyclone's `ops` (nullptr: not one of Cyclone's default four).
const ddsi_serdata_ops* checked_for(const ddsi_serdata_ops* ops) {
  for (std::size_t i = 0; i < kOpsCount; ++i)
    if (kCycloneOps[i] == ops) return &kCheckedOps[i];
  return nullptr;
}

void free_sertype(ddsi_sertype* tp) {
  // Only the base sertype owns these (Cyclone frees a derived copy itself: ddsi_sertype_unref).
  auto* st = reinterpret_cast<GuardedSertype*>(tp);
  ddsrt_free(st->d.type.keys.keys);
  ddsrt_free(st->d.type.ops.ops);
  ddsrt_free(st->d.type.typeinfo_ser.data);
  ddsrt_free(st->d.type.typemap_ser.data);
  ddsi_sertype_fini(&st->d.c);
  ddsrt_free(st);
}

// A reader's or writer's copy for a data representation (what Cyclone's default derive does),
// keeping the checked ops. The copy has no reference of its own yet and holds one on its base.
ddsi_sertype* derive_sertype(const ddsi_sertype* base, dds_data_representation_id_t representation,
                             dds_type_consistency_enforcement_qospolicy_t) {
  const bool xcdr1 = representation == DDS_DATA_REPRESENTATION_XCDR1;
  const ddsi_serdata_ops* required = &kCheckedOps[(xcdr1 ? 0 : 2) + (base->typekind_no_key ? 1 : 0)];
  if (base->serdata_ops == required) return const_cast<ddsi_sertype*>(base);
  auto* copy = static_cast<GuardedSertype*>(ddsrt_memdup(base, sizeof(GuardedSertype)));
  ddsrt_atomic_st32(&copy->d.c.flags_refc, ddsrt_atomic_ld32(&base->flags_refc) & ~DDSI_SERTYPE_REFC_MASK);
  copy->d.c.base_sertype = ddsi_sertype_ref(base);
  copy->d.c.serdata_ops = required;
  copy->d.write_encoding_version = static_cast<std::uint16_t>(xcdr1 ? kXcdr1 : kXcdr2);
  return &copy->d.c;
}

ddsi_sertype_ops make_sertype_ops() {
  ddsi_sertype_ops ops = ddsi_sertype_ops_default;
  ops.free = free_sertype;
  ops.derive_sertype = derive_sertype;
  return ops;
}

const ddsi_sertype_ops kSertypeOps = make_sertype_ops();

template <class T>
T* ddsrt_copy(const T* p, std::size_t count) {
  return count == 0 || p == nullptr ? nullptr : static_cast<T*>(ddsrt_memdup(p, count * sizeof(T)));
}

std::uint32_t sertype_flags(const ddsi_sertype& c) {
  return (c.typekind_no_key ? DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY : 0u) |
         (c.request_keyhash ? DDSI_SERTYPE_FLAG_REQUEST_KEYHASH : 0u) |
         (c.fixed_size ? DDSI_SERTYPE_FLAG_FIXED_SIZE : 0u);
}

/// A sertype equal to the one Cyclone's dds_create_topic builds for `desc` with `serdata_ops`
/// (equal by ddsi_sertype_equal and ddsi_sertype_hash: type name, serdata ops, key kind,
/// encoding format, size, alignment, flags, keys, serializer ops), all of it allocated the way
/// Cyclone's default sertype free expects, for dds_create_topic_sertype to intern.
ddsi_sertype_default* cyclone_template(const dds_topic_descriptor_t& desc, const ddsi_serdata_ops* serdata_ops) {
  auto* st = static_cast<ddsi_sertype_default*>(ddsrt_malloc(sizeof(ddsi_sertype_default)));
  std::memset(static_cast<void*>(st), 0, sizeof *st);
  const std::uint32_t flags = (desc.m_nkeys == 0 ? DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY : 0u) |
                              ((desc.m_flagset & DDS_TOPIC_FIXED_SIZE) ? DDSI_SERTYPE_FLAG_FIXED_SIZE : 0u);
  ddsi_sertype_init_flags(&st->c, desc.m_typename, &ddsi_sertype_ops_default, serdata_ops, flags);
  ddsi_sertype_extensibility ext = DDSI_SERTYPE_EXT_FINAL;
  if (!dds_stream_extensibility(desc.m_ops, &ext)) ext = DDSI_SERTYPE_EXT_FINAL;
  st->encoding_format = ddsi_sertype_extensibility_enc_format(ext);
  st->write_encoding_version = static_cast<std::uint16_t>(
      serdata_ops == &ddsi_serdata_ops_cdr || serdata_ops == &ddsi_serdata_ops_cdr_nokey ? kXcdr1 : kXcdr2);
  st->type.size = desc.m_size;
  st->type.align = desc.m_align;
  st->type.flagset = desc.m_flagset;
  st->type.keys.nkeys = desc.m_nkeys;
  st->type.keys.keys = static_cast<ddsi_sertype_default_desc_key_t*>(
      ddsrt_malloc(std::max<std::size_t>(1, desc.m_nkeys) * sizeof(ddsi_sertype_default_desc_key_t)));
  for (std::uint32_t i = 0; i < desc.m_nkeys; ++i)
    st->type.keys.keys[i] = ddsi_sertype_default_desc_key_t{desc.m_keys[i].m_offset, desc.m_keys[i].m_idx};
  st->type.ops.nops = dds_stream_countops(desc.m_ops, desc.m_nkeys, desc.m_keys);
  st->type.ops.ops = ddsrt_copy(desc.m_ops, st->type.ops.nops);
  if (desc.m_flagset & DDS_TOPIC_XTYPES_METADATA) {
    st->type.typeinfo_ser = {desc.type_information.sz,
                             ddsrt_copy(desc.type_information.data, desc.type_information.sz)};
    st->type.typemap_ser = {desc.type_mapping.sz, ddsrt_copy(desc.type_mapping.data, desc.type_mapping.sz)};
  }
  return st;
}

/// The XCDR1 size of a sample of the fixed-size `type` whose bytes are all zero: that of every
/// sample of it.
std::uint32_t smallest_xcdr1_payload(const ddsi_sertype_default& type) {
  std::vector<std::max_align_t> zero(type.type.size / sizeof(std::max_align_t) + 1);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, kXcdr1);
  const bool ok = dds_stream_write_sample(&os, zero.data(), &type);
  const std::uint32_t n = ok ? os.m_index : 0;
  dds_ostream_fini(&os);
  return n;
}

Guard* guard_for(const ddsi_sertype_default& type) {
  std::lock_guard lock(guards_mutex);
  Guard*& g = guards()[type.c.type_name];
  if (g == nullptr) {
    g = new Guard;
    g->type_name = type.c.type_name;
    // A fixed-size type is as long as its zero sample (and its padding). A type with sequences or
    // strings is left to Cyclone's XCDR1 checks, which are right (a zero sample of it, with null
    // buffers, is not one Cyclone's serializer takes).
    if (type.c.fixed_size) {
      g->min_payload = smallest_xcdr1_payload(type);
      if (g->min_payload > 0) g->max_payload = g->min_payload + kMaxPadding;
    }
  }
  return g;
}

/// osprey's sertype, a copy of Cyclone's `cyclone` (its own type description, the domain's
/// serdata pool) with the checked serdata ops and osprey's sertype ops.
GuardedSertype* guarded_copy(const ddsi_sertype_default& cyclone, const ddsi_serdata_ops* checked) {
  auto* st = static_cast<GuardedSertype*>(ddsrt_malloc(sizeof(GuardedSertype)));
  std::memcpy(static_cast<void*>(st), &cyclone, sizeof cyclone);  // then every owned or counted field anew
  ddsi_sertype_init_flags(&st->d.c, cyclone.c.type_name, &kSertypeOps, checked, sertype_flags(cyclone.c));
  st->d.c.allowed_data_representation = cyclone.c.allowed_data_representation;
#ifdef DDS_HAS_SHM
  st->d.c.iox_size = cyclone.c.iox_size;
#endif
  const ddsi_sertype_default_desc& t = cyclone.type;
  st->d.type.keys.keys = ddsrt_copy(t.keys.keys, t.keys.nkeys);
  st->d.type.ops.ops = ddsrt_copy(t.ops.ops, t.ops.nops);
  st->d.type.typeinfo_ser.data = ddsrt_copy(t.typeinfo_ser.data, t.typeinfo_ser.sz);
  st->d.type.typemap_ser.data = ddsrt_copy(t.typemap_ser.data, t.typemap_ser.sz);
  st->guard = guard_for(cyclone);
  return st;
}

/// Deletes a topic entity that only served to build osprey's sertype.
struct TopicGuard {
  dds_entity_t entity = 0;
  ~TopicGuard() {
    if (entity > 0) dds_delete(entity);
  }
};

}  // namespace

GuardedTopic create_guarded_topic(dds_entity_t participant, const dds_topic_descriptor_t& type, const std::string& name,
                                  const dds_qos_t* qos) {
  const std::string what = "topic '" + name + "' (" + type.m_typename + ")";
  if (dds_stream_minimum_xcdr_version(type.m_ops) != kXcdr1)
    throw DdsError(what + ": the type needs XCDR2 (appendable, mutable or optional members); osprey reads XCDR1 only",
                   DDS_RETCODE_UNSUPPORTED);
  // 1. Cyclone's own sertype for the descriptor, registered in the domain.
  TopicGuard plain{
      check(dds_create_topic(participant, &type, name.c_str(), qos, nullptr), "dds_create_topic(" + what + ")")};
  // 2. Its address: dds_create_topic_sertype interns an equal sertype and returns the registered one.
  const ddsi_sertype_default* cyclone = nullptr;
  TopicGuard lookup;
  for (const ddsi_serdata_ops* ops : kCycloneOps) {
    ddsi_sertype_default* probe = cyclone_template(type, ops);
    ddsi_sertype* st = &probe->c;
    lookup.entity = check(dds_create_topic_sertype(participant, name.c_str(), &st, qos, nullptr, nullptr),
                          "dds_create_topic_sertype(" + what + ")");
    if (st != &probe->c) {
      cyclone = reinterpret_cast<const ddsi_sertype_default*>(st);
      break;
    }
    dds_delete(lookup.entity);  // the probe itself was registered (and goes with its topic)
    lookup.entity = 0;
  }
  if (cyclone == nullptr)
    throw DdsError(what +
                       ": Cyclone's sertype for the type is not the one osprey expects (a libddsc other than "
                       "0.10.2?); osprey cannot check received samples (docs/dds.md)",
                   DDS_RETCODE_ERROR);
  const ddsi_serdata_ops* checked = checked_for(cyclone->c.serdata_ops);
  if (checked == nullptr || cyclone->c.ops != &ddsi_sertype_ops_default)
    throw DdsError(what + ": Cyclone's sertype for the type has ops osprey does not know", DDS_RETCODE_ERROR);
  // 3. osprey's copy of it (interned too: one per type and domain).
  ddsi_sertype* st = &guarded_copy(*cyclone, checked)->d.c;
  const dds_entity_t topic = check(dds_create_topic_sertype(participant, name.c_str(), &st, qos, nullptr, nullptr),
                                   "dds_create_topic_sertype(" + what + ")");
  return GuardedTopic{topic, st};
}

}  // namespace detail

RefusedSamples refused_samples(const std::string& dds_type_name) {
  std::lock_guard lock(detail::guards_mutex);
  const auto it = detail::guards().find(dds_type_name);
  if (it == detail::guards().end()) return {};
  detail::Guard& g = *it->second;
  std::lock_guard reason_lock(g.mutex);
  return RefusedSamples{g.refused.load(), g.last_reason};
}

std::uint64_t refused_samples_total() {
  std::lock_guard lock(detail::guards_mutex);
  std::uint64_t n = 0;
  for (const auto& [name, g] : detail::guards()) n += g->refused.load();
  return n;
}

}  // namespace osprey::dds
