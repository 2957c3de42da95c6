#include "AgentEval.h"

#include <algorithm>
#include <cstdio>

#include "LocalityRun.h"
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

// A finished run, ready to navigate `split` with `o` applied.
struct LoadedRun {
  detail::AgentContext context;
  detail::AgentSplit data;
  models::NavAgent net{nullptr};
};

LoadedRun loadRun(const fs::path& root, const fs::path& runDir, const std::string& split, const RunOverrides& o) {
  detail::AgentRunConfig run = detail::readAgentRunConfig(runDir);
  const fs::path config = runDir / "config.json";
  WINNAV_CHECK(!o.task || *o.task == run.config.task, config.string(), ": the run was trained on ",
               io::taskName(run.config.task), "; --task ", io::taskName(*o.task), " needs a run of winnav train --task ",
               io::taskName(*o.task));
  if (o.map) run.config.map = *o.map;
  if (o.roomPriorEps) {
    WINNAV_CHECK(models::usesLocality(run.config.agent), config.string(), ": agent ",
                 models::agentKindName(run.config.agent), " has no map fusion, so --room-prior-eps has nothing to set");
    WINNAV_CHECK(*o.roomPriorEps > 0 && *o.roomPriorEps <= 100, "--room-prior-eps: must be in (0, 100], got ",
                 *o.roomPriorEps);
    run.config.roomPriorEps = *o.roomPriorEps;
  }
  if (!o.locality.empty()) {
    WINNAV_CHECK(models::usesLocality(run.config.agent), config.string(), ": agent ",
                 models::agentKindName(run.config.agent), " reads no locality map, so --locality has nothing to replace");
    const detail::LocalityRunConfig own = detail::readLocalityRun(run.config.locality);
    const detail::LocalityRunConfig other = detail::readLocalityRun(o.locality);
    WINNAV_CHECK(own.config.grid == other.config.grid && own.config.cellM == other.config.cellM,
                 (o.locality / "config.json").string(), ": grid ", other.config.grid, " x ", other.config.cellM,
                 " m, but the agent was trained on grid ", own.config.grid, " x ", own.config.cellM, " m (",
                 (run.config.locality / "config.json").string(), ")");
    run.config.locality = o.locality;
  }
  WINNAV_CHECK(!o.stopNeedsMention || run.config.task == io::Task::kReverie, config.string(),
               ": --stop-needs-mention gates the stop on the objects seen, and this run was trained on ",
               io::taskName(run.config.task), ", which has none");
  setTorchThreads(run.config.threads);
  LoadedRun r{detail::loadAgentContext(root, run.config, {}), {}, nullptr};
  r.context.stopNeedsMention = o.stopNeedsMention;
  r.data = detail::loadAgentSplit(r.context, split, o.maxEpisodes);
  detail::replaceInstructions(r.context, r.data, o.instructions);
  r.net = detail::loadAgentModel(r.context, runDir / "best.pt");
  return r;
}

}  // namespace

std::vector<eval::Prediction> runTrainedAgent(const fs::path& root, const fs::path& runDir, const std::string& split,
                                              const RunOverrides& overrides) {
  LoadedRun r = loadRun(root, runDir, split, overrides);
  return detail::runGreedy(r.context, r.net, r.data);
}

AgentScores scoreTrainedAgent(const fs::path& root, const fs::path& runDir, const std::string& split,
                              std::optional<MapSource> map) {
  RunOverrides o;
  o.map = map;
  LoadedRun r = loadRun(root, runDir, split, o);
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
