#pragma once
/// REVERIE objects indexed for navigation and evaluation: which objects each viewpoint sees,
/// and from which viewpoints each object is visible (the REVERIE success set).
#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "winnav/graph/GraphSet.h"
#include "winnav/io/ReverieObjects.h"

namespace winnav::sim {

/// One object as seen from one viewpoint: the view of its largest box (first on ties) and
/// that box.
struct SeenObject {
  int64_t objId = -1;
  std::string name;                  ///< raw Matterport3D category ("kitchen#cabinet")
  int32_t view = 0;                  ///< 0..35
  std::array<float, 4> boxPx{};      ///< [x, y, w, h] in that 640x480 view
  int32_t views = 0;                 ///< how many of the 36 views see it
  double area() const { return static_cast<double>(boxPx[2]) * boxPx[3] / (640.0 * 480.0); }
};

class ObjectIndex {
 public:
  /// Indexes BBox records; records of scans not in `graphs` or viewpoints that are not
  /// included are skipped (they cannot be reached).
  ObjectIndex(const graph::GraphSet& graphs, const std::vector<io::ViewpointObjects>& records);

  /// Nodes (sorted) from which object `objId` of scan `scanIndex` is visible; empty if none.
  const std::vector<graph::NodeId>& goalNodes(int32_t scanIndex, int64_t objId) const;
  /// Objects visible from (scan, node), in BBox file order.
  const std::vector<int64_t>& visibleObjects(int32_t scanIndex, graph::NodeId node) const;
  /// The same objects with their best view and box, in the same order.
  const std::vector<SeenObject>& seenObjects(int32_t scanIndex, graph::NodeId node) const;
  /// The visible object of (scan, node) with the largest box (first on ties), or −1 when
  /// none: the "navigate, then pick the biggest box" reference.
  int64_t biggestObject(int32_t scanIndex, graph::NodeId node) const;

 private:
  std::vector<std::unordered_map<int64_t, std::vector<graph::NodeId>>> goals_;  // per scan
  std::vector<std::vector<std::vector<int64_t>>> objects_;  // per scan, per node
  std::vector<std::vector<std::vector<SeenObject>>> seen_;  // per scan, per node
  std::vector<graph::NodeId> empty_;
  std::vector<int64_t> noObjects_;
  std::vector<SeenObject> noneSeen_;
};

}  // namespace winnav::sim
