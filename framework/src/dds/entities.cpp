#include "osprey/dds/entities.hpp"

#include <condition_variable>
#include <cstdio>
#include <map>
#include <mutex>
#include <thread>

#include "guarded_sertype.hpp"
#include "osprey/dds/error.hpp"

namespace osprey::dds {

namespace detail {

/// What a listener callback needs; owned by the entity's Handle, destroyed after the entity.
struct ListenerState {
  IncompatibleQosHandler handler;
  std::string topic;
  DataAvailableHandler on_data;
};

/// One Cyclone entity. Deleted when the last owner goes; a child holds its parent.
struct Handle {
  dds_entity_t entity = 0;
  std::shared_ptr<Handle> parent;
  std::unique_ptr<ListenerState> listener;  // after dds_delete: Cyclone waits for running callbacks
  std::string config_xml;                   // domains only
  Handle() = default;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (entity > 0) dds_delete(entity);
  }
};

}  // namespace detail

namespace {

using detail::Handle;

// Cyclone runs one domain instance per id per process. osprey creates each one explicitly with
// its config and deletes it with its last participant; a domain being deleted blocks a new
// creation of the same id until it is gone.
std::mutex domains_mutex;
std::condition_variable domains_changed;
std::map<std::uint32_t, std::weak_ptr<Handle>> domains;

std::shared_ptr<Handle> acquire_domain(std::uint32_t id, const NetworkConfig& config) {
  const std::string xml = to_cyclone_xml(config);
  std::unique_lock lock(domains_mutex);
  while (true) {
    auto it = domains.find(id);
    if (it == domains.end()) break;
    if (auto d = it->second.lock()) {
      if (d->config_xml != xml)
        throw DdsError("DDS domain " + std::to_string(id) + " already runs in this process with another network config",
                       0);
      return d;
    }
    domains_changed.wait(lock);  // its last owner is deleting it
  }
  const dds_entity_t e = dds_create_domain(id, xml.c_str());
  if (e == DDS_RETCODE_PRECONDITION_NOT_MET)
    throw DdsError("DDS domain " + std::to_string(id) +
                       " was created in this process outside osprey (unknown network config); refusing to join it",
                   e);
  check(e, "dds_create_domain(" + std::to_string(id) + ", " + config.source + ")");
  std::shared_ptr<Handle> d(new Handle, [id](Handle* h) {
    std::lock_guard guard(domains_mutex);
    delete h;
    auto it = domains.find(id);
    if (it != domains.end() && it->second.expired()) domains.erase(it);
    domains_changed.notify_all();
  });
  d->entity = e;
  d->config_xml = xml;
  domains[id] = d;
  return d;
}

std::shared_ptr<Handle> make_child(dds_entity_t e, std::shared_ptr<Handle> parent) {
  auto h = std::make_shared<Handle>();
  h->entity = e;
  h->parent = std::move(parent);
  return h;
}

// An exception must not unwind through Cyclone's C stack: report it and go on.
void report_callback_error(const detail::ListenerState& state, const char* what) {
  std::fprintf(stderr, "osprey dds: listener of topic '%s' failed: %s\n", state.topic.c_str(), what);
}

void on_offered_incompatible(dds_entity_t, const dds_offered_incompatible_qos_status_t status, void* arg) noexcept try {
  const auto* state = static_cast<const detail::ListenerState*>(arg);
  state->handler("QoS mismatch on topic '" + state->topic + "': a reader requests what this writer does not offer (" +
                 qos_policy_name(static_cast<dds_qos_policy_id_t>(status.last_policy_id)) + "; " +
                 std::to_string(status.total_count) + " incompatible reader(s) so far)");
} catch (const std::exception& e) {
  report_callback_error(*static_cast<const detail::ListenerState*>(arg), e.what());
}

void on_data_available(dds_entity_t, void* arg) {
  const auto& state = *static_cast<const detail::ListenerState*>(arg);
  try {
    state.on_data();
  } catch (const std::exception& e) {
    report_callback_error(state, e.what());
  } catch (...) {
    report_callback_error(state, "unknown exception");
  }
}

void on_requested_incompatible(dds_entity_t, const dds_requested_incompatible_qos_status_t status, void* arg) noexcept
    try {
  const auto* state = static_cast<const detail::ListenerState*>(arg);
  state->handler("QoS mismatch on topic '" + state->topic + "': a writer does not offer what this reader requests (" +
                 qos_policy_name(static_cast<dds_qos_policy_id_t>(status.last_policy_id)) + "; " +
                 std::to_string(status.total_count) + " incompatible writer(s) so far)");
} catch (const std::exception& e) {
  report_callback_error(*static_cast<const detail::ListenerState*>(arg), e.what());
}

/// Owns a dds_listener_t for the duration of an entity's creation (Cyclone copies it).
struct ListenerGuard {
  dds_listener_t* listener = nullptr;
  ~ListenerGuard() {
    if (listener) dds_delete_listener(listener);
  }
};

/// `qos` restricted to XCDR1, the data representation osprey writes and reads (guarded_sertype.hpp):
/// a reader does not match a writer that offers XCDR2 only, and a writer writes XCDR1.
Qos xcdr1_only(const Qos& qos) {
  Qos q = qos;
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q.get(), 1, &xcdr1);
  return q;
}

template <class Poll>
bool poll_until(std::chrono::nanoseconds timeout, Poll&& done) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace

Participant::Participant(std::uint32_t domain_id, const NetworkConfig& config) : domain_id_(domain_id) {
  auto domain = acquire_domain(domain_id, config);
  const dds_entity_t created = dds_create_participant(domain_id, nullptr, nullptr);
  if (created < 0 && config.security)
    throw DdsError("DDS Security refused to create the participant of identity '" + config.security->name +
                       "' on domain " + std::to_string(domain_id) + " (Cyclone says why above; `osprey check GRAPH` " +
                       "names the file at fault: docs/security.md)",
                   created);
  const dds_entity_t p = check(created, "dds_create_participant(" + std::to_string(domain_id) + ")");
  handle_ = make_child(p, std::move(domain));
}

dds_entity_t Participant::handle() const { return handle_->entity; }
const std::string& Participant::config_xml() const { return handle_->parent->config_xml; }

Topic::Topic(const Participant& participant, const dds_topic_descriptor_t& type, const std::string& name,
             const Qos& qos)
    : name_(name) {
  const detail::GuardedTopic t = detail::create_guarded_topic(participant.handle(), type, name, qos.get());
  handle_ = make_child(t.topic, participant.handle_);
  sertype_ = t.sertype;
}

dds_entity_t Topic::handle() const { return handle_->entity; }

Writer::Writer(const Participant& participant, const Topic& topic, const Qos& qos,
               IncompatibleQosHandler on_incompatible) {
  std::unique_ptr<detail::ListenerState> state;
  ListenerGuard guard;
  if (on_incompatible) {
    state =
        std::make_unique<detail::ListenerState>(detail::ListenerState{std::move(on_incompatible), topic.name(), {}});
    guard.listener = dds_create_listener(state.get());
    dds_lset_offered_incompatible_qos(guard.listener, on_offered_incompatible);
  }
  const dds_entity_t w =
      check(dds_create_writer(participant.handle(), topic.handle(), xcdr1_only(qos).get(), guard.listener),
            "dds_create_writer('" + topic.name() + "')");
  handle_ = make_child(w, topic.handle_);
  handle_->listener = std::move(state);
}

dds_entity_t Writer::handle() const { return handle_->entity; }

void Writer::write(const void* sample) const { check(dds_write(handle_->entity, sample), "dds_write"); }

std::uint32_t Writer::matched_readers() const {
  dds_publication_matched_status_t s;
  check(dds_get_publication_matched_status(handle_->entity, &s), "dds_get_publication_matched_status");
  return s.current_count;
}

std::uint32_t Writer::incompatible_qos_count() const {
  dds_offered_incompatible_qos_status_t s;
  check(dds_get_offered_incompatible_qos_status(handle_->entity, &s), "dds_get_offered_incompatible_qos_status");
  return s.total_count;
}

bool Writer::wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
  return poll_until(timeout, [&] { return matched_readers() >= count; });
}

Reader::Reader(const Participant& participant, const Topic& topic, const Qos& qos,
               IncompatibleQosHandler on_incompatible, DataAvailableHandler on_data) {
  std::unique_ptr<detail::ListenerState> state;
  ListenerGuard guard;
  if (on_incompatible || on_data) {
    const bool incompatible = static_cast<bool>(on_incompatible), data = static_cast<bool>(on_data);
    state = std::make_unique<detail::ListenerState>(
        detail::ListenerState{std::move(on_incompatible), topic.name(), std::move(on_data)});
    guard.listener = dds_create_listener(state.get());
    if (incompatible) dds_lset_requested_incompatible_qos(guard.listener, on_requested_incompatible);
    if (data) dds_lset_data_available(guard.listener, on_data_available);
  }
  const dds_entity_t r =
      check(dds_create_reader(participant.handle(), topic.handle(), xcdr1_only(qos).get(), guard.listener),
            "dds_create_reader('" + topic.name() + "')");
  handle_ = make_child(r, topic.handle_);
  handle_->listener = std::move(state);
}

dds_entity_t Reader::handle() const { return handle_->entity; }

std::uint32_t Reader::matched_writers() const {
  dds_subscription_matched_status_t s;
  check(dds_get_subscription_matched_status(handle_->entity, &s), "dds_get_subscription_matched_status");
  return s.current_count;
}

std::uint32_t Reader::incompatible_qos_count() const {
  dds_requested_incompatible_qos_status_t s;
  check(dds_get_requested_incompatible_qos_status(handle_->entity, &s), "dds_get_requested_incompatible_qos_status");
  return s.total_count;
}

bool Reader::wait_for_writers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
  return poll_until(timeout, [&] { return matched_writers() >= count; });
}

WaitSet::WaitSet(const Participant& participant) {
  const dds_entity_t ws = check(dds_create_waitset(participant.handle()), "dds_create_waitset");
  handle_ = make_child(ws, participant.handle_);
}

void WaitSet::attach(const Reader& reader) {
  const dds_entity_t c = check(dds_create_readcondition(reader.handle(), DDS_ANY_STATE), "dds_create_readcondition");
  auto condition = make_child(c, reader.handle_);
  check(dds_waitset_attach(handle_->entity, c, static_cast<dds_attach_t>(c)), "dds_waitset_attach");
  conditions_.push_back(std::move(condition));
}

int WaitSet::wait(std::chrono::nanoseconds timeout) const {
  return check(dds_waitset_wait(handle_->entity, nullptr, 0, static_cast<dds_duration_t>(timeout.count())),
               "dds_waitset_wait");
}

void WaitSet::trigger() const { check(dds_waitset_set_trigger(handle_->entity, true), "dds_waitset_set_trigger"); }

}  // namespace osprey::dds
