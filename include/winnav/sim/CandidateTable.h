#pragma once
/// Precomputed navigable locations (per node and view) and candidate lists (per node) of every
/// scan of a GraphSet, so that stepping an environment is a table lookup.
#include <cstdint>
#include <vector>

#include "winnav/core/Range.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/sim/Navigation.h"

namespace winnav::sim {

/// Tables of one scan.
class ScanTable {
 public:
  ScanTable(const graph::NavGraph& graph, const CameraConfig& camera);

  /// Navigable neighbours of (node, view) sorted as the simulator does, *without* the stay
  /// entry: the simulator's navigableLocations[k] is entry k − 1 here for k ≥ 1.
  Range<NavigableLocation> navigable(graph::NodeId node, int32_t viewIndex) const {
    const size_t slot = static_cast<size_t>(node) * kNumViews + viewIndex;
    return {navigable_.data() + navOffsets_[slot], navigable_.data() + navOffsets_[slot + 1]};
  }
  /// Candidates of `node` with base heading 0 (headings are view heading + rel heading).
  Range<Candidate> candidates(graph::NodeId node) const {
    return {candidates_.data() + candOffsets_[node], candidates_.data() + candOffsets_[node + 1]};
  }
  size_t memoryBytes() const;

 private:
  std::vector<int64_t> navOffsets_;  // [N·36 + 1]
  std::vector<NavigableLocation> navigable_;
  std::vector<int64_t> candOffsets_;  // [N + 1]
  std::vector<Candidate> candidates_;
};

/// ScanTables for every scan of a GraphSet, built in parallel. Index = GraphSet scan index.
class CandidateTable {
 public:
  CandidateTable(const graph::GraphSet& graphs, const CameraConfig& camera = {},
                 int32_t threads = 0);
  const ScanTable& scan(int32_t scanIndex) const { return tables_[scanIndex]; }
  const CameraConfig& camera() const { return camera_; }
  size_t memoryBytes() const;

 private:
  CameraConfig camera_;
  std::vector<ScanTable> tables_;
};

/// Re-bases a cached candidate for an agent whose (snapped) heading is baseHeadingRad, as
/// HAMT does: heading − base (not wrapped); elevation unchanged (absolute).
inline Candidate rebase(const Candidate& c, double baseHeadingRad) {
  Candidate out = c;
  out.headingRad = static_cast<float>(c.headingRad - baseHeadingRad);
  return out;
}

}  // namespace winnav::sim
