// Injected faults (docs/reliability.md, "Fault injection"): a graph's `faults:` section or
// `osprey run --fault`, applied by the host to any node, whatever its plugin: the node throws, is
// stalled, or one of its outputs stops, turns non-finite, slows down or lags behind.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/value.hpp"

namespace osprey {

enum class FaultKind {
  ThrowInConfigure,  ///< configure fails: the run does not start
  ThrowInStep,       ///< the step at `at` (and none after) throws: the run fails, naming node and plugin
  Stall,             ///< no step for `duration` from `at` (real time: the step blocks that long)
  NanOutput,         ///< every floating-point field of the port's messages is NaN
  StopPublishing,    ///< the port's messages reach no reader
  WrongRate,         ///< the port's messages reach the readers at `rate` Hz at most
  Delay,             ///< the port's messages reach the readers `periods` node periods late
};

/// "throw_in_configure", "throw_in_step", "stall", "nan_output", "stop_publishing", "wrong_rate", "delay".
std::string_view fault_kind_name(FaultKind kind);
/// Every kind's name, in enum order.
std::vector<std::string> fault_kind_names();
/// Whether the kind acts on an output port (`port:`; none given: every output of the node).
bool fault_acts_on_port(FaultKind kind);

/// One entry of `faults:`, e.g. {node: plant, port: mocap_pose, kind: stop_publishing, at: 4.0}.
struct FaultSpec {
  std::string node;
  std::string port;  ///< port kinds only; empty: every output of the node
  FaultKind kind = FaultKind::ThrowInStep;
  double at_s = 0.0;                 ///< run time the fault starts [s]
  std::optional<double> duration_s;  ///< how long it lasts [s]; none: to the end of the run (stall: required)
  double rate_hz = 0.0;              ///< wrong_rate: below the node's rate
  int periods = 0;                   ///< delay: >= 1
  SourceLocation where, node_where, port_where;

  /// "stop_publishing of plant.mocap_pose at 4 s" (for messages).
  std::string str() const;
  /// Whether the fault acts at run time t [ns].
  bool active_at(std::int64_t t) const;
};

/// Parses one `faults:` entry (a map). Throws InputError at the offending key.
FaultSpec parse_fault(const Value& entry);
/// `--fault 'node=plant,port=mocap_pose,kind=stop_publishing,at=4'` texts, each located at
/// "--fault #I 'TEXT'" (I from 1). Throws InputError.
std::vector<FaultSpec> parse_fault_options(const std::vector<std::string>& texts);

/// What an injected fault did in a run (run.json "faults").
struct FaultRecord {
  FaultSpec spec;
  std::optional<double> fired_at_s;  ///< run time it first acted; none: it never did (the run ended before)
  std::uint64_t affected = 0;        ///< messages dropped, poisoned or delayed, or steps stalled or thrown
};

}  // namespace osprey
