#pragma once
/// The navigation graphs of many scans, loaded in parallel.
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "winnav/graph/NavGraph.h"

namespace winnav::io {
class DatasetPaths;
}

namespace winnav::graph {

class GraphSet {
 public:
  /// Loads and validates the connectivity files of `scans` (all of scans.txt when empty), one
  /// scan per task on `threads` threads (<= 0: default), and builds their distance tables.
  static GraphSet load(const io::DatasetPaths& paths, const std::vector<std::string>& scans = {},
                       int32_t threads = 0);
  /// Wraps already built graphs (tests, generated worlds). Throws on duplicate scan ids.
  static GraphSet fromGraphs(std::vector<NavGraph> graphs);

  int32_t numScans() const { return static_cast<int32_t>(graphs_.size()); }
  const NavGraph& graph(int32_t index) const { return graphs_[index]; }
  std::optional<int32_t> find(const std::string& scan) const;
  /// Index of `scan`; throws Error "unknown scan 'X'" when it is not loaded.
  int32_t require(const std::string& scan) const;
  /// Largest node degree over all scans (= most candidates any state can have).
  int32_t maxDegree() const;
  /// Most edges on any shortest path over all scans.
  int32_t maxPathHops() const;
  int64_t numNodes() const;
  int64_t numEdges() const;
  size_t memoryBytes() const;

 private:
  std::vector<NavGraph> graphs_;
  std::unordered_map<std::string, int32_t> index_;
};

}  // namespace winnav::graph
