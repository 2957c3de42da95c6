#pragma once
/// The official R2R and REVERIE per-episode metrics (SPEC section 5). Distances are
/// shortest-path metres over the scan's graph; the success threshold is 3 m, strict.
#include <cstdint>
#include <vector>

#include "winnav/graph/NavGraph.h"

namespace winnav::eval {

constexpr double kSuccessRadiusM = 3.0;

/// Per-episode R2R scores. Rates are fractions in [0, 1]; lengths metres.
struct R2RScores {
  double tlM = 0;            ///< trajectory length Σ d(p_{k−1}, p_k)
  double neM = 0;            ///< navigation error d(p_last, goal)
  double success = 0;        ///< 1[NE < 3]
  double oracleSuccess = 0;  ///< 1[min_p d(p, goal) < 3]
  double spl = 0;            ///< success · L*/max(TL, L*, 0.01), L* = d(start, goal)
  double ndtw = 0;           ///< exp(−DTW(P, R)/(|R|·3)), P without consecutive repeats
  double sdtw = 0;           ///< success · nDTW
  double cls = 0;            ///< coverage weighted by length score
};

/// Scores a predicted viewpoint sequence (repeats allowed: turning in place) against a
/// reference path. Both must be non-empty and lie in `graph`.
R2RScores scoreR2R(const graph::NavGraph& graph, const std::vector<graph::NodeId>& predicted,
                   const std::vector<graph::NodeId>& reference,
                   double thresholdM = kSuccessRadiusM);

/// Dynamic time warping cost of two node sequences under shortest-path distance.
double dtwM(const graph::NavGraph& graph, const std::vector<graph::NodeId>& a,
            const std::vector<graph::NodeId>& b);

/// Drops consecutive repeats ([a, a, b, b, a] → [a, b, a]).
std::vector<graph::NodeId> withoutRepeats(const std::vector<graph::NodeId>& path);

/// Per-episode REVERIE scores (fractions; TL in metres).
struct ReverieScores {
  double tlM = 0;
  double success = 0;        ///< final node is one from which the goal object is visible
  double oracleSuccess = 0;  ///< some visited node is
  double spl = 0;            ///< success · L*/max(TL, L*), L* = d(start, last reference node)
  double rgs = 0;            ///< 1[predicted object = goal object]
  double rgspl = 0;          ///< rgs · L*/max(TL, L*)
};

/// @param goalNodes sorted nodes from which the goal object is visible.
ReverieScores scoreReverie(const graph::NavGraph& graph,
                           const std::vector<graph::NodeId>& predicted,
                           const std::vector<graph::NodeId>& reference,
                           const std::vector<graph::NodeId>& goalNodes, int64_t predObjId,
                           int64_t goalObjId);

}  // namespace winnav::eval
