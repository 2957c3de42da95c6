// BatchEnv promises that stepping allocates nothing. This binary replaces the global operator
// new with a counting one, so the promise is checked on the real allocator path.
#include <atomic>
#include <cstdlib>
#include <new>

#include "TestUtil.h"
#include "winnav/core/Rng.h"
#include "winnav/sim/BatchEnv.h"

namespace {
std::atomic<bool> gCounting{false};
std::atomic<long> gAllocations{0};
}  // namespace

// Every form of new and delete is replaced, so all of them meet the same malloc and free (a
// sanitizer's own operator new freed by ours would be a mismatch).
namespace {
void* countedAlloc(std::size_t size) noexcept {
  if (gCounting.load(std::memory_order_relaxed)) ++gAllocations;
  return std::malloc(size == 0 ? 1 : size);
}
}  // namespace
void* operator new(std::size_t size) {
  if (void* p = countedAlloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return countedAlloc(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return countedAlloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace winnav::sim {
namespace {

TEST(BatchEnvAllocation, SteppingAllocatesNothing) {
  // A ring of 12 nodes with chords, so agents keep moving for the whole action budget.
  std::vector<test::NodeSpec> nodes;
  std::vector<std::pair<int, int>> edges;
  for (int k = 0; k < 12; ++k) {
    const double a = 2 * 3.14159265358979 * k / 12;
    nodes.push_back({"r" + std::to_string(k), 6 * std::sin(a), 6 * std::cos(a), 0});
    edges.emplace_back(k, (k + 1) % 12);
    if (k % 3 == 0) edges.emplace_back(k, (k + 6) % 12);
  }
  std::vector<graph::NavGraph> built;
  built.push_back(graph::NavGraph::build(test::makeScan("ring", nodes, edges)));
  const graph::GraphSet graphs = graph::GraphSet::fromGraphs(std::move(built));
  const CandidateTable tables(graphs);

  EnvConfig cfg;
  cfg.batchSize = 8;
  cfg.maxActions = 15;
  BatchEnv env(graphs, tables, cfg);
  std::vector<Episode> episodes(8);
  std::vector<const Episode*> batch;
  for (int b = 0; b < 8; ++b) {
    episodes[b].instrId = "e_" + std::to_string(b);
    episodes[b].path = {b, (b + 5) % 12};
    episodes[b].start = b;
    episodes[b].goal = (b + 5) % 12;
    episodes[b].headingRad = 0.3 * b;
    batch.push_back(&episodes[b]);
  }
  Rng rng(5);
  std::vector<int32_t> actions(8);
  std::vector<graph::NodeId> targets(8);
  for (int round = 0; round < 3; ++round) {
    env.reset(batch);
    const BatchObservation& obs = env.observation();
    long steps = 0;
    gAllocations = 0;
    gCounting = true;
    while (!env.allDone()) {
      for (int b = 0; b < 8; ++b) {
        // Random moves, never stopping: single hops and (every third step) multi-hop jumps.
        actions[b] = obs.numCandidates[b] > 0
                         ? static_cast<int32_t>(rng.uniformInt(0, obs.numCandidates[b] - 1))
                         : kStopAction;
        targets[b] = static_cast<graph::NodeId>((obs.node[b] + 4) % 12);
      }
      if (steps % 3 == 2) {
        env.stepTo(targets.data());
      } else {
        env.step(actions.data());
      }
      ++steps;
    }
    gCounting = false;
    EXPECT_EQ(gAllocations.load(), 0) << "round " << round << ", " << steps << " steps";
    EXPECT_EQ(steps, cfg.maxActions);
  }
}

}  // namespace
}  // namespace winnav::sim

namespace winnav::sim {
namespace {

TEST(BatchEnvAllocation, LongestMultiHopMovesAllocateNothing) {
  // A 41-node chain: every jump end to end is 40 hops, far beyond a few hops per action.
  std::vector<test::NodeSpec> nodes;
  std::vector<std::pair<int, int>> edges;
  for (int k = 0; k <= 40; ++k) {
    nodes.push_back({"c" + std::to_string(k), 0, 2.0 * k, 0});
    if (k > 0) edges.emplace_back(k - 1, k);
  }
  std::vector<graph::NavGraph> built;
  built.push_back(graph::NavGraph::build(test::makeScan("chain", nodes, edges)));
  const graph::GraphSet graphs = graph::GraphSet::fromGraphs(std::move(built));
  ASSERT_EQ(graphs.maxPathHops(), 40);
  const CandidateTable tables(graphs);
  EnvConfig cfg;
  cfg.batchSize = 2;
  cfg.maxActions = 15;
  BatchEnv env(graphs, tables, cfg);
  Episode ep;
  ep.instrId = "c_0";
  ep.path = {0, 40};
  ep.start = 0;
  ep.goal = 40;
  env.reset({&ep, &ep});
  std::vector<graph::NodeId> targets(2);
  gAllocations = 0;
  gCounting = true;
  for (int a = 0; a < cfg.maxActions; ++a) {
    targets[0] = targets[1] = a % 2 == 0 ? 40 : 0;
    env.stepTo(targets.data());
  }
  gCounting = false;
  EXPECT_EQ(gAllocations.load(), 0);
  EXPECT_EQ(env.trajectory(0).size(), 1u + 15u * 40u);
}

}  // namespace
}  // namespace winnav::sim
