// QoS: YAML -> QosSpec -> dds_qos_t, and back for introspection.
#include <algorithm>
#include <cmath>

#include "osprey/core/text.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/dds/entities.hpp"
#include "osprey/dds/error.hpp"
#include "osprey/dds/qos_spec.hpp"
#include "osprey/message.hpp"

namespace osprey::dds {
namespace {

const std::vector<std::string> kQosKeys = {"reliability", "history", "deadline", "lifespan", "durability"};
const std::vector<std::string> kReliability = {"reliable", "best_effort"};
const std::vector<std::string> kDurability = {"volatile", "transient_local"};
// Longest finite duration accepted (about 30 years): beyond it Cyclone's int64 nanoseconds overflow.
constexpr double kMaxDurationS = 1e9;
// A writer never waits (docs/dds.md, "Writers never block"): when a reliable writer's
// unacknowledged data passes the high watermark (network_config.cpp), dds_write fails at once
// with a timeout instead of stalling the loop that writes; the bridge counts the failure. Readers
// ignore it.
constexpr dds_duration_t kMaxBlockingTime = 0;

std::string choice(const Value& v, const std::vector<std::string>& allowed, const std::string& what) {
  if (!v.is_string() || std::find(allowed.begin(), allowed.end(), v.as_string()) == allowed.end()) {
    const std::string given = to_display_string(v);
    throw InputError(v.where(), "qos '" + what + "' = " + given + " is not allowed" +
                                    (v.is_string() ? text::did_you_mean(v.as_string(), allowed) : std::string()) +
                                    "; expected one of " + text::quoted_list(allowed));
  }
  return v.as_string();
}

double duration(const Value& v, const std::string& what) {
  if (!v.is_number() || !(v.as_double() > 0) || !(v.as_double() <= kMaxDurationS))
    throw InputError(v.where(),
                     "qos '" + what + "' must be a positive number of seconds (<= 1e9), got " + to_display_string(v));
  return v.as_double();
}

dds_duration_t to_dds(double seconds) { return static_cast<dds_duration_t>(std::llround(seconds * 1e9)); }

std::string seconds_text(const std::optional<double>& s) {
  if (!s) return "inf";
  std::string out;
  append_number(out, *s);
  return out + " s";
}

}  // namespace

QosSpec parse_qos(const Value& v, const QosSpec& defaults) {
  QosSpec q = defaults;
  if (v.is_null()) return q;
  if (!v.is_map())
    throw InputError(v.where(), "'qos' must be a map {reliability, history, deadline, lifespan, durability}, got " +
                                    to_display_string(v));
  check_keys(v, kQosKeys, "'qos'");
  if (const Value* r = v.find("reliability"))
    q.reliability = choice(*r, kReliability, "reliability") == "reliable" ? QosSpec::Reliability::kReliable
                                                                          : QosSpec::Reliability::kBestEffort;
  if (const Value* h = v.find("history")) {
    if (h->is_string() && h->as_string() == "all") {
      q.history_depth = 0;
    } else if (h->is_int() && h->as_int() >= 1 && h->as_int() <= 100000) {
      q.history_depth = static_cast<std::int32_t>(h->as_int());
    } else {
      throw InputError(h->where(),
                       "qos 'history' must be a depth in [1, 100000] or 'all', got " + to_display_string(*h));
    }
  }
  if (const Value* d = v.find("deadline")) q.deadline_s = duration(*d, "deadline");
  if (const Value* l = v.find("lifespan")) q.lifespan_s = duration(*l, "lifespan");
  if (const Value* d = v.find("durability"))
    q.durability = choice(*d, kDurability, "durability") == "volatile" ? QosSpec::Durability::kVolatile
                                                                       : QosSpec::Durability::kTransientLocal;
  return q;
}

std::string to_string(const QosSpec& q) {
  std::string s = q.reliability == QosSpec::Reliability::kReliable ? "reliable" : "best_effort";
  s += q.history_depth == 0 ? ", keep_all" : ", keep_last " + std::to_string(q.history_depth);
  s += q.durability == QosSpec::Durability::kVolatile ? ", volatile" : ", transient_local";
  s += ", deadline " + seconds_text(q.deadline_s) + ", lifespan " + seconds_text(q.lifespan_s);
  return s;
}

Qos::Qos() : qos_(dds_create_qos()) {}

Qos::Qos(const QosSpec& s) : Qos() {
  dds_qset_reliability(
      qos_, s.reliability == QosSpec::Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
      kMaxBlockingTime);
  if (s.history_depth == 0) {
    dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, s.history_depth);
  }
  dds_qset_durability(
      qos_, s.durability == QosSpec::Durability::kVolatile ? DDS_DURABILITY_VOLATILE : DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_deadline(qos_, s.deadline_s ? to_dds(*s.deadline_s) : DDS_INFINITY);
  dds_qset_lifespan(qos_, s.lifespan_s ? to_dds(*s.lifespan_s) : DDS_INFINITY);
}

Qos::Qos(const Qos& other) : qos_(dds_create_qos()) { check(dds_copy_qos(qos_, other.qos_), "dds_copy_qos"); }
Qos& Qos::operator=(const Qos& other) {
  if (this != &other) check(dds_copy_qos(qos_, other.qos_), "dds_copy_qos");
  return *this;
}
Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}
Qos::~Qos() {
  if (qos_) dds_delete_qos(qos_);
}

QosSpec to_qos_spec(const dds_qos_t* qos) {
  QosSpec q;
  if (!qos) return q;
  dds_reliability_kind_t reliability;
  dds_duration_t blocking;
  if (dds_qget_reliability(qos, &reliability, &blocking))
    q.reliability =
        reliability == DDS_RELIABILITY_RELIABLE ? QosSpec::Reliability::kReliable : QosSpec::Reliability::kBestEffort;
  dds_history_kind_t history;
  std::int32_t depth = 1;
  if (dds_qget_history(qos, &history, &depth)) q.history_depth = history == DDS_HISTORY_KEEP_ALL ? 0 : depth;
  dds_durability_kind_t durability;
  if (dds_qget_durability(qos, &durability))
    q.durability =
        durability == DDS_DURABILITY_VOLATILE ? QosSpec::Durability::kVolatile : QosSpec::Durability::kTransientLocal;
  dds_duration_t d;
  if (dds_qget_deadline(qos, &d) && d != DDS_INFINITY) q.deadline_s = static_cast<double>(d) * 1e-9;
  if (dds_qget_lifespan(qos, &d) && d != DDS_INFINITY) q.lifespan_s = static_cast<double>(d) * 1e-9;
  return q;
}

std::string qos_policy_name(dds_qos_policy_id_t id) {
  switch (id) {
    case DDS_DURABILITY_QOS_POLICY_ID: return "durability";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "presentation";
    case DDS_DEADLINE_QOS_POLICY_ID: return "deadline";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "latency_budget";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case DDS_RELIABILITY_QOS_POLICY_ID: return "reliability";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "destination_order";
    case DDS_HISTORY_QOS_POLICY_ID: return "history";
    case DDS_LIFESPAN_QOS_POLICY_ID: return "lifespan";
    case DDS_PARTITION_QOS_POLICY_ID: return "partition";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "data_representation";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID: return "type_consistency";
    default: return "policy #" + std::to_string(static_cast<int>(id));
  }
}

}  // namespace osprey::dds
