#include "winnav/sim/ObjectIndex.h"

#include <algorithm>

namespace winnav::sim {

ObjectIndex::ObjectIndex(const graph::GraphSet& graphs,
                         const std::vector<io::ViewpointObjects>& records) {
  goals_.resize(static_cast<size_t>(graphs.numScans()));
  objects_.resize(static_cast<size_t>(graphs.numScans()));
  seen_.resize(static_cast<size_t>(graphs.numScans()));
  for (int32_t s = 0; s < graphs.numScans(); ++s) {
    objects_[s].resize(static_cast<size_t>(graphs.graph(s).numNodes()));
    seen_[s].resize(static_cast<size_t>(graphs.graph(s).numNodes()));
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
      // The loader gives a box per visible view; records built without boxes keep a zero box.
      const std::array<float, 4> none{};
      auto boxOf = [&](size_t k) { return k < obj.boxesPx.size() ? obj.boxesPx[k] : none; };
      SeenObject seen{obj.objId, obj.name, obj.visibleViews[0], boxOf(0),
                      static_cast<int32_t>(obj.visibleViews.size())};
      for (size_t k = 1; k < obj.visibleViews.size(); ++k) {
        const std::array<float, 4> b = boxOf(k);
        if (static_cast<double>(b[2]) * b[3] > static_cast<double>(seen.boxPx[2]) * seen.boxPx[3]) {
          seen.view = obj.visibleViews[k];
          seen.boxPx = b;
        }
      }
      seen_[*scan][*node].push_back(std::move(seen));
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

const std::vector<SeenObject>& ObjectIndex::seenObjects(int32_t scanIndex, graph::NodeId node) const {
  if (scanIndex < 0 || static_cast<size_t>(scanIndex) >= seen_.size()) return noneSeen_;
  return seen_[scanIndex][node];
}

int64_t ObjectIndex::biggestObject(int32_t scanIndex, graph::NodeId node) const {
  int64_t best = -1;
  double bestArea = -1;
  for (const SeenObject& o : seenObjects(scanIndex, node)) {
    if (o.area() > bestArea) {
      bestArea = o.area();
      best = o.objId;
    }
  }
  return best;
}

}  // namespace winnav::sim
