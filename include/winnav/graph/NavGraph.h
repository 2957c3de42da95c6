#pragma once
/// Navigation graph of one scan in CSR form, with its all-pairs shortest-path table.
/// Nodes are the `included` viewpoints in file order; an undirected edge joins two nodes whose
/// `unobstructed` flag holds; its weight is the Euclidean distance between the pose positions
/// (the Matterport3D Simulator and the official R2R evaluator use the same graph).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "winnav/core/FastHash.h"
#include "winnav/core/Range.h"

namespace winnav::io {
struct ScanConnectivity;
}

namespace winnav::graph {

using NodeId = int32_t;
constexpr NodeId kInvalidNode = -1;

/// A point in the scan frame: metres, z up.
struct Vec3 {
  double x = 0, y = 0, z = 0;
};

/// Neighbour lists and other node sequences.
using NodeRange = Range<NodeId>;

class NavGraph {
 public:
  /// Builds the graph and its distance table (Dijkstra from every node, O(N·E log N)).
  static NavGraph build(const io::ScanConnectivity& scan);

  const std::string& scan() const { return scan_; }
  int32_t numNodes() const { return static_cast<int32_t>(ids_.size()); }
  /// Number of undirected edges.
  int64_t numEdges() const { return static_cast<int64_t>(targets_.size()) / 2; }
  int32_t maxDegree() const { return maxDegree_; }
  /// Most edges on any shortest path of this graph (an upper bound of one multi-hop move).
  int32_t maxPathHops() const { return maxPathHops_; }

  /// Node of a viewpoint id, or nullopt when the id is not an included viewpoint of this scan.
  std::optional<NodeId> find(const std::string& viewpointId) const;
  const std::string& viewpointId(NodeId node) const { return ids_[node]; }
  const Vec3& position(NodeId node) const { return positions_[node]; }
  double cameraHeightM(NodeId node) const { return heightsM_[node]; }

  /// Neighbours of `node`, sorted by node id.
  NodeRange neighbours(NodeId node) const {
    return {targets_.data() + offsets_[node], targets_.data() + offsets_[node + 1]};
  }
  /// Edge weights aligned with neighbours(node), metres.
  const double* neighbourWeightsM(NodeId node) const { return weightsM_.data() + offsets_[node]; }
  bool isEdge(NodeId a, NodeId b) const;
  /// The connectivity file's `visible` flag between two nodes.
  bool visible(NodeId a, NodeId b) const {
    return visible_[static_cast<size_t>(a) * ids_.size() + b] != 0;
  }

  /// Shortest-path distance in metres; +infinity when b is unreachable from a.
  double distanceM(NodeId a, NodeId b) const {
    return distM_[static_cast<size_t>(a) * ids_.size() + b];
  }
  /// The first node after `from` on a shortest path to `to`; kInvalidNode when from == to or
  /// `to` is unreachable.
  NodeId nextHop(NodeId from, NodeId to) const {
    return next_[static_cast<size_t>(to) * ids_.size() + from];
  }
  /// Shortest path [a, ..., b]; [a] when a == b; empty when unreachable.
  std::vector<NodeId> shortestPath(NodeId a, NodeId b) const;

  /// Bytes held by this graph (CSR, ids, distance and next-hop tables).
  size_t memoryBytes() const;

 private:
  std::string scan_;
  std::vector<std::string> ids_;
  // Open-addressing id → node table (linear probing, power-of-two size ≥ 2N): one cache line
  // per lookup instead of a chain of heap nodes.
  std::vector<NodeId> slots_;
  std::vector<Vec3> positions_;
  std::vector<double> heightsM_;
  std::vector<int64_t> offsets_;  // [N + 1]
  std::vector<NodeId> targets_;   // [2E]
  std::vector<double> weightsM_;  // [2E]
  std::vector<uint8_t> visible_;  // [N * N]
  std::vector<double> distM_;     // [N * N], row = source
  std::vector<NodeId> next_;      // [N * N], row = destination, column = current node
  int32_t maxDegree_ = 0;
  int32_t maxPathHops_ = 0;
};

/// Euclidean distance between two points, metres.
double euclideanM(const Vec3& a, const Vec3& b);

}  // namespace winnav::graph
