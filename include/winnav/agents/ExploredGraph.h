#pragma once
/// The explored graph of one episode for a global action space (TD-STP's structured planner,
/// SPEC sections 10-11): the viewpoints the agent has stood on, in first-visit order (their
/// index is the history node index), and the navigation edges among them and their seen
/// neighbours. It answers what a model needs without LibTorch:
///  - the hop-by-hop route of a jump back to any visited node (shortest in hops over the
///    explored edges, ties by node order), each hop a real edge of the navigation graph;
///  - the connectivity mask of the history nodes (adjacent or equal), which restricts
///    history-to-history attention;
///  - the anti-oscillation counters: a jump back from v to u is remembered, and later at u
///    every action leading to v is penalised by penaltyPerJump × count.
#include <cstdint>
#include <vector>

#include "winnav/graph/NavGraph.h"

namespace winnav::agents {

class ExploredGraph {
 public:
  explicit ExploredGraph(const graph::NavGraph& nav) : nav_(&nav) {}

  /// The agent stands on `node` (first visit registers it). Returns its history index.
  int32_t visit(graph::NodeId node);
  /// History index of `node`, or −1 when never visited.
  int32_t historyIndex(graph::NodeId node) const;
  const std::vector<graph::NodeId>& visited() const { return visited_; }

  /// Route from visited node `from` to visited node `to` over explored edges (edges from a
  /// visited node to any neighbour it saw, i.e. both ends visited here since routes end on
  /// visited nodes): the nodes after `from` up to and including `to`. Empty when from == to.
  /// Throws Error when either is not visited.
  std::vector<graph::NodeId> route(graph::NodeId from, graph::NodeId to) const;

  /// [n·n] row-major, n = visited().size(): 1 where history nodes i and j are equal or joined
  /// by a navigation edge.
  std::vector<uint8_t> connectivityMask() const;

  /// Records a jump back from `from` to `to` (a multi-hop move).
  void recordJumpBack(graph::NodeId from, graph::NodeId to);
  /// Penalty of an action at `at` that leads to `target`: penaltyPerJump × jumps recorded
  /// from `target` back to `at`.
  double oscillationPenalty(graph::NodeId at, graph::NodeId target, double penaltyPerJump = 100.0) const;

 private:
  const graph::NavGraph* nav_;
  std::vector<graph::NodeId> visited_;
  std::vector<int32_t> index_;  // by graph node, −1 when not visited
  std::vector<std::vector<int32_t>> jumps_;  // [history u][history v] jump-backs from v to u
};

}  // namespace winnav::agents
