#include "winnav/eval/Metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "winnav/core/Error.h"

namespace winnav::eval {
namespace {

double pathLengthM(const graph::NavGraph& g, const std::vector<graph::NodeId>& path) {
  double total = 0;
  for (size_t k = 1; k < path.size(); ++k) total += g.distanceM(path[k - 1], path[k]);
  return total;
}

double lengthWeight(double shortestM, double tlM) {
  // The 1 cm floor is HAMT's and REVERIE's: an episode whose goal is its start scores 0.
  return shortestM / std::max({tlM, shortestM, 0.01});
}

}  // namespace

std::vector<graph::NodeId> withoutRepeats(const std::vector<graph::NodeId>& path) {
  std::vector<graph::NodeId> out;
  out.reserve(path.size());
  for (const graph::NodeId n : path) {
    if (out.empty() || out.back() != n) out.push_back(n);
  }
  return out;
}

double dtwM(const graph::NavGraph& g, const std::vector<graph::NodeId>& a,
            const std::vector<graph::NodeId>& b) {
  const size_t n = a.size(), m = b.size();
  const double inf = std::numeric_limits<double>::infinity();
  // Two rolling rows of the (n+1)×(m+1) table; D[0][0] = 0, D[0][j>0] = D[i>0][0] = ∞.
  // Reused per thread: scoring thousands of episodes should not allocate for each.
  thread_local std::vector<double> prev, cur;
  prev.assign(m + 1, inf);
  cur.assign(m + 1, inf);
  prev[0] = 0;
  for (size_t i = 1; i <= n; ++i) {
    cur[0] = inf;
    for (size_t j = 1; j <= m; ++j) {
      const double best = std::min({prev[j], cur[j - 1], prev[j - 1]});
      cur[j] = g.distanceM(a[i - 1], b[j - 1]) + best;
    }
    std::swap(prev, cur);
  }
  return prev[m];
}

R2RScores scoreR2R(const graph::NavGraph& g, const std::vector<graph::NodeId>& predicted,
                   const std::vector<graph::NodeId>& reference, double thresholdM) {
  WINNAV_CHECK(!predicted.empty() && !reference.empty(),
               "scoreR2R: predicted and reference paths must be non-empty");
  R2RScores s;
  const graph::NodeId goal = reference.back();
  s.tlM = pathLengthM(g, predicted);
  s.neM = g.distanceM(predicted.back(), goal);
  s.success = s.neM < thresholdM ? 1.0 : 0.0;
  double oracle = std::numeric_limits<double>::infinity();
  for (const graph::NodeId p : predicted) oracle = std::min(oracle, g.distanceM(p, goal));
  s.oracleSuccess = oracle < thresholdM ? 1.0 : 0.0;
  const double shortestM = g.distanceM(reference.front(), goal);
  s.spl = s.success * lengthWeight(shortestM, s.tlM);

  thread_local std::vector<graph::NodeId> moves;
  moves.clear();
  for (const graph::NodeId n : predicted) {
    if (moves.empty() || moves.back() != n) moves.push_back(n);
  }
  s.ndtw =
      std::exp(-dtwM(g, moves, reference) / (static_cast<double>(reference.size()) * thresholdM));
  s.sdtw = s.success * s.ndtw;

  double coverage = 0;
  for (const graph::NodeId r : reference) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const graph::NodeId p : moves) nearest = std::min(nearest, g.distanceM(r, p));
    coverage += std::exp(-nearest / thresholdM);
  }
  coverage /= static_cast<double>(reference.size());
  const double expected = coverage * pathLengthM(g, reference);
  const double denom = expected + std::abs(expected - pathLengthM(g, moves));
  const double lengthScore = denom > 0 ? expected / denom : 0.0;
  s.cls = coverage * lengthScore;
  return s;
}

ReverieScores scoreReverie(const graph::NavGraph& g, const std::vector<graph::NodeId>& predicted,
                           const std::vector<graph::NodeId>& reference,
                           const std::vector<graph::NodeId>& goalNodes, int64_t predObjId,
                           int64_t goalObjId) {
  WINNAV_CHECK(!predicted.empty() && !reference.empty(),
               "scoreReverie: predicted and reference paths must be non-empty");
  ReverieScores s;
  auto isGoal = [&](graph::NodeId n) {
    return std::binary_search(goalNodes.begin(), goalNodes.end(), n);
  };
  s.tlM = pathLengthM(g, predicted);
  s.success = isGoal(predicted.back()) ? 1.0 : 0.0;
  s.oracleSuccess = std::any_of(predicted.begin(), predicted.end(), isGoal) ? 1.0 : 0.0;
  const double weight = lengthWeight(g.distanceM(reference.front(), reference.back()), s.tlM);
  s.spl = s.success * weight;
  s.rgs = predObjId == goalObjId ? 1.0 : 0.0;
  s.rgspl = s.rgs * weight;
  return s;
}

}  // namespace winnav::eval
