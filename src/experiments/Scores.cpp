#include "winnav/experiments/Scores.h"

#include "winnav/agents/RuleAgents.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/TaskData.h"

namespace winnav::experiments {

train::AgentScores scoreRandom(const std::filesystem::path& root, const std::string& split, uint64_t seed) {
  const eval::TaskData data = eval::TaskData::load(root, io::Task::kR2R, split);
  const auto preds = agents::runRuleAgent(agents::RuleAgent::kRandom, data, seed);
  const eval::EvalReport r = eval::evaluate(data.episodes, data.graphs, preds, nullptr, "random");
  train::AgentScores s;
  s.split = split;
  s.episodes = static_cast<int64_t>(preds.size());
  s.summary = r.summary();
  return s;
}

train::AgentScores scoresFromJson(const io::Json& j, const std::string& file) {
  const io::JsonWhere where(file);
  train::AgentScores s;
  s.split = io::asString(io::requireField(j, "split", where), where.field("split"));
  s.episodes = io::asInt(io::requireField(j, "episodes", where), where.field("episodes"));
  for (const char* m : {"tl", "ne", "sr", "osr", "spl", "ndtw", "sdtw", "cls"}) {
    s.summary.emplace_back(m, io::asFiniteNumber(io::requireField(j, m, where), where.field(m)));
  }
  return s;
}

}  // namespace winnav::experiments
