#include "winnav/experiments/BenchTables.h"

#include <string>

namespace winnav::experiments {

Table agentBenchTable(const std::vector<bench::AgentBenchRow>& rows) {
  double ref = 0;
  for (const auto& r : rows) {
    if (r.agent == "tdstp") ref = r.stepMs;
  }
  Table table{{"agent", "parameters", "step ms (batch 1)", "vs TD-STP", "train episodes/s (batch 8)"}, {}};
  for (const auto& r : rows) {
    table.rows.push_back({r.agent, std::to_string(r.parameters), fixed(r.stepMs, 2), fixed(r.stepMs / ref, 2) + "x",
                          fixed(r.trainEpisodesPerS, 1)});
  }
  return table;
}

Table localityBenchTable(const bench::LocalityBench& b) {
  return {{"case", "ms/step", "steps/s", "vs batch 1"},
          {{"batch 1 (robot)", fixed(b.batch1Ms, 3), fixed(b.batch1StepsPerS, 0), "1.0x"},
           {"batch 32 (training/eval)", fixed(32000.0 / b.batch32StepsPerS, 3), fixed(b.batch32StepsPerS, 0),
            fixed(b.batch32StepsPerS / b.batch1StepsPerS, 1) + "x"}}};
}

}  // namespace winnav::experiments
