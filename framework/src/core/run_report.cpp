// The run's JSON: run.json (run_result_to_json) and summary.json (run_summary_to_json).
#include <nlohmann/json.hpp>

#include "osprey/core/runtime.hpp"
#include "osprey/core/value_json.hpp"

namespace osprey {

nlohmann::ordered_json value_to_json(const Value& v) {
  switch (v.kind()) {
    case Value::Kind::Null: return nullptr;
    case Value::Kind::Bool: return v.as_bool();
    case Value::Kind::Int: return v.as_int();
    case Value::Kind::Double: return v.as_double();
    case Value::Kind::String: return v.as_string();
    case Value::Kind::List: {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const Value& e : v.as_list()) j.push_back(value_to_json(e));
      return j;
    }
    case Value::Kind::Map: {
      nlohmann::ordered_json j = nlohmann::ordered_json::object();
      for (const auto& [k, e] : v.as_map()) j[k] = value_to_json(e);
      return j;
    }
  }
  return nullptr;
}

namespace {

/// run.json "faults": what each injected fault did (docs/reliability.md, "Fault injection").
nlohmann::ordered_json faults_to_json(const std::vector<FaultRecord>& faults) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const FaultRecord& f : faults) {
    nlohmann::ordered_json e;
    e["node"] = f.spec.node;
    if (!f.spec.port.empty()) e["port"] = f.spec.port;
    e["kind"] = std::string(fault_kind_name(f.spec.kind));
    e["at_s"] = f.spec.at_s;
    e["duration_s"] = f.spec.duration_s ? nlohmann::ordered_json(*f.spec.duration_s) : nlohmann::ordered_json();
    if (f.spec.kind == FaultKind::WrongRate) e["rate_hz"] = f.spec.rate_hz;
    if (f.spec.kind == FaultKind::Delay) e["periods"] = f.spec.periods;
    e["where"] = f.spec.where.str();
    e["fired"] = f.fired_at_s.has_value();
    e["fired_at_s"] = f.fired_at_s ? nlohmann::ordered_json(*f.fired_at_s) : nlohmann::ordered_json();
    e["affected"] = f.affected;
    list.push_back(e);
  }
  return list;
}

}  // namespace

std::string run_result_to_json(const RunResult& r, const std::string& graph_name) {
  nlohmann::ordered_json j;
  j["graph"] = graph_name;
  j["success"] = r.success;
  j["stop_reason"] = r.stop_reason;
  if (!r.failed_node.empty()) j["failed_node"] = r.failed_node;
  j["logs_incomplete"] = r.logs.incomplete;
  j["clock"] = r.real_time ? "real_time" : "sim_time";
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
  for (const NodeStats& n : r.nodes) {
    nlohmann::ordered_json e;
    e["name"] = n.name;
    e["plugin"] = n.plugin;
    e["steps"] = n.steps;
    if (r.real_time) {
      e["overruns"] = n.overruns;
      e["worst_latency_s"] = n.worst_latency_s;
      e["mean_step_s"] = n.mean_step_s;
    }
    nodes.push_back(e);
  }
  j["nodes"] = nodes;
  j["reports"] = value_to_json(r.reports);
  nlohmann::ordered_json logs;
  logs["rows_written"] = r.logs.rows_written;
  logs["rows_write_failed"] = r.logs.rows_write_failed;
  logs["rows_buffer_full"] = r.logs.rows_buffer_full;
  logs["log_lines_dropped"] = r.logs.log_lines_dropped;
  logs["errors"] = r.logs.errors;
  j["logs"] = logs;
  if (!r.faults.empty()) j["faults"] = faults_to_json(r.faults);
  return j.dump(2) + "\n";
}

std::string run_summary_to_json(const RunResult& r, const GraphSpec& spec, std::string* text) {
  nlohmann::ordered_json j;
  j["graph"] = spec.name;
  j["success"] = r.success;
  j["stop_reason"] = r.stop_reason;
  j["logs_incomplete"] = r.logs.incomplete;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["real_time_factor"] = r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0;
  for (const auto& [key, entry] : spec.summary) {
    const PortRef& ref = entry.first;
    const Value* node = r.reports.is_map() ? r.reports.find(ref.node) : nullptr;
    const Value* value = node && node->is_map() ? node->find(ref.port) : nullptr;
    j[key] = value ? value_to_json(*value) : nlohmann::ordered_json();
  }
  // A deployed process's link to the others (docs/dds.md): "ground: up, 1 loss(es)".
  if (const Value* d = r.reports.is_map() ? r.reports.find("dds") : nullptr; d && d->is_map())
    if (const Value* link = d->find("link"); link && link->is_map()) {
      nlohmann::ordered_json l = nlohmann::ordered_json::object();
      for (const auto& [peer, e] : link->as_map()) l[peer] = value_to_json(e);
      j["link"] = l;
    }
  if (text) {
    for (const auto& [key, value] : j.items()) {
      if (key == "graph" || (key == "logs_incomplete" && !r.logs.incomplete)) continue;
      *text += "  " + key + ": " + (value.is_string() ? value.get<std::string>() : value.dump()) + "\n";
    }
  }
  return j.dump(2) + "\n";
}

}  // namespace osprey
