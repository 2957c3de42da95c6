#include <algorithm>
#include <cmath>
#include <set>

#include "TestUtil.h"
#include "winnav/core/Angles.h"
#include "winnav/core/Rng.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/sim/CandidateTable.h"
#include "winnav/sim/Navigation.h"

namespace winnav::sim {
namespace {

using graph::NavGraph;
using graph::NodeId;

/// A neighbour of the centre: heading (degrees, from +y towards +x), horizontal distance, dz.
struct Spoke {
  double headingDeg;
  double dist;
  double dz = 0;
};

/// Node 0 at the origin joined to one node per spoke (node k + 1).
NavGraph star(const std::vector<Spoke>& spokes) {
  std::vector<test::NodeSpec> nodes{{"centre", 0, 0, 0}};
  std::vector<std::pair<int, int>> edges;
  for (size_t k = 0; k < spokes.size(); ++k) {
    const double h = degToRad(spokes[k].headingDeg);
    nodes.push_back({"s" + std::to_string(k), spokes[k].dist * std::sin(h),
                     spokes[k].dist * std::cos(h), spokes[k].dz});
    edges.emplace_back(0, static_cast<int>(k + 1));
  }
  return NavGraph::build(test::makeScan("star", nodes, edges));
}

std::vector<NodeId> nodesOf(const std::vector<NavigableLocation>& locs) {
  std::vector<NodeId> out;
  for (const auto& l : locs) out.push_back(l.node);
  return out;
}

float angular(const NavigableLocation& l) {
  return std::sqrt(l.relHeadingRad * l.relHeadingRad + l.relElevationRad * l.relElevationRad);
}

TEST(Navigable, StayFirstAndHorizontalFieldOfView) {
  const NavGraph g = star({{39, 2}, {41, 2}, {-39, 2}, {-41, 2}, {180, 2}});
  std::vector<NavigableLocation> out;
  computeNavigable(g, 0, 0.0, 0.0, CameraConfig{}, out);
  ASSERT_GE(out.size(), 1u);
  EXPECT_EQ(out[0].node, 0);
  EXPECT_EQ(out[0].relHeadingRad, 0.f);
  EXPECT_EQ(out[0].relElevationRad, 0.f);
  EXPECT_EQ(out[0].relDistanceM, 0.f);
  // ±39° inside, ±41° and behind outside; equal angles keep graph order.
  EXPECT_THAT(nodesOf(out), ::testing::ElementsAre(0, 1, 3));
  EXPECT_NEAR(out[1].relHeadingRad, degToRad(39), 1e-5);
  EXPECT_NEAR(out[2].relHeadingRad, degToRad(-39), 1e-5);
  EXPECT_NEAR(out[1].relDistanceM, 2.0, 1e-5);

  // The same spokes seen from heading 41°: spoke 41° is straight ahead, 39° at −2°.
  computeNavigable(g, 0, degToRad(41), 0.0, CameraConfig{}, out);
  EXPECT_THAT(nodesOf(out), ::testing::ElementsAre(0, 2, 1));

  // Without restricted navigation every neighbour is navigable.
  CameraConfig open;
  open.restrictedNavigation = false;
  computeNavigable(g, 0, 0.0, 0.0, open, out);
  EXPECT_EQ(out.size(), 6u);
}

TEST(Navigable, NeighbourAtTheFieldOfViewEdge) {
  // The test is cos(horizontal angle) >= cos(40°): a hair inside the edge counts, a hair
  // outside does not, on both sides and from a heading that wraps around 0.
  const NavGraph g = star({{39.99, 3}, {40.01, 3}, {-39.99, 3}, {-40.01, 3}});
  std::vector<NavigableLocation> out;
  computeNavigable(g, 0, 0.0, 0.0, CameraConfig{}, out);
  EXPECT_THAT(nodesOf(out), ::testing::UnorderedElementsAre(0, 1, 3));
  // Heading 350°: the spokes at 39.99° and 40.01° are now 49.99° and 50.01° away, -39.99° is
  // 29.99° away and -40.01° 30.01° away.
  computeNavigable(g, 0, degToRad(350), 0.0, CameraConfig{}, out);
  EXPECT_THAT(nodesOf(out), ::testing::ElementsAre(0, 3, 4));
}

TEST(Navigable, WiderCameraWidensTheFieldOfView) {
  const NavGraph g = star({{50, 2}});
  CameraConfig wide;
  wide.widthPx = 960;  // half HFOV = 60°
  std::vector<NavigableLocation> out;
  computeNavigable(g, 0, 0.0, 0.0, CameraConfig{}, out);
  EXPECT_EQ(out.size(), 1u);
  computeNavigable(g, 0, 0.0, 0.0, wide, out);
  EXPECT_EQ(out.size(), 2u);
}

TEST(Navigable, ElevationNeverFilters) {
  // 1 m ahead and 5 m up: far above any vertical field of view, still navigable in all rows.
  const NavGraph g = star({{0, 1, 5}});
  const double expectedElevation = std::atan2(5.0, 1.0);
  for (int row = 0; row < 3; ++row) {
    const double camElevation = (row - 1) * kViewIncrementRad;
    std::vector<NavigableLocation> out;
    computeNavigable(g, 0, 0.0, camElevation, CameraConfig{}, out);
    ASSERT_EQ(out.size(), 2u) << row;
    EXPECT_NEAR(out[1].relElevationRad, expectedElevation - camElevation, 1e-5) << row;
    EXPECT_NEAR(out[1].relHeadingRad, 0.0, 1e-6);
    EXPECT_NEAR(out[1].relDistanceM, std::sqrt(26.0), 1e-5);
  }
}

TEST(Navigable, SortedByAngularDistance) {
  // Angular distances from heading 0, elevation 0: spoke0 20°, spoke1 ≈ sqrt(5² + 25²),
  // spoke2 10°, spoke3 −30°.
  const double dz = 2 * std::tan(degToRad(25));
  const NavGraph g = star({{20, 3}, {-5, 2, dz}, {10, 4}, {-30, 1}});
  std::vector<NavigableLocation> out;
  computeNavigable(g, 0, 0.0, 0.0, CameraConfig{}, out);
  EXPECT_THAT(nodesOf(out), ::testing::ElementsAre(0, 3, 1, 2, 4));
  for (size_t k = 2; k < out.size(); ++k) EXPECT_LE(angular(out[k - 1]), angular(out[k]));
  EXPECT_NEAR(out[3].relElevationRad, degToRad(25), 1e-5);
  // Looking up 30°, spoke1 (25° up) becomes the nearest.
  computeNavigable(g, 0, 0.0, kViewIncrementRad, CameraConfig{}, out);
  EXPECT_EQ(out[1].node, 2);
}

TEST(Navigable, TiesKeepGraphOrder) {
  std::vector<NavigableLocation> out;
  computeNavigable(star({{-15, 2}, {15, 2}}), 0, 0.0, 0.0, CameraConfig{}, out);
  EXPECT_THAT(nodesOf(out), ::testing::ElementsAre(0, 1, 2));
  computeNavigable(star({{15, 2}, {-15, 2}}), 0, 0.0, 0.0, CameraConfig{}, out);
  EXPECT_THAT(nodesOf(out), ::testing::ElementsAre(0, 1, 2));
}

TEST(Navigable, RelativeHeadingWrapsIntoPlusMinusPi) {
  std::vector<NavigableLocation> out;
  // Camera at 330°, neighbour at 5°: +35°, not −325°.
  computeNavigable(star({{5, 2}}), 0, degToRad(330), 0.0, CameraConfig{}, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[1].relHeadingRad, degToRad(35), 1e-5);
  // Camera at 0°, neighbour at 355°: −5°.
  computeNavigable(star({{355, 2}}), 0, 0.0, 0.0, CameraConfig{}, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[1].relHeadingRad, degToRad(-5), 1e-5);
  // Behind-left with an open camera: 200° seen from 10° is −170°.
  CameraConfig open;
  open.restrictedNavigation = false;
  computeNavigable(star({{200, 2}, {160, 2}}), 0, degToRad(10), 0.0, open, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_NEAR(out[1].relHeadingRad, degToRad(150), 1e-5);
  EXPECT_NEAR(out[2].relHeadingRad, degToRad(-170), 1e-5);
  for (const auto& l : out) {
    EXPECT_LE(std::abs(l.relHeadingRad), kPi + 1e-6);
  }
}

TEST(Navigable, DistanceIsThreeDimensional) {
  std::vector<NavigableLocation> out;
  computeNavigable(star({{0, 4, 3}}), 0, 0.0, 0.0, CameraConfig{}, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[1].relDistanceM, 5.0, 1e-5);
  EXPECT_NEAR(out[1].relElevationRad, std::atan2(3.0, 4.0), 1e-5);
}

TEST(Navigable, StraightAboveIsInEveryView) {
  const NavGraph g = star({{0, 0, 3}});
  std::vector<NavigableLocation> out;
  for (int ix = 0; ix < kNumViews; ++ix) {
    computeNavigable(g, 0, viewHeadingRad(ix), viewElevationRad(ix), CameraConfig{}, out);
    ASSERT_EQ(out.size(), 2u) << ix;
    EXPECT_NEAR(out[1].relElevationRad, kPi / 2 - viewElevationRad(ix), 1e-5);
  }
}

// ---- candidates ----

/// Straightforward re-implementation of make_candidate: for each view, its navigable list;
/// keep the minimal angular distance, earliest view on ties; order of first appearance.
struct RefCand {
  NodeId node;
  int view;
  int navIndex;
  float dist;
  float heading, elevation;
};
std::vector<RefCand> referenceCandidates(const NavGraph& g, NodeId node, const CameraConfig& cam) {
  std::vector<RefCand> out;
  std::vector<NavigableLocation> locs;
  for (int ix = 0; ix < kNumViews; ++ix) {
    computeNavigable(g, node, viewHeadingRad(ix), viewElevationRad(ix), cam, locs);
    for (size_t j = 1; j < locs.size(); ++j) {
      const float d = angular(locs[j]);
      RefCand c{locs[j].node,
                ix,
                static_cast<int>(j),
                d,
                static_cast<float>(viewHeadingRad(ix) + locs[j].relHeadingRad),
                static_cast<float>(viewElevationRad(ix) + locs[j].relElevationRad)};
      bool found = false;
      for (auto& e : out) {
        if (e.node == c.node) {
          found = true;
          if (d < e.dist) e = c;
        }
      }
      if (!found) out.push_back(c);
    }
  }
  return out;
}

NavGraph randomGraph(uint64_t seed, int n, double density) {
  Rng rng(seed);
  std::vector<test::NodeSpec> nodes;
  for (int i = 0; i < n; ++i) {
    nodes.push_back(
        {"v" + std::to_string(i), rng.uniform() * 10, rng.uniform() * 10, rng.uniform() * 2 - 1});
  }
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (rng.uniform() < density) edges.emplace_back(i, j);
    }
  }
  return NavGraph::build(test::makeScan("rand" + std::to_string(seed), nodes, edges));
}

TEST(Candidates, DueEastAttachesToView15) {
  const NavGraph g = star({{90, 3}});
  std::vector<Candidate> out;
  computeCandidates(g, 0, CameraConfig{}, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].node, 1);
  EXPECT_EQ(out[0].pointId, 15);
  EXPECT_EQ(out[0].navIndex, 1);
  EXPECT_NEAR(out[0].headingRad, kPi / 2, 1e-5);
  EXPECT_NEAR(out[0].elevationRad, 0.0, 1e-6);
  EXPECT_NEAR(out[0].angularDistanceRad, 0.0, 1e-5);
}

TEST(Candidates, AttachToNearestViewWithAbsoluteAngles) {
  // 95° and 10° up: seen from views at 60°, 90°, 120°; nearest is heading 90° (step 3) on the
  // horizon row (10° away, against 20° and 40° for the other rows).
  const double up10 = 2 * std::tan(degToRad(10));
  // 248° and 20° down: seen from 210°, 240°, 270°; nearest is 240° (step 8) on the lower row
  // (rel elevation +10° there, −20° on the horizon row).
  const double down20 = -2 * std::tan(degToRad(20));
  const NavGraph g = star({{95, 2, up10}, {248, 2, down20}});
  std::vector<Candidate> out;
  computeCandidates(g, 0, CameraConfig{}, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].node, 1);
  EXPECT_EQ(out[0].pointId, 12 + 3);
  EXPECT_NEAR(out[0].headingRad, degToRad(95), 1e-5);
  EXPECT_NEAR(out[0].elevationRad, degToRad(10), 1e-5);
  EXPECT_NEAR(out[0].angularDistanceRad, std::hypot(degToRad(5), degToRad(10)), 1e-5);
  EXPECT_EQ(out[1].node, 2);
  EXPECT_EQ(out[1].pointId, 0 + 8);
  EXPECT_NEAR(out[1].headingRad, degToRad(248), 1e-5);
  EXPECT_NEAR(out[1].elevationRad, degToRad(-20), 1e-5);
  EXPECT_NEAR(out[1].angularDistanceRad, std::hypot(degToRad(8), degToRad(10)), 1e-5);
}

TEST(Candidates, OrderOfFirstAppearance) {
  // First appearances in the sweep (row 0 first): 205° in view 6 (180°), 52° in view 1 (30°),
  // 352° in view 0. Graph order is 205°, 52°, 352°; candidate order 352°, 52°, 205°.
  const NavGraph g = star({{205, 2}, {52, 2}, {352, 2}});
  std::vector<Candidate> out;
  computeCandidates(g, 0, CameraConfig{}, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].node, 3);
  EXPECT_EQ(out[1].node, 2);
  EXPECT_EQ(out[2].node, 1);
  // 352° is nearest to view 12 (0°, 8° away): heading 0 + (−8°), not wrapped to 352°.
  EXPECT_EQ(out[0].pointId, 12);
  EXPECT_NEAR(out[0].headingRad, degToRad(-8), 1e-5);
  EXPECT_EQ(out[1].pointId, 14);
  EXPECT_NEAR(out[1].headingRad, degToRad(52), 1e-5);
  EXPECT_EQ(out[2].pointId, 19);
  EXPECT_NEAR(out[2].headingRad, degToRad(205), 1e-5);
}

TEST(Candidates, MatchReferenceOnRandomGraphs) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const NavGraph g = randomGraph(seed, 25, 0.25);
    std::vector<Candidate> out;
    for (NodeId n = 0; n < g.numNodes(); ++n) {
      computeCandidates(g, n, CameraConfig{}, out);
      const auto ref = referenceCandidates(g, n, CameraConfig{});
      // Each neighbour exactly once.
      std::set<NodeId> seen;
      for (const auto& c : out) EXPECT_TRUE(seen.insert(c.node).second);
      const auto nb = g.neighbours(n);
      EXPECT_EQ(seen, std::set<NodeId>(nb.begin(), nb.end()));
      ASSERT_EQ(out.size(), ref.size());
      for (size_t k = 0; k < out.size(); ++k) {
        EXPECT_EQ(out[k].node, ref[k].node);
        EXPECT_EQ(out[k].pointId, ref[k].view);
        EXPECT_EQ(out[k].navIndex, ref[k].navIndex);
        EXPECT_FLOAT_EQ(out[k].angularDistanceRad, ref[k].dist);
        EXPECT_NEAR(out[k].headingRad, ref[k].heading, 1e-5);
        EXPECT_NEAR(out[k].elevationRad, ref[k].elevation, 1e-5);
        // Minimal over all views.
        std::vector<NavigableLocation> locs;
        for (int ix = 0; ix < kNumViews; ++ix) {
          computeNavigable(g, n, viewHeadingRad(ix), viewElevationRad(ix), CameraConfig{}, locs);
          for (size_t j = 1; j < locs.size(); ++j) {
            if (locs[j].node == out[k].node) {
              EXPECT_GE(angular(locs[j]), out[k].angularDistanceRad);
              if (ix < out[k].pointId) EXPECT_GT(angular(locs[j]), out[k].angularDistanceRad);
            }
          }
        }
      }
    }
  }
}

TEST(Candidates, TableMatchesDirectComputation) {
  std::vector<NavGraph> graphs;
  graphs.push_back(randomGraph(11, 20, 0.3));
  graphs.push_back(randomGraph(12, 15, 0.4));
  const graph::GraphSet set = graph::GraphSet::fromGraphs(std::move(graphs));
  const CandidateTable table(set, CameraConfig{}, 2);
  for (int32_t s = 0; s < set.numScans(); ++s) {
    const NavGraph& g = set.graph(s);
    for (NodeId n = 0; n < g.numNodes(); ++n) {
      std::vector<NavigableLocation> locs;
      for (int ix = 0; ix < kNumViews; ++ix) {
        computeNavigable(g, n, viewHeadingRad(ix), viewElevationRad(ix), CameraConfig{}, locs);
        const auto nav = table.scan(s).navigable(n, ix);
        ASSERT_EQ(nav.size() + 1, locs.size());
        for (size_t j = 0; j < nav.size(); ++j) {
          EXPECT_EQ(nav[j].node, locs[j + 1].node);
          EXPECT_EQ(nav[j].relHeadingRad, locs[j + 1].relHeadingRad);
          EXPECT_EQ(nav[j].relElevationRad, locs[j + 1].relElevationRad);
          EXPECT_EQ(nav[j].relDistanceM, locs[j + 1].relDistanceM);
        }
      }
      std::vector<Candidate> cands;
      computeCandidates(g, n, CameraConfig{}, cands);
      const auto cached = table.scan(s).candidates(n);
      ASSERT_EQ(cached.size(), cands.size());
      for (size_t k = 0; k < cands.size(); ++k) {
        EXPECT_EQ(cached[k].node, cands[k].node);
        EXPECT_EQ(cached[k].pointId, cands[k].pointId);
        EXPECT_EQ(cached[k].headingRad, cands[k].headingRad);
        // The navIndex points at this candidate in its view's navigable list.
        const auto nav = table.scan(s).navigable(n, cached[k].pointId);
        ASSERT_GE(cached[k].navIndex, 1);
        EXPECT_EQ(nav[static_cast<size_t>(cached[k].navIndex - 1)].node, cached[k].node);
      }
    }
  }
  EXPECT_GT(table.memoryBytes(), 0u);
}

TEST(Candidates, RebaseSubtractsBaseHeadingOnly) {
  Candidate c;
  c.node = 3;
  c.headingRad = 1.0f;
  c.elevationRad = 0.25f;
  const Candidate r = rebase(c, 2.5);
  EXPECT_FLOAT_EQ(r.headingRad, -1.5f);  // not wrapped
  EXPECT_FLOAT_EQ(r.elevationRad, 0.25f);
  EXPECT_EQ(r.node, 3);
}

}  // namespace
}  // namespace winnav::sim
