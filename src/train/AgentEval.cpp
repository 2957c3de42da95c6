#include "AgentEval.h"

#include <algorithm>
#include <cstdio>

#include "Rollout.h"
#include "winnav/train/Threads.h"
#include "winnav/core/Rng.h"
#include "winnav/eval/Evaluator.h"

namespace winnav::train {
namespace fs = std::filesystem;

namespace detail {

std::vector<eval::Prediction> runGreedy(const AgentContext& c, models::NavAgent& net, const AgentSplit& split) {
  torch::NoGradGuard noGrad;
  net->eval();
  constexpr size_t kBatch = 16;
  std::vector<eval::Prediction> preds(split.task.episodes.size());
  for (size_t first = 0; first < split.task.episodes.size(); first += kBatch) {
    std::vector<size_t> idx;
    for (size_t i = first; i < std::min(split.task.episodes.size(), first + kBatch); ++i) idx.push_back(i);
    Rollout r(c, net, split, idx, RolloutMode::kGreedy, Rng::forItem(c.config.seed + 99, first).engine()());
    const RolloutResult res = r.run();
    for (size_t k = 0; k < idx.size(); ++k) {
      const sim::Episode& ep = split.task.episodes[idx[k]];
      preds[idx[k]] = eval::toPrediction(ep, split.task.graphs.graph(ep.scanIndex), res.trajectories[k], std::nullopt);
    }
  }
  return preds;
}

AgentScores scoreSplit(const AgentContext& c, models::NavAgent& net, const AgentSplit& split) {
  const auto preds = runGreedy(c, net, split);
  const eval::EvalReport report = eval::evaluate(split.task.episodes, split.task.graphs, preds, nullptr, "agent");
  AgentScores s;
  s.split = split.task.split;
  s.episodes = static_cast<int64_t>(preds.size());
  s.summary = report.summary();
  return s;
}

std::string formatScores(const AgentScores& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s SR %.1f SPL %.1f NE %.2f nDTW %.1f", s.split.c_str(), s.get("sr"), s.get("spl"),
                s.get("ne"), s.get("ndtw"));
  return buf;
}

}  // namespace detail

namespace {

// A finished run, ready to navigate `split` (with `map` overriding its map source when given).
struct LoadedRun {
  detail::AgentContext context;
  detail::AgentSplit data;
  models::NavAgent net{nullptr};
};

LoadedRun loadRun(const fs::path& root, const fs::path& runDir, const std::string& split,
                  std::optional<MapSource> map, int32_t maxEpisodes = 0) {
  detail::AgentRunConfig run = detail::readAgentRunConfig(runDir);
  if (map) run.config.map = *map;
  setTorchThreads(run.config.threads);
  LoadedRun r{detail::loadAgentContext(root, run.config, {}), {}, nullptr};
  r.data = detail::loadAgentSplit(r.context, split, maxEpisodes);
  r.net = detail::loadAgentModel(r.context, runDir / "best.pt");
  return r;
}

}  // namespace

std::vector<eval::Prediction> runTrainedAgent(const fs::path& root, const fs::path& runDir, const std::string& split,
                                              std::optional<MapSource> map, int32_t maxEpisodes) {
  LoadedRun r = loadRun(root, runDir, split, map, maxEpisodes);
  return detail::runGreedy(r.context, r.net, r.data);
}

AgentScores scoreTrainedAgent(const fs::path& root, const fs::path& runDir, const std::string& split,
                              std::optional<MapSource> map) {
  LoadedRun r = loadRun(root, runDir, split, map);
  return detail::scoreSplit(r.context, r.net, r.data);
}

double AgentScores::get(const std::string& key) const {
  for (const auto& [k, v] : summary) {
    if (k == key) return v;
  }
  throw Error("agent scores: no metric '" + key + "'");
}

io::Json AgentScores::toJson() const {
  io::Json j{{"split", split}, {"episodes", episodes}};
  for (const auto& [k, v] : summary) j[k] = v;
  return j;
}

}  // namespace winnav::train
