#include "winnav/agents/ExploredGraph.h"

#include <deque>

#include "winnav/core/Error.h"

namespace winnav::agents {

int32_t ExploredGraph::visit(graph::NodeId node) {
  WINNAV_CHECK(node >= 0 && node < nav_->numNodes(), "ExploredGraph: node ", node, " is not in scan ",
               nav_->scan());
  if (index_.empty()) index_.assign(static_cast<size_t>(nav_->numNodes()), -1);
  if (index_[node] >= 0) return index_[node];
  index_[node] = static_cast<int32_t>(visited_.size());
  visited_.push_back(node);
  for (auto& row : jumps_) row.push_back(0);
  jumps_.emplace_back(visited_.size(), 0);
  return index_[node];
}

int32_t ExploredGraph::historyIndex(graph::NodeId node) const {
  if (node < 0 || node >= static_cast<graph::NodeId>(index_.size())) return -1;
  return index_[node];
}

std::vector<graph::NodeId> ExploredGraph::route(graph::NodeId from, graph::NodeId to) const {
  const int32_t a = historyIndex(from), b = historyIndex(to);
  WINNAV_CHECK(a >= 0 && b >= 0, "ExploredGraph: route between unvisited viewpoints (", from, " -> ", to, ")");
  if (a == b) return {};
  // Breadth-first over visited nodes, neighbours in graph order (deterministic ties).
  const size_t n = visited_.size();
  std::vector<int32_t> parent(n, -1);
  std::vector<bool> seen(n, false);
  std::deque<int32_t> queue{a};
  seen[a] = true;
  while (!queue.empty() && !seen[b]) {
    const int32_t u = queue.front();
    queue.pop_front();
    for (graph::NodeId w : nav_->neighbours(visited_[u])) {
      const int32_t v = historyIndex(w);
      if (v < 0 || seen[v]) continue;
      seen[v] = true;
      parent[v] = u;
      queue.push_back(v);
    }
  }
  WINNAV_CHECK(seen[b], "ExploredGraph: no explored route from ", nav_->viewpointId(from), " to ",
               nav_->viewpointId(to));
  std::vector<graph::NodeId> out;
  for (int32_t v = b; v != a; v = parent[v]) out.push_back(visited_[v]);
  return {out.rbegin(), out.rend()};
}

std::vector<uint8_t> ExploredGraph::connectivityMask() const {
  const size_t n = visited_.size();
  std::vector<uint8_t> mask(n * n, 0);
  for (size_t i = 0; i < n; ++i) {
    mask[i * n + i] = 1;
    for (graph::NodeId w : nav_->neighbours(visited_[i])) {
      const int32_t j = historyIndex(w);
      if (j >= 0) mask[i * n + static_cast<size_t>(j)] = mask[static_cast<size_t>(j) * n + i] = 1;
    }
  }
  return mask;
}

void ExploredGraph::recordJumpBack(graph::NodeId from, graph::NodeId to) {
  const int32_t v = historyIndex(from), u = historyIndex(to);
  WINNAV_CHECK(u >= 0 && v >= 0, "ExploredGraph: jump between unvisited viewpoints");
  ++jumps_[u][v];
}

double ExploredGraph::oscillationPenalty(graph::NodeId at, graph::NodeId target, double penaltyPerJump) const {
  const int32_t u = historyIndex(at), v = historyIndex(target);
  if (u < 0 || v < 0) return 0.0;
  return penaltyPerJump * jumps_[u][v];
}

}  // namespace winnav::agents
