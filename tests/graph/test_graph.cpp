#include <algorithm>
#include <cmath>
#include <limits>

#include "TestUtil.h"
#include "winnav/core/Rng.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/DatasetPaths.h"

namespace winnav::graph {
namespace {

using test::errorMessage;
using test::makeScan;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Records: r0 (included), r1 (excluded), r2, r3, r4; edges listed out of order on purpose.
io::ScanConnectivity smallScan() {
  return makeScan("small",
                  {{"r0", 0, 0, 0},
                   {"r1", 1, 0, 0, false},
                   {"r2", 3, 4, 0},
                   {"r3", 3, 4, 12},
                   {"r4", -1, 0, 0}},
                  {{4, 0}, {2, 0}, {1, 0}, {3, 2}, {1, 2}});
}

TEST(NavGraph, DropsExcludedNodesAndKeepsFileOrder) {
  const NavGraph g = NavGraph::build(smallScan());
  EXPECT_EQ(g.scan(), "small");
  ASSERT_EQ(g.numNodes(), 4);
  EXPECT_EQ(g.viewpointId(0), "r0");
  EXPECT_EQ(g.viewpointId(1), "r2");
  EXPECT_EQ(g.viewpointId(2), "r3");
  EXPECT_EQ(g.viewpointId(3), "r4");
  EXPECT_FALSE(g.find("r1").has_value());
  EXPECT_FALSE(g.find("nope").has_value());
  EXPECT_EQ(*g.find("r4"), 3);
  EXPECT_EQ(g.numEdges(), 3);  // edges touching r1 are gone
  EXPECT_EQ(g.maxDegree(), 2);
  EXPECT_DOUBLE_EQ(g.position(2).z, 12);
  EXPECT_DOUBLE_EQ(g.cameraHeightM(0), 1.5);
}

TEST(NavGraph, CsrNeighboursSortedWithEuclideanWeights) {
  const NavGraph g = NavGraph::build(smallScan());
  EXPECT_THAT(std::vector<NodeId>(g.neighbours(0).begin(), g.neighbours(0).end()),
              ElementsAre(1, 3));
  EXPECT_THAT(std::vector<NodeId>(g.neighbours(1).begin(), g.neighbours(1).end()),
              ElementsAre(0, 2));
  EXPECT_THAT(std::vector<NodeId>(g.neighbours(2).begin(), g.neighbours(2).end()), ElementsAre(1));
  EXPECT_DOUBLE_EQ(g.neighbourWeightsM(0)[0], 5.0);   // r0-r2: 3-4-5
  EXPECT_DOUBLE_EQ(g.neighbourWeightsM(0)[1], 1.0);   // r0-r4
  EXPECT_DOUBLE_EQ(g.neighbourWeightsM(1)[1], 12.0);  // r2-r3 vertical
  EXPECT_TRUE(g.isEdge(0, 1));
  EXPECT_TRUE(g.isEdge(1, 0));
  EXPECT_FALSE(g.isEdge(0, 2));
  EXPECT_FALSE(g.isEdge(0, 0));
  EXPECT_DOUBLE_EQ(euclideanM({0, 0, 0}, {1, 2, 2}), 3.0);
  EXPECT_TRUE(g.visible(0, 1));
  EXPECT_FALSE(g.visible(0, 2));
}

TEST(NavGraph, DistancesPathsAndNextHop) {
  const NavGraph g = NavGraph::build(smallScan());
  EXPECT_DOUBLE_EQ(g.distanceM(0, 0), 0);
  EXPECT_DOUBLE_EQ(g.distanceM(3, 2), 1 + 5 + 12);
  EXPECT_THAT(g.shortestPath(3, 2), ElementsAre(3, 0, 1, 2));
  EXPECT_THAT(g.shortestPath(2, 3), ElementsAre(2, 1, 0, 3));
  EXPECT_THAT(g.shortestPath(1, 1), ElementsAre(1));
  EXPECT_EQ(g.nextHop(3, 2), 0);
  EXPECT_EQ(g.nextHop(0, 2), 1);
  EXPECT_EQ(g.nextHop(1, 2), 2);
  EXPECT_EQ(g.nextHop(2, 2), kInvalidNode);
}

TEST(NavGraph, UnreachableIsInfinityAndEmptyPath) {
  // Two components: {a, b} and {c}.
  const NavGraph g = NavGraph::build(
      makeScan("split", {{"a", 0, 0, 0}, {"b", 1, 0, 0}, {"c", 5, 0, 0}}, {{0, 1}}));
  EXPECT_EQ(g.distanceM(0, 2), kInf);
  EXPECT_EQ(g.distanceM(2, 1), kInf);
  EXPECT_TRUE(g.shortestPath(0, 2).empty());
  EXPECT_EQ(g.nextHop(0, 2), kInvalidNode);
  EXPECT_DOUBLE_EQ(g.distanceM(1, 0), 1.0);
}

TEST(NavGraph, PrefersShorterMultiHopRoute) {
  // a(0,0) b(5,1) c(10,0) d(5,0.1): a-b-c is 2·sqrt(26) ≈ 10.198 m, a-d-c 2·sqrt(25.01) ≈
  // 10.002 m; the fewer-metres route wins although both have two hops.
  const NavGraph g = NavGraph::build(
      makeScan("route", {{"a", 0, 0, 0}, {"b", 5, 1, 0}, {"c", 10, 0, 0}, {"d", 5, 0.1, 0}},
               {{0, 1}, {1, 2}, {0, 3}, {3, 2}}));
  EXPECT_THAT(g.shortestPath(0, 2), ElementsAre(0, 3, 2));
  EXPECT_NEAR(g.distanceM(0, 2), 2 * std::sqrt(25 + 0.01), 1e-12);
}

TEST(NavGraph, NoIncludedNodesIsAnError) {
  EXPECT_THAT(errorMessage([] {
                NavGraph::build(makeScan("void", {{"a", 0, 0, 0, false}}, {}));
              }),
              HasSubstr("'void'"));
}

// Random graphs against a plain Floyd–Warshall.
TEST(NavGraph, RandomGraphsMatchFloydWarshall) {
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    Rng rng(seed);
    const int n = 30;
    std::vector<test::NodeSpec> nodes;
    for (int i = 0; i < n; ++i) {
      nodes.push_back({"n" + std::to_string(i), rng.uniform() * 20, rng.uniform() * 20,
                       rng.uniform() * 3, rng.uniform() > 0.1});
    }
    std::vector<std::pair<int, int>> edges;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (rng.uniform() < 0.08) edges.emplace_back(i, j);
      }
    }
    const auto scan = makeScan("rand", nodes, edges);
    const NavGraph g = NavGraph::build(scan);
    // Reference on included records only.
    std::vector<int> rec;
    for (int i = 0; i < n; ++i) {
      if (nodes[i].included) rec.push_back(i);
    }
    const int m = static_cast<int>(rec.size());
    ASSERT_EQ(g.numNodes(), m);
    std::vector<double> d(static_cast<size_t>(m * m), kInf);
    for (int a = 0; a < m; ++a) {
      d[a * m + a] = 0;
      for (int b = 0; b < m; ++b) {
        if (scan.viewpoints[rec[a]].unobstructed[rec[b]]) {
          const auto pa = scan.viewpoints[rec[a]].position(),
                     pb = scan.viewpoints[rec[b]].position();
          d[a * m + b] =
              std::sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                        (pa[2] - pb[2]) * (pa[2] - pb[2]));
        }
      }
    }
    for (int k = 0; k < m; ++k)
      for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b)
          d[a * m + b] = std::min(d[a * m + b], d[a * m + k] + d[k * m + b]);

    int64_t edgeCount = 0;
    for (NodeId a = 0; a < m; ++a) {
      const NodeRange nb = g.neighbours(a);
      edgeCount += static_cast<int64_t>(nb.size());
      ASSERT_TRUE(std::is_sorted(nb.begin(), nb.end()));
      for (NodeId b = 0; b < m; ++b) {
        const double got = g.distanceM(a, b);
        const double want = d[a * m + b];
        if (std::isinf(want)) {
          ASSERT_TRUE(std::isinf(got)) << seed << " " << a << " " << b;
          ASSERT_TRUE(g.shortestPath(a, b).empty());
          ASSERT_EQ(g.nextHop(a, b), kInvalidNode);
          continue;
        }
        ASSERT_NEAR(got, want, 1e-9) << seed << " " << a << " " << b;
        ASSERT_DOUBLE_EQ(got, g.distanceM(b, a));  // symmetry
        for (NodeId c = 0; c < m; ++c) {
          if (std::isfinite(g.distanceM(b, c))) {
            ASSERT_LE(g.distanceM(a, c), got + g.distanceM(b, c) + 1e-9);  // triangle
          }
        }
        const auto path = g.shortestPath(a, b);
        ASSERT_FALSE(path.empty());
        ASSERT_EQ(path.front(), a);
        ASSERT_EQ(path.back(), b);
        double length = 0;
        for (size_t k = 1; k < path.size(); ++k) {
          ASSERT_TRUE(g.isEdge(path[k - 1], path[k]));
          length += euclideanM(g.position(path[k - 1]), g.position(path[k]));
        }
        ASSERT_NEAR(length, got, 1e-9);
        if (a != b) {
          const NodeId hop = g.nextHop(a, b);
          ASSERT_EQ(hop, path[1]);
          ASSERT_NEAR(euclideanM(g.position(a), g.position(hop)) + g.distanceM(hop, b), got, 1e-9);
        }
      }
    }
    EXPECT_EQ(edgeCount, 2 * g.numEdges());
  }
}

NavGraph namedGraph(const std::string& scan, int nodes) {
  std::vector<test::NodeSpec> specs;
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < nodes; ++i) {
    specs.push_back({scan + std::to_string(i), static_cast<double>(i), 0, 0});
    if (i > 0) edges.emplace_back(i - 1, i);
  }
  return NavGraph::build(makeScan(scan, specs, edges));
}

TEST(GraphSet, FromGraphsFindRequireAndTotals) {
  std::vector<NavGraph> graphs;
  graphs.push_back(namedGraph("alpha", 3));
  graphs.push_back(namedGraph("beta", 5));
  const GraphSet set = GraphSet::fromGraphs(std::move(graphs));
  EXPECT_EQ(set.numScans(), 2);
  EXPECT_EQ(*set.find("beta"), 1);
  EXPECT_FALSE(set.find("gamma").has_value());
  EXPECT_EQ(set.require("alpha"), 0);
  EXPECT_THAT(errorMessage([&] { set.require("gamma"); }), HasSubstr("unknown scan 'gamma'"));
  EXPECT_EQ(set.numNodes(), 8);
  EXPECT_EQ(set.numEdges(), 2 + 4);
  EXPECT_EQ(set.maxDegree(), 2);
  EXPECT_EQ(set.graph(1).scan(), "beta");
  EXPECT_GT(set.memoryBytes(), 0u);
}

TEST(GraphSet, DuplicateScanRejected) {
  std::vector<NavGraph> graphs;
  graphs.push_back(namedGraph("alpha", 3));
  graphs.push_back(namedGraph("alpha", 2));
  EXPECT_THAT(errorMessage([&] { GraphSet::fromGraphs(std::move(graphs)); }), HasSubstr("'alpha'"));
}

TEST(GraphSetFiles, LoadsDatasetRoot) {
  test::TempDir tmp;
  const auto s1 = makeScan("one", {{"a", 0, 0, 0}, {"b", 0, 2, 0}}, {{0, 1}});
  const auto s2 =
      makeScan("two", {{"c", 0, 0, 0}, {"d", 1, 0, 0, false}, {"e", 3, 4, 0}}, {{0, 2}, {1, 2}});
  test::writeText(tmp.path() / "connectivity" / "one_connectivity.json",
                  test::connectivityJson(s1));
  test::writeText(tmp.path() / "connectivity" / "two_connectivity.json",
                  test::connectivityJson(s2));
  test::writeText(tmp.path() / "connectivity" / "scans.txt", "one\ntwo\n");
  const auto paths = io::DatasetPaths::open(tmp.path());
  const GraphSet all = GraphSet::load(paths, {}, 2);
  ASSERT_EQ(all.numScans(), 2);
  EXPECT_EQ(all.graph(all.require("two")).numNodes(), 2);
  EXPECT_DOUBLE_EQ(all.graph(all.require("two")).distanceM(0, 1), 5.0);
  const GraphSet only = GraphSet::load(paths, {"two"}, 1);
  EXPECT_EQ(only.numScans(), 1);
  EXPECT_FALSE(only.find("one").has_value());
  EXPECT_THAT(errorMessage([&] { GraphSet::load(paths, {"three"}); }),
              HasSubstr("three_connectivity.json"));
}

}  // namespace
}  // namespace winnav::graph
