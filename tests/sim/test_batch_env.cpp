#include <cmath>

#include "TestUtil.h"
#include "winnav/core/Angles.h"
#include "winnav/core/Rng.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/sim/BatchEnv.h"
#include "winnav/sim/CandidateTable.h"

namespace winnav::sim {
namespace {

using graph::NodeId;
using test::errorMessage;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// n0(0,0) n1(0,2) n2(2,4) n3(2,7) n4(5,7) n5(-2,2) n6(1,-1) n7 isolated.
graph::GraphSet envGraphs() {
  std::vector<graph::NavGraph> graphs;
  graphs.push_back(
      graph::NavGraph::build(test::makeScan("env",
                                            {{"n0", 0, 0, 0},
                                             {"n1", 0, 2, 0},
                                             {"n2", 2, 4, 0},
                                             {"n3", 2, 7, 0},
                                             {"n4", 5, 7, 0},
                                             {"n5", -2, 2, 0},
                                             {"n6", 1, -1, 0},
                                             {"n7", 20, 20, 0}},
                                            {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {1, 5}, {0, 6}})));
  return graph::GraphSet::fromGraphs(std::move(graphs));
}

Episode makeEpisode(const graph::NavGraph& g, std::vector<NodeId> path, double heading,
                    int32_t scanIndex = 0) {
  Episode ep;
  ep.instrId = "e" + std::to_string(path.front()) + "_" + std::to_string(path.back());
  ep.scanIndex = scanIndex;
  ep.path = path;
  ep.start = path.front();
  ep.goal = path.size() > 1 ? path.back() : graph::kInvalidNode;
  ep.headingRad = heading;
  (void)g;
  return ep;
}

double trajectoryLength(const graph::NavGraph& g, const std::vector<TrajectoryPoint>& t) {
  double total = 0;
  for (size_t k = 1; k < t.size(); ++k) {
    EXPECT_TRUE(g.isEdge(t[k - 1].node, t[k].node)) << k;
    total += graph::euclideanM(g.position(t[k - 1].node), g.position(t[k].node));
  }
  return total;
}

class BatchEnvTest : public ::testing::Test {
 protected:
  graph::GraphSet graphs = envGraphs();
  CandidateTable tables{graphs};
  const graph::NavGraph& g = graphs.graph(0);
};

TEST_F(BatchEnvTest, ResetSnapsHeadingAndStartsTrajectory) {
  EnvConfig cfg;
  cfg.batchSize = 3;
  BatchEnv env(graphs, tables, cfg);
  const Episode ep = makeEpisode(g, {0, 1, 2, 3}, 1.0);  // 57.3° → 60°
  env.reset({&ep});
  const auto& obs = env.observation();
  EXPECT_EQ(env.numActive(), 1);
  EXPECT_TRUE(obs.active[0]);
  EXPECT_FALSE(obs.active[1]);
  EXPECT_EQ(obs.node[0], 0);
  EXPECT_EQ(obs.viewIndex[0], 14);
  EXPECT_NEAR(obs.headingRad[0], kViewIncrementRad * 2, 1e-6);
  EXPECT_EQ(obs.elevationRad[0], 0.f);
  ASSERT_EQ(env.trajectory(0).size(), 1u);
  EXPECT_EQ(env.trajectory(0)[0].node, 0);
  EXPECT_NEAR(env.trajectory(0)[0].headingRad, kViewIncrementRad * 2, 1e-6);
  EXPECT_NEAR(obs.distanceToGoalM[0], g.distanceM(0, 3), 1e-5);
  EXPECT_EQ(obs.maxCandidates, graphs.maxDegree());
  // Candidates are the table's, re-based on the agent heading.
  const auto cands = tables.scan(0).candidates(0);
  ASSERT_EQ(obs.numCandidates[0], static_cast<int32_t>(cands.size()));
  for (size_t c = 0; c < cands.size(); ++c) {
    EXPECT_EQ(obs.candNode[c], cands[c].node);
    EXPECT_EQ(obs.candPointId[c], cands[c].pointId);
    EXPECT_NEAR(obs.candHeadingRad[c], cands[c].headingRad - 2 * kViewIncrementRad, 1e-6);
    EXPECT_EQ(obs.candElevationRad[c], cands[c].elevationRad);
  }
  // Teacher points at the next hop.
  ASSERT_GE(obs.teacherAction[0], 0);
  EXPECT_EQ(obs.candNode[obs.teacherAction[0]], 1);
  std::vector<const Episode*> tooMany(4, &ep);
  EXPECT_THROW(env.reset(tooMany), Error);
}

TEST_F(BatchEnvTest, FollowingTheTeacherReachesTheGoalOnAShortestPath) {
  EnvConfig cfg;
  cfg.batchSize = 2;
  cfg.maxActions = 20;
  BatchEnv env(graphs, tables, cfg);
  // The reference detours (n5 → n1 → n2 → n3 → n4); the teacher takes the shortest route.
  const Episode a = makeEpisode(g, {5, 1, 2, 3, 4}, 0.0);
  const Episode b = makeEpisode(g, {6, 0, 1}, 3.0);
  env.reset({&a, &b});
  const auto& obs = env.observation();
  int guard = 0;
  while (!env.allDone() && guard++ < 50) {
    std::vector<int32_t> actions{obs.teacherAction[0], obs.teacherAction[1]};
    env.step(actions.data());
  }
  ASSERT_TRUE(env.allDone());
  const auto& ta = env.trajectory(0);
  const auto& tb = env.trajectory(1);
  EXPECT_EQ(ta.back().node, 4);
  EXPECT_EQ(tb.back().node, 1);
  EXPECT_NEAR(trajectoryLength(g, ta), g.distanceM(5, 4), 1e-9);
  EXPECT_NEAR(trajectoryLength(g, tb), g.distanceM(6, 1), 1e-9);
  EXPECT_EQ(env.actionsTaken(0), 4 + 1);  // four moves and the stop
  EXPECT_EQ(env.actionsTaken(1), 2 + 1);
}

TEST_F(BatchEnvTest, TeacherStopsAtGoalAndWithoutGoal) {
  EnvConfig cfg;
  cfg.batchSize = 2;
  BatchEnv env(graphs, tables, cfg);
  const Episode noGoal = makeEpisode(g, {2}, 0.0);
  const Episode atGoal = makeEpisode(g, {3, 3}, 0.0);
  env.reset({&noGoal, &atGoal});
  EXPECT_EQ(env.observation().teacherAction[0], kStopAction);
  EXPECT_EQ(env.observation().distanceToGoalM[0], 0.f);
  EXPECT_EQ(env.observation().teacherAction[1], kStopAction);
  EXPECT_EQ(env.observation().distanceToGoalM[1], 0.f);
}

TEST_F(BatchEnvTest, HeadingAfterAMoveIsTheAttachedView) {
  EnvConfig cfg;
  cfg.batchSize = 1;
  cfg.maxActions = 30;
  BatchEnv env(graphs, tables, cfg);
  const Episode ep = makeEpisode(g, {0, 1}, 4.0);
  env.reset({&ep});
  const auto& obs = env.observation();
  Rng rng(5);
  for (int k = 0; k < 12; ++k) {
    const int32_t n = obs.numCandidates[0];
    ASSERT_GT(n, 0);
    const int32_t a = static_cast<int32_t>(rng.uniformInt(0, n - 1));
    const NodeId target = obs.candNode[a];
    const int32_t view = obs.candPointId[a];
    env.step(&a);
    EXPECT_EQ(obs.node[0], target);
    EXPECT_EQ(obs.viewIndex[0], view);
    EXPECT_NEAR(obs.headingRad[0], viewHeadingRad(view), 1e-6);
    EXPECT_NEAR(obs.elevationRad[0], viewElevationRad(view), 1e-6);
    EXPECT_EQ(env.trajectory(0).back().node, target);
    EXPECT_NEAR(env.trajectory(0).back().headingRad, viewHeadingRad(view), 1e-6);
    EXPECT_NEAR(env.trajectory(0).back().elevationRad, viewElevationRad(view), 1e-6);
  }
  EXPECT_EQ(env.trajectory(0).size(), 13u);
}

TEST_F(BatchEnvTest, DueEastMoveFacesEast) {
  EnvConfig cfg;
  cfg.batchSize = 1;
  BatchEnv env(graphs, tables, cfg);
  const Episode ep = makeEpisode(g, {3, 4}, 0.0);
  env.reset({&ep});
  const NodeId target = 4;  // due east of n3
  env.stepTo(&target);
  EXPECT_EQ(env.observation().viewIndex[0], 15);
  EXPECT_NEAR(env.observation().headingRad[0], kPi / 2, 1e-6);
}

TEST_F(BatchEnvTest, StepRoutesExpandsAMultiHopMoveIntoGraphEdges) {
  EnvConfig cfg;
  cfg.batchSize = 2;
  BatchEnv env(graphs, tables, cfg);
  const Episode a = makeEpisode(g, {6, 0}, 0.0);
  const Episode b = makeEpisode(g, {5, 1}, 0.0);
  env.reset({&a, &b});
  // A route given hop by hop (a planner over its explored graph), and a stop.
  env.stepRoutes({{0, 1, 2}, {}});
  std::vector<NodeId> nodes;
  for (const auto& p : env.trajectory(0)) nodes.push_back(p.node);
  EXPECT_THAT(nodes, ElementsAre(6, 0, 1, 2));
  EXPECT_NEAR(trajectoryLength(g, env.trajectory(0)), std::sqrt(2.0) + 2 + std::sqrt(8.0), 1e-9);  // n6-n0-n1-n2
  EXPECT_EQ(env.actionsTaken(0), 1);
  EXPECT_EQ(env.observation().node[0], 2);
  EXPECT_FALSE(env.observation().active[1]);
  // A route that is not a chain of edges throws and moves nothing.
  EXPECT_THAT(errorMessage([&] { env.stepRoutes({{3, 4, 0}, {}}); }), HasSubstr("is not an edge"));
  EXPECT_EQ(env.observation().node[0], 2);
  EXPECT_EQ(env.trajectory(0).size(), 4u);
  EXPECT_THAT(errorMessage([&] { env.stepRoutes({{}}); }), HasSubstr("1 routes for a batch of 2"));
}

TEST_F(BatchEnvTest, MultiHopStepToRecordsEveryHop) {
  EnvConfig cfg;
  cfg.batchSize = 2;
  BatchEnv env(graphs, tables, cfg);
  const Episode a = makeEpisode(g, {6, 0}, 0.0);
  const Episode b = makeEpisode(g, {5, 1}, 0.0);
  env.reset({&a, &b});
  std::vector<NodeId> targets{4, 5};  // item 1 targets its own node: stop
  env.stepTo(targets.data());
  std::vector<NodeId> nodes;
  for (const auto& p : env.trajectory(0)) nodes.push_back(p.node);
  EXPECT_THAT(nodes, ElementsAre(6, 0, 1, 2, 3, 4));
  EXPECT_NEAR(trajectoryLength(g, env.trajectory(0)), g.distanceM(6, 4), 1e-9);
  EXPECT_EQ(env.actionsTaken(0), 1);
  EXPECT_TRUE(env.observation().active[0]);
  EXPECT_FALSE(env.observation().active[1]);
  EXPECT_EQ(env.trajectory(1).size(), 1u);
  // Last hop n3 → n4 is due east.
  EXPECT_NEAR(env.trajectory(0).back().headingRad, kPi / 2, 1e-6);
  // An unreachable target throws.
  targets = {7, graph::kInvalidNode};
  EXPECT_THAT(errorMessage([&] { env.stepTo(targets.data()); }), HasSubstr("not reachable"));
}

TEST_F(BatchEnvTest, MaxActionsEndsEpisodes) {
  EnvConfig cfg;
  cfg.batchSize = 1;
  cfg.maxActions = 2;
  BatchEnv env(graphs, tables, cfg);
  const Episode ep = makeEpisode(g, {0, 4}, 0.0);
  env.reset({&ep});
  const auto& obs = env.observation();
  int32_t a = 0;
  env.step(&a);
  EXPECT_TRUE(obs.active[0]);
  a = 0;
  env.step(&a);
  EXPECT_FALSE(obs.active[0]);
  EXPECT_TRUE(env.allDone());
  EXPECT_EQ(env.actionsTaken(0), 2);
  const size_t len = env.trajectory(0).size();
  EXPECT_EQ(len, 3u);
  // Inactive items ignore their action, even an invalid one.
  a = 99;
  EXPECT_NO_THROW(env.step(&a));
  EXPECT_EQ(env.trajectory(0).size(), len);
}

TEST_F(BatchEnvTest, StopEndsWithoutMoving) {
  EnvConfig cfg;
  cfg.batchSize = 1;
  BatchEnv env(graphs, tables, cfg);
  const Episode ep = makeEpisode(g, {0, 4}, 0.0);
  env.reset({&ep});
  int32_t a = kStopAction;
  env.step(&a);
  EXPECT_TRUE(env.allDone());
  EXPECT_EQ(env.trajectory(0).size(), 1u);
  EXPECT_EQ(env.actionsTaken(0), 1);
}

TEST_F(BatchEnvTest, InvalidActionThrows) {
  EnvConfig cfg;
  cfg.batchSize = 1;
  BatchEnv env(graphs, tables, cfg);
  const Episode ep = makeEpisode(g, {0, 4}, 0.0);
  env.reset({&ep});
  int32_t a = env.observation().numCandidates[0];
  EXPECT_THAT(errorMessage([&] { env.step(&a); }), HasSubstr("not a candidate index"));
  a = -2;
  EXPECT_THAT(errorMessage([&] { env.step(&a); }), HasSubstr("not a candidate index"));
}

TEST(EnvConfig, Validation) {
  EnvConfig cfg;
  EXPECT_NO_THROW(cfg.validate());
  cfg.batchSize = 0;
  EXPECT_THROW(cfg.validate(), Error);
  cfg = EnvConfig{};
  cfg.maxActions = 0;
  EXPECT_THROW(cfg.validate(), Error);
}

// A batch of N gives the same trajectories as N environments of batch size 1.
TEST(BatchEnvEquivalence, BatchedEqualsSingles) {
  std::vector<graph::NavGraph> built;
  for (uint64_t s = 0; s < 2; ++s) {
    Rng rng(100 + s);
    const int n = 20;
    std::vector<test::NodeSpec> nodes;
    std::vector<std::pair<int, int>> edges;
    for (int i = 0; i < n; ++i) {
      nodes.push_back(
          {"v" + std::to_string(i), rng.uniform() * 12, rng.uniform() * 12, rng.uniform() * 0.5});
      if (i > 0) edges.emplace_back(static_cast<int>(rng.uniformInt(0, i - 1)), i);  // tree
    }
    for (int k = 0; k < 15; ++k) {
      const int a = static_cast<int>(rng.uniformInt(0, n - 1));
      const int b = static_cast<int>(rng.uniformInt(0, n - 1));
      if (a != b) edges.emplace_back(a, b);
    }
    built.push_back(
        graph::NavGraph::build(test::makeScan("scan" + std::to_string(s), nodes, edges)));
  }
  const graph::GraphSet graphs = graph::GraphSet::fromGraphs(std::move(built));
  const CandidateTable tables(graphs);
  constexpr int kEpisodes = 10;
  std::vector<Episode> episodes;
  Rng pick(9);
  for (int i = 0; i < kEpisodes; ++i) {
    const int32_t scan = static_cast<int32_t>(i % 2);
    const auto& g = graphs.graph(scan);
    const NodeId a = static_cast<NodeId>(pick.uniformInt(0, g.numNodes() - 1));
    const NodeId b = static_cast<NodeId>(pick.uniformInt(0, g.numNodes() - 1));
    Episode ep = makeEpisode(g, g.shortestPath(a, b), pick.uniform() * 7 - 0.5, scan);
    if (ep.path.size() == 1) ep.path.push_back(ep.path[0]), ep.goal = ep.start;
    episodes.push_back(ep);
  }
  auto policy = [](Rng& rng, const BatchObservation& obs, int32_t b) {
    if (rng.uniform() < 0.1 || obs.numCandidates[b] == 0) return kStopAction;
    if (rng.uniform() < 0.3) return obs.teacherAction[b];
    return static_cast<int32_t>(rng.uniformInt(0, obs.numCandidates[b] - 1));
  };
  EnvConfig cfg;
  cfg.maxActions = 7;
  cfg.batchSize = kEpisodes;
  BatchEnv batched(graphs, tables, cfg);
  std::vector<const Episode*> ptrs;
  for (const auto& e : episodes) ptrs.push_back(&e);
  batched.reset(ptrs);
  std::vector<Rng> rngs;
  for (int i = 0; i < kEpisodes; ++i) rngs.push_back(Rng::forItem(3, i));
  std::vector<int32_t> actions(kEpisodes);
  while (!batched.allDone()) {
    for (int b = 0; b < kEpisodes; ++b) {
      actions[b] =
          batched.observation().active[b] ? policy(rngs[b], batched.observation(), b) : kStopAction;
    }
    batched.step(actions.data());
  }
  cfg.batchSize = 1;
  for (int i = 0; i < kEpisodes; ++i) {
    BatchEnv single(graphs, tables, cfg);
    single.reset({&episodes[i]});
    Rng rng = Rng::forItem(3, i);
    while (!single.allDone()) {
      int32_t a = policy(rng, single.observation(), 0);
      single.step(&a);
    }
    const auto& x = batched.trajectory(i);
    const auto& y = single.trajectory(0);
    ASSERT_EQ(x.size(), y.size()) << i;
    for (size_t k = 0; k < x.size(); ++k) {
      EXPECT_EQ(x[k].node, y[k].node) << i << " " << k;
      EXPECT_EQ(x[k].headingRad, y[k].headingRad) << i << " " << k;
      EXPECT_EQ(x[k].elevationRad, y[k].elevationRad) << i << " " << k;
    }
    EXPECT_EQ(batched.actionsTaken(i), single.actionsTaken(0));
  }
}

}  // namespace
}  // namespace winnav::sim

namespace winnav::sim {
namespace {

TEST_F(BatchEnvTest, BadTargetLeavesTheWholeBatchUntouched) {
  EnvConfig cfg;
  cfg.batchSize = 2;
  BatchEnv env(graphs, tables, cfg);
  const Episode a = makeEpisode(g, {0, 1, 2}, 0.0), b = makeEpisode(g, {0, 6}, 0.0);
  env.reset({&a, &b});
  const std::vector<NodeId> targets{2, 7};  // item 1's target (isolated n7) is unreachable
  EXPECT_THROW(env.stepTo(targets.data()), Error);
  EXPECT_EQ(env.trajectory(0).size(), 1u);  // item 0 did not move either
  EXPECT_EQ(env.actionsTaken(0), 0);
  EXPECT_EQ(env.actionsTaken(1), 0);
}

TEST(ViewsTest, NonFiniteAnglesAreRejected) {
  EXPECT_THROW(snapToView(0, std::nan(""), 0), Error);
  EXPECT_THROW(snapToView(0, INFINITY, 0), Error);
  EXPECT_THROW(snapToView(0, 0, -INFINITY), Error);
  EXPECT_THROW(snapToView(0, 0, std::nan("")), Error);
}

TEST(CameraConfigTest, NarrowCameraThatLeavesGapsBetweenViewsIsRejected) {
  // A half field of view under 15° would leave a neighbour between two view headings that no
  // view sees: it could never be reached, and the teacher would stop short of the goal.
  std::vector<graph::NavGraph> built;
  const double h = degToRad(15);
  built.push_back(graph::NavGraph::build(test::makeScan(
      "narrow", {{"c", 0, 0, 0}, {"gap", 2 * std::sin(h), 2 * std::cos(h), 0}}, {{0, 1}})));
  const graph::GraphSet graphs = graph::GraphSet::fromGraphs(std::move(built));
  CameraConfig narrow;
  narrow.vfovRad = 0.3;
  ASSERT_LT(narrow.halfHfovRad(), kViewIncrementRad / 2);
  try {
    const CandidateTable tables(graphs, narrow);
    FAIL() << "a camera with gaps between views was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("half field of view"));
  }
  narrow.restrictedNavigation = false;  // every neighbour in every view: no gaps
  const CandidateTable open(graphs, narrow);
  EXPECT_EQ(open.scan(0).candidates(0).size(), 1u);
}

}  // namespace
}  // namespace winnav::sim
