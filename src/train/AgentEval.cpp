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

std::vector<eval::Prediction> runGreedy(const AgentContext& c, models::NavAgent& net, const AgentSplit& split,
                                        std::vector<eval::Prediction>* biggestBox) {
  torch::NoGradGuard noGrad;
  net->eval();
  constexpr size_t kBatch = 16;
  const bool reverie = split.task.task == io::Task::kReverie;
  std::vector<eval::Prediction> preds(split.task.episodes.size());
  if (biggestBox) biggestBox->assign(preds.size(), {});
  for (size_t first = 0; first < split.task.episodes.size(); first += kBatch) {
    std::vector<size_t> idx;
    for (size_t i = first; i < std::min(split.task.episodes.size(), first + kBatch); ++i) idx.push_back(i);
    Rollout r(c, net, split, idx, RolloutMode::kGreedy, Rng::forItem(c.config.seed + 99, first).engine()());
    const RolloutResult res = r.run();
    for (size_t k = 0; k < idx.size(); ++k) {
      const sim::Episode& ep = split.task.episodes[idx[k]];
      const graph::NavGraph& g = split.task.graphs.graph(ep.scanIndex);
      preds[idx[k]] = eval::toPrediction(ep, g, res.trajectories[k],
                                         reverie ? std::optional<int64_t>(res.predObjId[k]) : std::nullopt);
      if (biggestBox && reverie) (*biggestBox)[idx[k]] = eval::toPrediction(ep, g, res.trajectories[k], res.biggestObjId[k]);
    }
  }
  return preds;
}

AgentScores scoreSplit(const AgentContext& c, models::NavAgent& net, const AgentSplit& split) {
  std::vector<eval::Prediction> biggest;
  const auto preds = runGreedy(c, net, split, &biggest);
  const sim::ObjectIndex* objects = split.task.objects ? &*split.task.objects : nullptr;
  const eval::EvalReport report = eval::evaluate(split.task.episodes, split.task.graphs, preds, objects, "agent");
  AgentScores s;
  s.split = split.task.split;
  s.task = split.task.task;
  s.episodes = static_cast<int64_t>(preds.size());
  s.summary = report.summary();
  if (s.task == io::Task::kReverie) {
    const eval::EvalReport ref = eval::evaluate(split.task.episodes, split.task.graphs, biggest, objects, "agent");
    for (const auto& [key, value] : ref.summary()) {
      if (key == "rgs" || key == "rgspl") s.summary.emplace_back(key + "_biggest", value);
    }
  }
  return s;
}

std::string formatScores(const AgentScores& s) {
  char buf[200];
  if (s.task == io::Task::kReverie) {
    std::snprintf(buf, sizeof buf, "%s SR %.1f SPL %.1f RGS %.1f RGSPL %.1f (biggest box: RGS %.1f)", s.split.c_str(),
                  s.get("sr"), s.get("spl"), s.get("rgs"), s.get("rgspl"), s.get("rgs_biggest"));
  } else {
    std::snprintf(buf, sizeof buf, "%s SR %.1f SPL %.1f NE %.2f nDTW %.1f", s.split.c_str(), s.get("sr"),
                  s.get("spl"), s.get("ne"), s.get("ndtw"));
  }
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
                  std::optional<MapSource> map, int32_t maxEpisodes = 0, std::optional<io::Task> task = {},
                  InstructionSource instructions = InstructionSource::kAsGiven) {
  detail::AgentRunConfig run = detail::readAgentRunConfig(runDir);
  WINNAV_CHECK(!task || *task == run.config.task, (runDir / "config.json").string(), ": the run was trained on ",
               io::taskName(run.config.task), "; --task ", io::taskName(*task), " needs a run of winnav train --task ",
               io::taskName(*task));
  if (map) run.config.map = *map;
  setTorchThreads(run.config.threads);
  LoadedRun r{detail::loadAgentContext(root, run.config, {}), {}, nullptr};
  r.data = detail::loadAgentSplit(r.context, split, maxEpisodes);
  detail::replaceInstructions(r.context, r.data, instructions);
  r.net = detail::loadAgentModel(r.context, runDir / "best.pt");
  return r;
}

}  // namespace

std::vector<eval::Prediction> runTrainedAgent(const fs::path& root, const fs::path& runDir, const std::string& split,
                                              std::optional<MapSource> map, int32_t maxEpisodes,
                                              std::optional<io::Task> task, InstructionSource instructions) {
  LoadedRun r = loadRun(root, runDir, split, map, maxEpisodes, task, instructions);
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
  if (task != io::Task::kR2R) j["task"] = io::taskName(task);
  for (const auto& [k, v] : summary) j[k] = v;
  return j;
}

}  // namespace winnav::train
