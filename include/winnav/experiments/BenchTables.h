#pragma once
/// The tables of the LibTorch benchmarks (`winnav bench agent`, `winnav bench locality`; the
/// README's agent and predictor timings); the measurements themselves are bench's.
#include <vector>

#include "winnav/experiments/Table.h"
#include "winnav/bench/ModelBenchmarks.h"

namespace winnav::experiments {

/// agent, parameters, step ms (batch 1), the step time relative to TD-STP's, train episodes/s
/// (batch 8); one row per benchmarked agent, in the given order.
Table agentBenchTable(const std::vector<bench::AgentBenchRow>& rows);

/// Step time and steps/s of the predictor at batch 1 (the robot) and batch 32 (training and
/// evaluation), each relative to batch 1.
Table localityBenchTable(const bench::LocalityBench& bench);

}  // namespace winnav::experiments
