#include <algorithm>

#include "executors.hpp"

namespace osprey::run {
namespace {

/// Nodes with the same rate are released at the same instants (all start at t = 0), so the
/// schedule is kept per rate group: at each instant the due groups' nodes (each group sorted by
/// step order) are merged by step-order position. Cheaper than a heap over nodes.
struct Group {
  const ResolvedNode* timing = nullptr;
  std::uint64_t k = 0;
  Time next = 0;
  std::vector<int> positions;  // into graph.step_order, ascending
  std::size_t cursor = 0;
};

std::vector<Group> rate_groups(const ValidatedGraph& graph) {
  std::vector<Group> groups;
  for (std::size_t position = 0; position < graph.step_order.size(); ++position) {
    const ResolvedNode& r = graph.nodes[static_cast<std::size_t>(graph.step_order[position])];
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.timing->rate_hz == r.rate_hz; });
    if (it == groups.end()) {
      groups.push_back(Group{&r, 0, 0, {}, 0});
      it = groups.end() - 1;
    }
    it->positions.push_back(static_cast<int>(position));
  }
  return groups;
}

class SimExecutor {
 public:
  SimExecutor(const ValidatedGraph& graph, NodeSet& nodes, Shared& shared)
      : graph_(graph), nodes_(nodes), shared_(shared), groups_(rate_groups(graph)) {
    due_.reserve(groups_.size());
  }

  RunResult run(Time end) {
    while (!groups_.empty()) {
      Time t = groups_.front().next;
      for (const Group& g : groups_) t = std::min(t, g.next);
      if (t >= end) break;
      shared_.sim_now.store(t, std::memory_order_relaxed);
      if (!step_instant(t)) return result_;
    }
    result_.stop_reason = "duration reached";
    result_.sim_time_s = to_seconds(end);
    return result_;
  }

 private:
  /// Steps every node due at `t`; false when the run ends there.
  bool step_instant(Time t) {
    due_.clear();
    for (Group& g : groups_)
      if (g.next == t) {
        g.cursor = 0;
        due_.push_back(&g);
      }
    if (due_.size() == 1) {
      for (int position : due_.front()->positions)
        if (!step_node(position, t)) return false;
    } else {
      while (true) {
        Group* best = nullptr;
        for (Group* g : due_)
          if (g->cursor < g->positions.size() && (!best || g->positions[g->cursor] < best->positions[best->cursor]))
            best = g;
        if (!best) break;
        if (!step_node(best->positions[best->cursor++], t)) return false;
      }
    }
    for (Group* g : due_) g->next = g->timing->release_time(++g->k);
    return true;
  }

  bool step_node(int position, Time t) {
    Node& n = nodes_.at(graph_.step_order[static_cast<std::size_t>(position)]);
    try {
      if (n.faults && !n.faults->before_step(t)) return true;  // stalled: no step
      n.component->step(t);
      if (n.faults) n.faults->after_step(t);
    } catch (const std::exception& e) {
      result_.success = false;
      result_.failed_node = n.resolved->spec->name;
      result_.stop_reason = describe(n) + " failed at t=" + std::to_string(to_seconds(t)) + " s: " + e.what();
      result_.sim_time_s = to_seconds(t);
      return false;
    }
    ++n.stats.steps;
    if (shared_.stop.load(std::memory_order_relaxed)) {
      std::lock_guard lock(shared_.mutex);
      result_.success = shared_.stop_success;
      result_.stop_reason = shared_.stop_reason;
      result_.sim_time_s = to_seconds(t);
      return false;
    }
    return true;
  }

  const ValidatedGraph& graph_;
  NodeSet& nodes_;
  Shared& shared_;
  std::vector<Group> groups_;
  std::vector<Group*> due_;
  RunResult result_;
};

}  // namespace

RunResult run_sim(const ValidatedGraph& graph, NodeSet& nodes, Shared& shared, Time end) {
  return SimExecutor(graph, nodes, shared).run(end);
}

}  // namespace osprey::run
