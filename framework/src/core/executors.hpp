// The two executors (framework/include/osprey/core/runtime.hpp says what each guarantees):
// they step the active nodes of a run until `end`, a stop request or a failure. Private to the
// framework.
#pragma once

#include "node_set.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/runtime.hpp"
#include "run_context.hpp"

namespace osprey::run {

/// Lockstep sim time: every due node once per instant, in step order.
RunResult run_sim(const ValidatedGraph& graph, NodeSet& nodes, Shared& shared, Time end);

/// One thread per node on the steady clock, from the clock's current time (`shared.start`).
RunResult run_real_time(const ValidatedGraph& graph, NodeSet& nodes, Shared& shared, Time end);

}  // namespace osprey::run
