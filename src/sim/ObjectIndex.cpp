#include "winnav/sim/ObjectIndex.h"

#include <algorithm>

namespace winnav::sim {

ObjectIndex::ObjectIndex(const graph::GraphSet& graphs,
                         const std::vector<io::ViewpointObjects>& records) {
  goals_.resize(static_cast<size_t>(graphs.numScans()));
  objects_.resize(static_cast<size_t>(graphs.numScans()));
  for (int32_t s = 0; s < graphs.numScans(); ++s) {
    objects_[s].resize(static_cast<size_t>(graphs.graph(s).numNodes()));
  }
  for (const auto& rec : records) {
    const auto scan = graphs.find(rec.scan);
    if (!scan) continue;
    const auto node = graphs.graph(*scan).find(rec.viewpoint);
    if (!node) continue;
    for (const auto& obj : rec.objects) {
      if (obj.visibleViews.empty()) continue;
      goals_[*scan][obj.objId].push_back(*node);
      objects_[*scan][*node].push_back(obj.objId);
    }
  }
  for (auto& scan : goals_) {
    for (auto& [id, nodes] : scan) {
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    }
  }
}

const std::vector<graph::NodeId>& ObjectIndex::goalNodes(int32_t scanIndex, int64_t objId) const {
  const auto& scan = goals_[scanIndex];
  const auto it = scan.find(objId);
  return it == scan.end() ? empty_ : it->second;
}

const std::vector<int64_t>& ObjectIndex::visibleObjects(int32_t scanIndex,
                                                        graph::NodeId node) const {
  if (scanIndex < 0 || static_cast<size_t>(scanIndex) >= objects_.size()) return noObjects_;
  return objects_[scanIndex][node];
}

}  // namespace winnav::sim
