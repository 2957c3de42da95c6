#include "winnav/agents/RuleAgents.h"

#include <algorithm>

#include "winnav/core/Error.h"
#include "winnav/core/Rng.h"
#include "winnav/sim/BatchEnv.h"

namespace winnav::agents {

RuleAgent parseRuleAgent(const std::string& name) {
  if (name == "shortest") return RuleAgent::kShortest;
  if (name == "random") return RuleAgent::kRandom;
  if (name == "stop") return RuleAgent::kStop;
  fail("unknown agent '", name, "' (expected shortest, random or stop)");
}

const char* ruleAgentName(RuleAgent agent) {
  switch (agent) {
    case RuleAgent::kShortest:
      return "shortest";
    case RuleAgent::kRandom:
      return "random";
    case RuleAgent::kStop:
      return "stop";
  }
  return "?";
}

std::vector<eval::Prediction> runRuleAgent(RuleAgent agent, const eval::TaskData& data,
                                           uint64_t seed, int32_t batchSize) {
  const sim::EpisodeSet& split = data.episodes;
  WINNAV_CHECK(agent != RuleAgent::kShortest || split.size() == 0 || split[0].hasReference(),
               "agent shortest: split '", data.split, "' has no goals (a test split)");
  constexpr int32_t kMaxRandomMoves = 8;
  sim::EnvConfig config;
  config.batchSize = batchSize;
  config.maxActions = kMaxRandomMoves + 1;  // shortest: one multi-hop move, then stop
  sim::BatchEnv env(data.graphs, *data.tables, config);

  // Where `shortest` goes: the reference goal; for REVERIE, when the reference path ends where
  // the object is not visible (a few real items do), the goal viewpoint nearest the start.
  auto shortestTarget = [&](const sim::Episode& ep) {
    if (data.task != io::Task::kReverie || !data.objects || !ep.objId) return ep.goal;
    const auto& goals = data.objects->goalNodes(ep.scanIndex, *ep.objId);
    if (goals.empty() || std::binary_search(goals.begin(), goals.end(), ep.goal)) return ep.goal;
    const graph::NavGraph& g = data.graphs.graph(ep.scanIndex);
    graph::NodeId best = goals.front();
    for (const graph::NodeId n : goals) {
      if (g.distanceM(ep.start, n) < g.distanceM(ep.start, best)) best = n;
    }
    return best;
  };

  std::vector<eval::Prediction> predictions(split.size());
  std::vector<const sim::Episode*> batch;
  std::vector<Rng> rngs;
  std::vector<int32_t> movesLeft(static_cast<size_t>(batchSize));
  std::vector<graph::NodeId> goals(static_cast<size_t>(batchSize)),
      targets(static_cast<size_t>(batchSize));
  for (size_t first = 0; first < split.size(); first += static_cast<size_t>(batchSize)) {
    const size_t count = std::min(split.size() - first, static_cast<size_t>(batchSize));
    batch.clear();
    rngs.clear();
    for (size_t i = 0; i < count; ++i) {
      batch.push_back(&split[first + i]);
      rngs.push_back(Rng::forItem(seed, first + i));
      movesLeft[i] = agent == RuleAgent::kRandom
                         ? static_cast<int32_t>(rngs[i].uniformInt(0, kMaxRandomMoves))
                         : 0;
      goals[i] = agent == RuleAgent::kShortest ? shortestTarget(split[first + i]) : graph::kInvalidNode;
    }
    env.reset(batch);
    const sim::BatchObservation& obs = env.observation();
    while (!env.allDone()) {
      for (int32_t b = 0; b < batchSize; ++b) {
        targets[b] = graph::kInvalidNode;  // stop
        if (!obs.active[b]) continue;
        if (agent == RuleAgent::kShortest) {
          targets[b] = goals[b];  // reaching it in one multi-hop move; stops when there
        } else if (agent == RuleAgent::kRandom && movesLeft[b] > 0 && obs.numCandidates[b] > 0) {
          const auto c = rngs[b].uniformInt(0, obs.numCandidates[b] - 1);
          targets[b] = obs.candNode[static_cast<size_t>(b) * obs.maxCandidates + c];
          --movesLeft[b];
        }
      }
      env.stepTo(targets.data());
    }
    for (size_t i = 0; i < count; ++i) {
      const int32_t b = static_cast<int32_t>(i);
      const sim::Episode& ep = *batch[i];
      const graph::NavGraph& g = data.graphs.graph(ep.scanIndex);
      std::optional<int64_t> obj;
      if (data.task == io::Task::kReverie) {
        const auto& visible =
            data.objects->visibleObjects(ep.scanIndex, env.trajectory(b).back().node);
        if (agent == RuleAgent::kShortest && ep.objId) {
          obj = *ep.objId;
        } else if (visible.empty()) {
          obj = -1;
        } else {
          obj = agent == RuleAgent::kRandom ? visible[static_cast<size_t>(rngs[i].uniformInt(
                                                  0, static_cast<int64_t>(visible.size()) - 1))]
                                            : visible.front();
        }
      }
      predictions[first + i] = eval::toPrediction(ep, g, env.trajectory(b), obj);
    }
  }
  return predictions;
}

}  // namespace winnav::agents
