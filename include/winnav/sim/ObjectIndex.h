#pragma once
/// REVERIE objects indexed for navigation and evaluation: which objects each viewpoint sees,
/// and from which viewpoints each object is visible (the REVERIE success set).
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "winnav/graph/GraphSet.h"
#include "winnav/io/ReverieObjects.h"

namespace winnav::sim {

class ObjectIndex {
 public:
  /// Indexes BBox records; records of scans not in `graphs` or viewpoints that are not
  /// included are skipped (they cannot be reached).
  ObjectIndex(const graph::GraphSet& graphs, const std::vector<io::ViewpointObjects>& records);

  /// Nodes (sorted) from which object `objId` of scan `scanIndex` is visible; empty if none.
  const std::vector<graph::NodeId>& goalNodes(int32_t scanIndex, int64_t objId) const;
  /// Objects visible from (scan, node), in BBox file order.
  const std::vector<int64_t>& visibleObjects(int32_t scanIndex, graph::NodeId node) const;

 private:
  std::vector<std::unordered_map<int64_t, std::vector<graph::NodeId>>> goals_;  // per scan
  std::vector<std::vector<std::vector<int64_t>>> objects_;  // per scan, per node
  std::vector<graph::NodeId> empty_;
  std::vector<int64_t> noObjects_;
};

}  // namespace winnav::sim
