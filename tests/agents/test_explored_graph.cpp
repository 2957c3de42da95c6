// The explored graph of a global action space: jump-back routes are chains of real graph edges
// over visited viewpoints, the connectivity mask is symmetric with self-loops and blocks
// non-adjacent history nodes, and jump-backs are remembered as oscillation penalties.
#include <gtest/gtest.h>

#include "TestUtil.h"
#include "winnav/agents/ExploredGraph.h"
#include "winnav/core/Error.h"

namespace winnav::agents {
namespace {

// A corridor a-b-c-d with a side room e off b: a(0,0) b(2,0) c(4,0) d(6,0) e(2,2).
graph::NavGraph corridor() {
  return graph::NavGraph::build(test::makeScan(
      "corridor", {{"a", 0, 0, 0}, {"b", 2, 0, 0}, {"c", 4, 0, 0}, {"d", 6, 0, 0}, {"e", 2, 2, 0}},
      {{0, 1}, {1, 2}, {2, 3}, {1, 4}}));
}

graph::NodeId node(const graph::NavGraph& g, const char* id) { return *g.find(id); }

TEST(ExploredGraph, AJumpBackExpandsIntoGraphEdgesOverVisitedNodes) {
  const graph::NavGraph g = corridor();
  ExploredGraph e(g);
  for (const char* v : {"a", "b", "e", "b", "c", "d"}) e.visit(node(g, v));
  EXPECT_EQ(e.visited().size(), 5u);  // b twice: one history node
  EXPECT_EQ(e.historyIndex(node(g, "e")), 2);
  // From d back to e: d -> c -> b -> e, every hop an edge.
  const auto route = e.route(node(g, "d"), node(g, "e"));
  ASSERT_EQ(route, (std::vector<graph::NodeId>{node(g, "c"), node(g, "b"), node(g, "e")}));
  graph::NodeId at = node(g, "d");
  for (graph::NodeId hop : route) {
    EXPECT_TRUE(g.isEdge(at, hop));
    at = hop;
  }
  EXPECT_TRUE(e.route(node(g, "c"), node(g, "c")).empty());
  // Only visited nodes carry a route.
  ExploredGraph partial(g);
  partial.visit(node(g, "a"));
  partial.visit(node(g, "b"));
  EXPECT_THROW(partial.route(node(g, "a"), node(g, "d")), Error);
  EXPECT_EQ(partial.route(node(g, "b"), node(g, "a")), (std::vector<graph::NodeId>{node(g, "a")}));
}

TEST(ExploredGraph, ConnectivityMaskBlocksNonAdjacentHistoryNodes) {
  const graph::NavGraph g = corridor();
  ExploredGraph e(g);
  for (const char* v : {"a", "b", "c", "e"}) e.visit(node(g, v));
  const auto m = e.connectivityMask();
  ASSERT_EQ(m.size(), 16u);
  const std::vector<uint8_t> expected = {
      // a  b  c  e
      1, 1, 0, 0,  // a
      1, 1, 1, 1,  // b
      0, 1, 1, 0,  // c
      0, 1, 0, 1,  // e
  };
  EXPECT_EQ(m, expected);
}

TEST(ExploredGraph, JumpBacksBecomeOscillationPenalties) {
  const graph::NavGraph g = corridor();
  ExploredGraph e(g);
  for (const char* v : {"a", "b", "c"}) e.visit(node(g, v));
  EXPECT_EQ(e.oscillationPenalty(node(g, "a"), node(g, "c")), 0.0);
  e.recordJumpBack(node(g, "c"), node(g, "a"));
  e.recordJumpBack(node(g, "c"), node(g, "a"));
  EXPECT_EQ(e.oscillationPenalty(node(g, "a"), node(g, "c")), 200.0);  // back at a, going to c again
  EXPECT_EQ(e.oscillationPenalty(node(g, "c"), node(g, "a")), 0.0);
  EXPECT_EQ(e.oscillationPenalty(node(g, "a"), node(g, "d"), 10.0), 0.0);  // d unvisited
  e.visit(node(g, "d"));  // new nodes keep the old counts
  EXPECT_EQ(e.oscillationPenalty(node(g, "a"), node(g, "c"), 1.0), 2.0);
  EXPECT_THROW(e.visit(99), Error);
}

}  // namespace
}  // namespace winnav::agents
