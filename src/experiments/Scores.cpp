#include "winnav/experiments/Scores.h"

#include "winnav/agents/RuleAgents.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/TaskData.h"

namespace winnav::experiments {

train::AgentScores scoreRandom(const std::filesystem::path& root, const std::string& split, uint64_t seed,
                               io::Task task) {
  const eval::TaskData data = eval::TaskData::load(root, task, split);
  const auto preds = agents::runRuleAgent(agents::RuleAgent::kRandom, data, seed);
  const eval::EvalReport r =
      eval::evaluate(data.episodes, data.graphs, preds, data.objects ? &*data.objects : nullptr, "random");
  train::AgentScores s;
  s.split = split;
  s.task = task;
  s.episodes = static_cast<int64_t>(preds.size());
  s.summary = r.summary();
  return s;
}

train::AgentScores scoresFromJson(const io::Json& j, const std::string& file) {
  const io::JsonWhere where(file);
  train::AgentScores s;
  s.split = io::asString(io::requireField(j, "split", where), where.field("split"));
  s.episodes = io::asInt(io::requireField(j, "episodes", where), where.field("episodes"));
  if (j.contains("task")) s.task = io::parseTask(io::asString(j["task"], where.field("task")));
  const std::vector<std::string> r2r = {"tl", "ne", "sr", "osr", "spl", "ndtw", "sdtw", "cls"};
  const std::vector<std::string> reverie = {"sr", "osr", "spl", "rgs", "rgspl", "tl"};
  for (const std::string& m : s.task == io::Task::kReverie ? reverie : r2r) {
    s.summary.emplace_back(m, io::asFiniteNumber(io::requireField(j, m, where), where.field(m)));
  }
  // The biggest-box reference of REVERIE runs, where the run recorded it.
  for (const char* m : {"rgs_biggest", "rgspl_biggest"}) {
    if (j.contains(m)) s.summary.emplace_back(m, io::asFiniteNumber(j[m], where.field(m)));
  }
  return s;
}

}  // namespace winnav::experiments
