#include "winnav/graph/NavGraph.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include "winnav/core/Error.h"
#include "winnav/io/Connectivity.h"

namespace winnav::graph {

double euclideanM(const Vec3& a, const Vec3& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

NavGraph NavGraph::build(const io::ScanConnectivity& scan) {
  NavGraph g;
  g.scan_ = scan.scan;
  std::vector<NodeId> nodeOfRecord(scan.viewpoints.size(), kInvalidNode);
  for (size_t i = 0; i < scan.viewpoints.size(); ++i) {
    const auto& vp = scan.viewpoints[i];
    if (!vp.included) continue;
    nodeOfRecord[i] = static_cast<NodeId>(g.ids_.size());
    g.ids_.push_back(vp.id);
    const auto p = vp.position();
    g.positions_.push_back({p[0], p[1], p[2]});
    g.heightsM_.push_back(vp.heightM);
  }
  const size_t n = g.ids_.size();
  WINNAV_CHECK(n > 0, "scan '", scan.scan, "': no included viewpoints");
  size_t numSlots = 16;
  while (numSlots < 2 * n) numSlots *= 2;
  g.slots_.assign(numSlots, kInvalidNode);
  for (NodeId node = 0; node < static_cast<NodeId>(n); ++node) {
    size_t slot = FastStringHash{}(g.ids_[node]) & (numSlots - 1);
    while (g.slots_[slot] != kInvalidNode) slot = (slot + 1) & (numSlots - 1);
    g.slots_[slot] = node;  // ids are unique: the loader rejects duplicates
  }
  g.offsets_.assign(n + 1, 0);
  g.visible_.assign(n * n, 0);
  for (size_t i = 0; i < scan.viewpoints.size(); ++i) {
    const NodeId a = nodeOfRecord[i];
    if (a == kInvalidNode) continue;
    const auto& vp = scan.viewpoints[i];
    for (size_t j = 0; j < scan.viewpoints.size(); ++j) {
      const NodeId b = nodeOfRecord[j];
      if (b == kInvalidNode) continue;
      g.visible_[static_cast<size_t>(a) * n + b] = vp.visible[j];
      if (vp.unobstructed[j]) {
        g.targets_.push_back(b);  // records are visited in file order: rows come out sorted
        g.weightsM_.push_back(euclideanM(g.positions_[a], g.positions_[b]));
      }
    }
    g.offsets_[a + 1] = static_cast<int64_t>(g.targets_.size());
    g.maxDegree_ = std::max(g.maxDegree_, static_cast<int32_t>(g.offsets_[a + 1] - g.offsets_[a]));
  }

  // All-pairs shortest paths: Dijkstra from every node. Because the graph is undirected, the
  // predecessor of v in the tree rooted at s is the next hop from v towards s.
  const double inf = std::numeric_limits<double>::infinity();
  g.distM_.assign(n * n, inf);
  g.next_.assign(n * n, kInvalidNode);
  using Item = std::pair<double, NodeId>;
  std::vector<Item> heap;
  std::vector<int32_t> hops(n, 0);
  for (size_t s = 0; s < n; ++s) {
    double* dist = g.distM_.data() + s * n;
    NodeId* pred = g.next_.data() + s * n;
    dist[s] = 0;
    hops[s] = 0;
    heap.clear();
    heap.emplace_back(0.0, static_cast<NodeId>(s));
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      const auto [d, u] = heap.back();
      heap.pop_back();
      if (d > dist[u]) continue;
      for (int64_t e = g.offsets_[u]; e < g.offsets_[u + 1]; ++e) {
        const NodeId v = g.targets_[e];
        const double nd = d + g.weightsM_[e];
        if (nd < dist[v]) {
          dist[v] = nd;
          pred[v] = u;
          hops[v] = hops[u] + 1;  // u is final when popped
          g.maxPathHops_ = std::max(g.maxPathHops_, hops[v]);
          heap.emplace_back(nd, v);
          std::push_heap(heap.begin(), heap.end(), std::greater<>());
        }
      }
    }
  }
  return g;
}

std::optional<NodeId> NavGraph::find(const std::string& viewpointId) const {
  const size_t mask = slots_.size() - 1;
  for (size_t slot = FastStringHash{}(viewpointId)&mask;; slot = (slot + 1) & mask) {
    const NodeId node = slots_[slot];
    if (node == kInvalidNode) return std::nullopt;
    if (ids_[node] == viewpointId) return node;
  }
}

bool NavGraph::isEdge(NodeId a, NodeId b) const {
  const NodeRange range = neighbours(a);
  return std::binary_search(range.begin(), range.end(), b);
}

std::vector<NodeId> NavGraph::shortestPath(NodeId a, NodeId b) const {
  std::vector<NodeId> path{a};
  if (a == b) return path;
  if (!std::isfinite(distanceM(a, b))) return {};
  for (NodeId u = a; u != b;) {
    u = nextHop(u, b);
    WINNAV_ASSERT(u != kInvalidNode);
    path.push_back(u);
  }
  return path;
}

size_t NavGraph::memoryBytes() const {
  size_t bytes = sizeof(*this);
  for (const auto& id : ids_) bytes += id.capacity() + sizeof(id);
  bytes += slots_.capacity() * sizeof(NodeId);
  bytes += positions_.capacity() * sizeof(Vec3) + heightsM_.capacity() * sizeof(double);
  bytes += offsets_.capacity() * sizeof(int64_t) + targets_.capacity() * sizeof(NodeId);
  bytes += weightsM_.capacity() * sizeof(double) + visible_.capacity();
  bytes += distM_.capacity() * sizeof(double) + next_.capacity() * sizeof(NodeId);
  return bytes;
}

}  // namespace winnav::graph
