// The official formulas (SPEC section 5) on hand-built graphs with hand-computed values.
#include <cmath>

#include "TestUtil.h"
#include "winnav/core/Rng.h"
#include "winnav/eval/Metrics.h"
#include "winnav/graph/NavGraph.h"

namespace winnav::eval {
namespace {

using graph::NodeId;
using ::testing::ElementsAre;

// A(0,0) B(0,3) C(0,6) E(0,9) D(4,3). Edges: A-B 3, B-C 3, C-E 3, A-D 5, D-C 5.
// Shortest: d(A,C) = 6, d(A,E) = 9, d(D,B) = 8, d(D,E) = 8, d(B,E) = 6.
constexpr NodeId A = 0, B = 1, C = 2, E = 3, D = 4;
graph::NavGraph metricGraph() {
  return graph::NavGraph::build(test::makeScan(
      "metric", {{"A", 0, 0, 0}, {"B", 0, 3, 0}, {"C", 0, 6, 0}, {"E", 0, 9, 0}, {"D", 4, 3, 0}},
      {{0, 1}, {1, 2}, {2, 3}, {0, 4}, {4, 2}}));
}

class MetricsTest : public ::testing::Test {
 protected:
  graph::NavGraph g = metricGraph();
};

TEST_F(MetricsTest, GraphDistancesAsDesigned) {
  EXPECT_DOUBLE_EQ(g.distanceM(A, C), 6);
  EXPECT_DOUBLE_EQ(g.distanceM(D, B), 8);
  EXPECT_DOUBLE_EQ(g.distanceM(A, D), 5);
}

TEST_F(MetricsTest, ExactReferencePathScoresPerfectly) {
  const R2RScores s = scoreR2R(g, {A, B, C}, {A, B, C});
  EXPECT_DOUBLE_EQ(s.tlM, 6);
  EXPECT_DOUBLE_EQ(s.neM, 0);
  EXPECT_EQ(s.success, 1);
  EXPECT_EQ(s.oracleSuccess, 1);
  EXPECT_DOUBLE_EQ(s.spl, 1);
  EXPECT_DOUBLE_EQ(s.ndtw, 1);
  EXPECT_DOUBLE_EQ(s.sdtw, 1);
  EXPECT_DOUBLE_EQ(s.cls, 1);
}

TEST_F(MetricsTest, SuccessIsStrictAtThreeMetres) {
  // Stops at B: exactly 3.0 m from C → failure, and never closer → no oracle success.
  const R2RScores s = scoreR2R(g, {A, B}, {A, B, C});
  EXPECT_DOUBLE_EQ(s.neM, 3.0);
  EXPECT_EQ(s.success, 0);
  EXPECT_EQ(s.oracleSuccess, 0);
  EXPECT_EQ(s.spl, 0);
  EXPECT_EQ(s.sdtw, 0);
  EXPECT_DOUBLE_EQ(s.tlM, 3);
}

TEST_F(MetricsTest, OracleSuccessWithoutSuccess) {
  // Passes the goal C and stops at E, 3.0 m beyond it.
  const R2RScores s = scoreR2R(g, {A, B, C, E}, {A, B, C});
  EXPECT_DOUBLE_EQ(s.tlM, 9);
  EXPECT_DOUBLE_EQ(s.neM, 3);
  EXPECT_EQ(s.success, 0);
  EXPECT_EQ(s.oracleSuccess, 1);
  EXPECT_EQ(s.spl, 0);
}

TEST_F(MetricsTest, SplDividesByShortestDistanceNotReferenceLength) {
  // The reference A-D-C is 10 m; the shortest A→C is 6 m.
  const R2RScores exact = scoreR2R(g, {A, D, C}, {A, D, C});
  EXPECT_DOUBLE_EQ(exact.tlM, 10);
  EXPECT_EQ(exact.success, 1);
  EXPECT_DOUBLE_EQ(exact.spl, 0.6);
  EXPECT_DOUBLE_EQ(exact.ndtw, 1);  // nDTW and CLS compare with the reference itself
  EXPECT_DOUBLE_EQ(exact.cls, 1);
  // Taking the shortest route is perfectly efficient, although it is not the reference.
  const R2RScores shortcut = scoreR2R(g, {A, B, C}, {A, D, C});
  EXPECT_DOUBLE_EQ(shortcut.spl, 1.0);
  // A detour to E and back: TL = 3 + 3 + 3 + 3 = 12 → SPL = 6/12.
  const R2RScores detour = scoreR2R(g, {A, B, C, E, C}, {A, B, C});
  EXPECT_DOUBLE_EQ(detour.tlM, 12);
  EXPECT_DOUBLE_EQ(detour.spl, 6.0 / 12.0);
}

TEST_F(MetricsTest, NdtwSdtwClsByHand) {
  // DTW([A,B,C], [A,D,C]) = 8 (table in the comment below), so nDTW = exp(−8/9).
  //        A  D  C
  //   A    0  5 11
  //   B    3  8  8
  //   C    9  8  8
  const R2RScores s = scoreR2R(g, {A, B, C}, {A, D, C});
  EXPECT_DOUBLE_EQ(dtwM(g, {A, B, C}, {A, D, C}), 8);
  EXPECT_NEAR(s.ndtw, std::exp(-8.0 / 9.0), 1e-12);
  EXPECT_NEAR(s.sdtw, std::exp(-8.0 / 9.0), 1e-12);
  // Coverage: A 0, D min(5, 8, 5) = 5, C 0.
  const double pc = (1 + std::exp(-5.0 / 3.0) + 1) / 3;
  const double epl = pc * 10;                         // reference length 10
  const double ls = epl / (epl + std::abs(epl - 6));  // prediction length 6
  EXPECT_NEAR(s.cls, pc * ls, 1e-12);
  EXPECT_LT(s.cls, 1);
}

TEST_F(MetricsTest, ConsecutiveRepeatsAreDropped) {
  EXPECT_THAT(withoutRepeats({A, A, B, B, A, C, C}), ElementsAre(A, B, A, C));
  EXPECT_TRUE(withoutRepeats({}).empty());
  // The repeated Bs would each cost ≥ 3 m in the DTW if they were kept.
  const R2RScores once = scoreR2R(g, {A, B, C}, {A, D, C});
  const R2RScores repeated = scoreR2R(g, {A, A, B, B, B, C, C}, {A, D, C});
  EXPECT_GT(dtwM(g, {A, B, B, B, C}, {A, D, C}), dtwM(g, {A, B, C}, {A, D, C}));
  EXPECT_DOUBLE_EQ(repeated.ndtw, once.ndtw);
  EXPECT_DOUBLE_EQ(repeated.sdtw, once.sdtw);
  EXPECT_DOUBLE_EQ(repeated.cls, once.cls);
  EXPECT_DOUBLE_EQ(repeated.tlM, once.tlM);
  EXPECT_DOUBLE_EQ(repeated.spl, once.spl);
}

TEST_F(MetricsTest, StayingAtTheStart) {
  const R2RScores s = scoreR2R(g, {A}, {A, B, C});
  EXPECT_EQ(s.tlM, 0);
  EXPECT_DOUBLE_EQ(s.neM, 6);
  EXPECT_EQ(s.success, 0);
  // DTW([A], [A, B, C]) = 0 + 3 + 6.
  EXPECT_NEAR(s.ndtw, std::exp(-9.0 / 9.0), 1e-12);
  // A start that is already the goal: success, but SPL 0 (L* / max(TL, L*, 0.01) with L* = 0,
  // as HAMT and the REVERIE evaluator compute it).
  const R2RScores here = scoreR2R(g, {C}, {C, C});
  EXPECT_EQ(here.success, 1);
  EXPECT_DOUBLE_EQ(here.spl, 0);
  EXPECT_THROW(scoreR2R(g, {}, {A, B}), Error);
  EXPECT_THROW(scoreR2R(g, {A}, {}), Error);
}

TEST_F(MetricsTest, CustomThreshold) {
  const R2RScores s = scoreR2R(g, {A, B}, {A, B, C}, 3.5);
  EXPECT_EQ(s.success, 1);
  EXPECT_NEAR(s.ndtw, std::exp(-dtwM(g, {A, B}, {A, B, C}) / (3 * 3.5)), 1e-12);
}

TEST_F(MetricsTest, Reverie) {
  // The goal object is visible from C and E.
  const std::vector<NodeId> goals{C, E};
  const ReverieScores ok = scoreReverie(g, {A, B, C}, {A, D, C}, goals, 42, 42);
  EXPECT_DOUBLE_EQ(ok.tlM, 6);
  EXPECT_EQ(ok.success, 1);
  EXPECT_EQ(ok.oracleSuccess, 1);
  EXPECT_DOUBLE_EQ(ok.spl, 1);  // L* = d(A, C) = 6
  EXPECT_EQ(ok.rgs, 1);
  EXPECT_DOUBLE_EQ(ok.rgspl, 1);
  // Success by visibility: E is 3 m past C but sees the object.
  const ReverieScores far = scoreReverie(g, {A, B, C, E}, {A, B, C}, goals, 7, 42);
  EXPECT_EQ(far.success, 1);
  EXPECT_DOUBLE_EQ(far.spl, 6.0 / 9.0);
  EXPECT_EQ(far.rgs, 0);
  EXPECT_EQ(far.rgspl, 0);
  // Passing by a goal node and leaving: oracle only. RGS does not need navigation success.
  const ReverieScores passed = scoreReverie(g, {A, B, C, B}, {A, B, C}, goals, 42, 42);
  EXPECT_EQ(passed.success, 0);
  EXPECT_EQ(passed.oracleSuccess, 1);
  EXPECT_EQ(passed.spl, 0);
  EXPECT_EQ(passed.rgs, 1);
  EXPECT_DOUBLE_EQ(passed.rgspl, 6.0 / 9.0);
  // B is within 3 m of C but does not see the object: no success.
  const ReverieScores near = scoreReverie(g, {A, B}, {A, B, C}, goals, 42, 42);
  EXPECT_EQ(near.success, 0);
  EXPECT_EQ(near.oracleSuccess, 0);
}

TEST(MetricsInvariants, RandomTrajectories) {
  Rng rng(2024);
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 18;
    std::vector<test::NodeSpec> nodes;
    std::vector<std::pair<int, int>> edges;
    for (int i = 0; i < n; ++i) {
      nodes.push_back({"p" + std::to_string(i), rng.uniform() * 15, rng.uniform() * 15, 0});
      if (i > 0) edges.emplace_back(static_cast<int>(rng.uniformInt(0, i - 1)), i);
    }
    for (int k = 0; k < 10; ++k) {
      const int a = static_cast<int>(rng.uniformInt(0, n - 1)),
                b = static_cast<int>(rng.uniformInt(0, n - 1));
      if (a != b) edges.emplace_back(a, b);
    }
    const graph::NavGraph g = graph::NavGraph::build(test::makeScan("inv", nodes, edges));
    for (int ep = 0; ep < 60; ++ep) {
      const NodeId s = static_cast<NodeId>(rng.uniformInt(0, n - 1));
      const NodeId t = static_cast<NodeId>(rng.uniformInt(0, n - 1));
      const auto reference = g.shortestPath(s, t);
      std::vector<NodeId> walk{s};
      const int64_t moves = rng.uniformInt(0, 10);
      for (int64_t k = 0; k < moves; ++k) {
        const auto nb = g.neighbours(walk.back());
        if (rng.uniform() < 0.2) {
          walk.push_back(walk.back());  // turning in place
        } else {
          walk.push_back(
              nb[static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(nb.size()) - 1))]);
        }
      }
      const R2RScores sc = scoreR2R(g, walk, reference);
      ASSERT_LE(sc.spl, sc.success + 1e-12);
      ASSERT_LE(sc.success, sc.oracleSuccess);
      ASSERT_GE(sc.ndtw, 0);
      ASSERT_LE(sc.ndtw, 1);
      ASSERT_GE(sc.cls, 0);
      ASSERT_LE(sc.cls, 1);
      ASSERT_LE(sc.sdtw, sc.ndtw);
      ASSERT_GE(sc.tlM + 1e-9, g.distanceM(s, walk.back()));
      ASSERT_EQ(sc.success, sc.neM < 3.0 ? 1.0 : 0.0);
      if (walk == reference) {
        ASSERT_NEAR(sc.ndtw, 1, 1e-12);
        ASSERT_NEAR(sc.cls, 1, 1e-12);
        ASSERT_NEAR(sc.spl, 1, 1e-12);
      }
      // Following the shortest path is as good as any route.
      const R2RScores best = scoreR2R(g, reference, reference);
      ASSERT_GE(best.spl + 1e-12, sc.spl);
    }
  }
}

}  // namespace
}  // namespace winnav::eval
