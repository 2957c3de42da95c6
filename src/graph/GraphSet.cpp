#include "winnav/graph/GraphSet.h"

#include <algorithm>

#include "winnav/core/Error.h"
#include "winnav/core/Log.h"
#include "winnav/core/Parallel.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"

namespace winnav::graph {

GraphSet GraphSet::load(const io::DatasetPaths& paths, const std::vector<std::string>& scans,
                        int32_t threads) {
  const std::vector<std::string> names = scans.empty() ? io::loadScanList(paths.scanList()) : scans;
  std::vector<NavGraph> graphs(names.size());
  parallelFor(
      static_cast<int64_t>(names.size()),
      [&](int64_t i) {
        const auto scan = io::loadConnectivity(paths.connectivity(names[static_cast<size_t>(i)]));
        graphs[static_cast<size_t>(i)] = NavGraph::build(scan);
      },
      threads);
  GraphSet set = fromGraphs(std::move(graphs));
  WINNAV_LOG_DEBUG("graph", "loaded {} scans, {} nodes, {} edges", set.numScans(), set.numNodes(),
                   set.numEdges());
  return set;
}

GraphSet GraphSet::fromGraphs(std::vector<NavGraph> graphs) {
  GraphSet set;
  set.graphs_ = std::move(graphs);
  for (int32_t i = 0; i < set.numScans(); ++i) {
    const bool fresh = set.index_.emplace(set.graphs_[i].scan(), i).second;
    WINNAV_CHECK(fresh, "scan '", set.graphs_[i].scan(), "' is listed twice");
  }
  return set;
}

std::optional<int32_t> GraphSet::find(const std::string& scan) const {
  const auto it = index_.find(scan);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

int32_t GraphSet::require(const std::string& scan) const {
  const auto index = find(scan);
  WINNAV_CHECK(index.has_value(), "unknown scan '", scan, "'");
  return *index;
}

int32_t GraphSet::maxDegree() const {
  int32_t best = 0;
  for (const auto& g : graphs_) best = std::max(best, g.maxDegree());
  return best;
}

int32_t GraphSet::maxPathHops() const {
  int32_t best = 0;
  for (const auto& g : graphs_) best = std::max(best, g.maxPathHops());
  return best;
}

int64_t GraphSet::numNodes() const {
  int64_t total = 0;
  for (const auto& g : graphs_) total += g.numNodes();
  return total;
}

int64_t GraphSet::numEdges() const {
  int64_t total = 0;
  for (const auto& g : graphs_) total += g.numEdges();
  return total;
}

size_t GraphSet::memoryBytes() const {
  size_t total = sizeof(*this);
  for (const auto& g : graphs_) total += g.memoryBytes();
  return total;
}

}  // namespace winnav::graph
