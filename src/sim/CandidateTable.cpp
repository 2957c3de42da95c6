#include "winnav/sim/CandidateTable.h"

#include <optional>

#include "winnav/core/Parallel.h"

namespace winnav::sim {

ScanTable::ScanTable(const graph::NavGraph& graph, const CameraConfig& camera) {
  const int32_t n = graph.numNodes();
  navOffsets_.assign(static_cast<size_t>(n) * kNumViews + 1, 0);
  candOffsets_.assign(static_cast<size_t>(n) + 1, 0);
  std::vector<NavigableLocation> locations;
  std::vector<Candidate> candidates;
  for (graph::NodeId node = 0; node < n; ++node) {
    for (int32_t ix = 0; ix < kNumViews; ++ix) {
      computeNavigable(graph, node, viewHeadingRad(ix), viewElevationRad(ix), camera, locations);
      navigable_.insert(navigable_.end(), locations.begin() + 1, locations.end());
      navOffsets_[static_cast<size_t>(node) * kNumViews + ix + 1] =
          static_cast<int64_t>(navigable_.size());
    }
    computeCandidates(graph, node, camera, candidates);
    candidates_.insert(candidates_.end(), candidates.begin(), candidates.end());
    candOffsets_[node + 1] = static_cast<int64_t>(candidates_.size());
  }
}

size_t ScanTable::memoryBytes() const {
  return navOffsets_.capacity() * sizeof(int64_t) +
         navigable_.capacity() * sizeof(NavigableLocation) +
         candOffsets_.capacity() * sizeof(int64_t) + candidates_.capacity() * sizeof(Candidate);
}

CandidateTable::CandidateTable(const graph::GraphSet& graphs, const CameraConfig& camera,
                               int32_t threads)
    : camera_(camera) {
  camera.validate();
  std::vector<std::optional<ScanTable>> built(static_cast<size_t>(graphs.numScans()));
  parallelFor(
      graphs.numScans(),
      [&](int64_t i) {
        built[static_cast<size_t>(i)].emplace(graphs.graph(static_cast<int32_t>(i)), camera);
      },
      threads);
  tables_.reserve(built.size());
  for (auto& table : built) tables_.push_back(std::move(*table));
}

size_t CandidateTable::memoryBytes() const {
  size_t total = 0;
  for (const auto& t : tables_) total += t.memoryBytes();
  return total;
}

}  // namespace winnav::sim
