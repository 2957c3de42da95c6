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
  // The shortest path of any episode has fewer hops than the largest scan has nodes.
  int32_t longest = kMaxRandomMoves + 1;
  for (int32_t s = 0; s < data.graphs.numScans(); ++s) {
    longest = std::max(longest, data.graphs.graph(s).numNodes() + 1);
  }
  config.maxActions = longest;
  sim::BatchEnv env(data.graphs, *data.tables, config);

  std::vector<eval::Prediction> predictions(split.size());
  std::vector<const sim::Episode*> batch;
  std::vector<Rng> rngs;
  std::vector<int32_t> movesLeft(static_cast<size_t>(batchSize)),
      actions(static_cast<size_t>(batchSize));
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
    }
    env.reset(batch);
    const sim::BatchObservation& obs = env.observation();
    while (!env.allDone()) {
      for (int32_t b = 0; b < batchSize; ++b) {
        actions[b] = sim::kStopAction;
        if (!obs.active[b]) continue;
        if (agent == RuleAgent::kShortest) {
          actions[b] = obs.teacherAction[b];
        } else if (agent == RuleAgent::kRandom && movesLeft[b] > 0 && obs.numCandidates[b] > 0) {
          actions[b] = static_cast<int32_t>(rngs[b].uniformInt(0, obs.numCandidates[b] - 1));
          --movesLeft[b];
        }
      }
      env.step(actions.data());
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
