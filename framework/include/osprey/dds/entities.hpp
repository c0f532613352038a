// RAII ownership of Cyclone DDS entities (C API): participant, topic, writer, reader, waitset,
// and the QoS object. Every entity deletes itself when its owner goes away, children before their
// parents (a child keeps its parent alive). Every failing call throws DdsError (error.hpp).
//
// Every Topic has osprey's sertype (guarded_sertype.hpp in src/dds/, docs/dds.md): a received
// sample that is not XCDR1 or whose length does not fit the type is refused before Cyclone
// deserializes it, and counted (refused_samples). Readers and writers use XCDR1 only.
//
// A Participant always joins a domain that osprey created with an explicit network config
// (network_config.hpp, default loopback only); it never lets Cyclone create a domain implicitly
// from its defaults or CYCLONEDDS_URI.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "osprey/dds/network_config.hpp"
#include "osprey/dds/qos_spec.hpp"

namespace osprey::dds {

namespace detail {
struct Handle;
}

/// Owns a dds_qos_t.
class Qos {
 public:
  Qos();  ///< sets no policy (Cyclone's defaults for the entity kind)
  explicit Qos(const QosSpec& spec);
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;
  ~Qos();
  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

/// Reads the policies osprey sets back from a dds_qos_t (e.g. a discovered endpoint's).
QosSpec to_qos_spec(const dds_qos_t* qos);
/// "reliability", "deadline", ... for a policy id in an incompatible-QoS status.
std::string qos_policy_name(dds_qos_policy_id_t id);

/// Called from Cyclone's listener thread when a writer and a reader of the same topic were not
/// matched because of their QoS (requested/offered incompatible QoS status). The message names
/// the topic, the entity's side and the policy.
using IncompatibleQosHandler = std::function<void(const std::string& message)>;

/// Called from Cyclone's receive thread when a reader has new data (no thread handoff: the
/// lowest latency). It may take from the reader and write to other writers; it must not block.
using DataAvailableHandler = std::function<void()>;

class Participant {
 public:
  /// Joins domain `domain_id` (0..230). The first participant of a domain in this process
  /// creates the domain with `config`; later ones must pass the same config (DdsError otherwise).
  explicit Participant(std::uint32_t domain_id, const NetworkConfig& config = loopback_config());
  dds_entity_t handle() const;
  std::uint32_t domain_id() const { return domain_id_; }
  /// The Cyclone XML the domain runs with.
  const std::string& config_xml() const;

 private:
  friend class Topic;
  friend class Writer;
  friend class Reader;
  friend class WaitSet;
  std::shared_ptr<detail::Handle> handle_;
  std::uint32_t domain_id_;
};

class Topic {
 public:
  Topic(const Participant& participant, const dds_topic_descriptor_t& type, const std::string& name,
        const Qos& qos = Qos());
  dds_entity_t handle() const;
  const std::string& name() const { return name_; }
  /// osprey's sertype of the topic: its serdata ops are the checked receive path (tests, fuzzing).
  const ddsi_sertype* sertype() const { return sertype_; }

 private:
  friend class Writer;
  friend class Reader;
  std::shared_ptr<detail::Handle> handle_;
  std::string name_;
  const ddsi_sertype* sertype_ = nullptr;
};

/// Received samples of one DDS type that osprey's sertype refused before Cyclone read them.
struct RefusedSamples {
  std::uint64_t count = 0;
  std::string last_reason;  ///< why the last one was refused (empty if none was)
};
/// Refusals of DDS type `dds_type_name` (e.g. "osprey::msg::Imu") in this process, over every
/// domain, topic and reader of the type (Cyclone deserializes a sample once per type, before any
/// reader sees it).
RefusedSamples refused_samples(const std::string& dds_type_name);
/// Refusals of every type in this process.
std::uint64_t refused_samples_total();

class Writer {
 public:
  Writer(const Participant& participant, const Topic& topic, const Qos& qos,
         IncompatibleQosHandler on_incompatible_qos = {});
  dds_entity_t handle() const;
  /// Writes a sample of the topic's C type.
  void write(const void* sample) const;
  std::uint32_t matched_readers() const;
  /// Readers seen so far that were not matched because of their QoS.
  std::uint32_t incompatible_qos_count() const;
  /// Polls until at least `count` readers are matched; false on timeout.
  bool wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) const;

 private:
  std::shared_ptr<detail::Handle> handle_;
};

class Reader {
 public:
  Reader(const Participant& participant, const Topic& topic, const Qos& qos,
         IncompatibleQosHandler on_incompatible_qos = {}, DataAvailableHandler on_data = {});
  dds_entity_t handle() const;
  std::uint32_t matched_writers() const;
  /// Writers seen so far that were not matched because of their QoS.
  std::uint32_t incompatible_qos_count() const;
  bool wait_for_writers(std::uint32_t count, std::chrono::nanoseconds timeout) const;

 private:
  friend class WaitSet;
  std::shared_ptr<detail::Handle> handle_;
};

/// A waitset with one read condition per attached reader (any unread data wakes it).
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant);
  /// Wakes `wait` when `reader` has data; the condition lives as long as the waitset.
  void attach(const Reader& reader);
  /// Blocks until an attached reader has data, trigger() is called, or the timeout passes.
  /// Returns the number of triggered conditions (0: timeout).
  int wait(std::chrono::nanoseconds timeout) const;
  /// Wakes a waiting thread (e.g. at shutdown); stays set, so later waits return at once.
  void trigger() const;

 private:
  std::shared_ptr<detail::Handle> handle_;
  std::vector<std::shared_ptr<detail::Handle>> conditions_;
};

}  // namespace osprey::dds
