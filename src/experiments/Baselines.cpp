#include "winnav/experiments/Baselines.h"

#include "winnav/agents/RuleAgents.h"
#include "winnav/eval/Evaluator.h"

namespace winnav::experiments {

BaselinesTable runBaselines(const eval::TaskData& data, uint64_t seed) {
  BaselinesTable out;
  out.caption = std::string(data.task == io::Task::kR2R ? "R2R" : "REVERIE") + " " + data.split + ": " +
                std::to_string(data.episodes.size()) + " instructions in " + std::to_string(data.graphs.numScans()) +
                " scans (rates in %, lengths in m)";
  std::vector<std::string>& header = out.table.header;
  std::vector<std::vector<std::string>>& rows = out.table.rows;
  header.push_back("agent");
  for (const auto agent : {agents::RuleAgent::kShortest, agents::RuleAgent::kRandom, agents::RuleAgent::kStop}) {
    const auto preds = agents::runRuleAgent(agent, data, seed);
    const auto report = eval::evaluate(data.episodes, data.graphs, preds, data.objects ? &*data.objects : nullptr,
                                       agents::ruleAgentName(agent));
    out.summaries.emplace_back(agents::ruleAgentName(agent), report.summary());
    std::vector<std::string> row{agents::ruleAgentName(agent)};
    for (const auto& [key, value] : report.summary()) {
      if (rows.empty() && header.size() <= report.summary().size()) header.push_back(key);
      row.push_back(fixed(value));
    }
    rows.push_back(row);
  }
  return out;
}

}  // namespace winnav::experiments
