// osprey's sertype for every topic it creates (docs/dds.md, "Received samples are checked before
// Cyclone reads them"): Cyclone DDS's own C type support (the sertype that dds_create_topic makes
// from an idlc descriptor, and its serdata ops), with the two receive entry points (from_ser,
// from_ser_iov) checking a serialized sample before Cyclone normalizes it. A sample is refused
// (dropped, counted per type: osprey/dds/entities.hpp, refused_samples) unless it is XCDR1 and its
// length fits the type. Cyclone DDS 0.10.2 (Debian 12's libddsc) checks XCDR2 8-byte values
// against 4 bytes and reads, for a big-endian sample writes, past a short buffer (fuzz/README.md,
// "Fixed findings"); osprey writes XCDR1 only, so it reads XCDR1 only.
//
// How it is built with what libddsc exports (it does not export ddsi_sertype_default_init): the
// topic is first created the ordinary way, so that Cyclone builds and registers its sertype for
// the descriptor; osprey then builds a sertype equal to it from the descriptor and hands it to
// dds_create_topic_sertype, which interns it and returns Cyclone's own (the documented in/out
// parameter). That one is copied into osprey's sertype (a deep copy of its type description, the
// domain's serdata pool borrowed), whose serdata ops are a copy of Cyclone's with the two entry
// points replaced and whose sertype ops are Cyclone's with its own free and derive (Cyclone
// derives a copy per data representation for each reader and writer; osprey's copies keep the
// checked ops). The struct layouts are those of the installed headers (ddsi_sertype.h,
// ddsi_serdata.h, ddsi_serdata_default.h, q_radmin.h), the ABI of the installed library.
#pragma once

#include <dds/dds.h>

#include <string>

struct ddsi_sertype;

namespace osprey::dds::detail {

struct GuardedTopic {
  dds_entity_t topic;
  const ddsi_sertype* sertype;  ///< osprey's sertype of the topic (valid while the topic lives)
};

/// Topic `name` of `type` on `participant` with osprey's sertype. Throws DdsError when Cyclone
/// refuses the topic, when the type needs XCDR2 (osprey reads XCDR1 only), or when Cyclone's own
/// sertype for the type is not the one osprey's copy of it expects (a libddsc of another version).
GuardedTopic create_guarded_topic(dds_entity_t participant, const dds_topic_descriptor_t& type, const std::string& name,
                                  const dds_qos_t* qos);

}  // namespace osprey::dds::detail
