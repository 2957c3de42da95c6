#pragma once
/// Benchmarks of the LibTorch models behind `winnav bench agent` and `winnav bench locality`,
/// on synthetic inputs of the real sizes (no dataset needed). No LibTorch in this header.
#include <cstdint>
#include <string>
#include <vector>

#include "winnav/train/AgentTrainConfig.h"

namespace winnav::bench {

/// Per agent kind: the mean decision latency at batch 1 and training throughput
/// (teacher-forced episodes/s, forward + backward + AdamW) at batch 8 of the given profile on
/// inputs of R2R size (60 instruction tokens, 6 decisions, 5 candidates, 36 views, features
/// of `featureDim`), on `threads` threads.
struct AgentBenchRow {
  std::string agent;
  double stepMs = 0, trainEpisodesPerS = 0;
  int64_t parameters = 0;
};
std::vector<AgentBenchRow> benchAgents(train::Profile profile, int64_t featureDim, int32_t threads,
                                       bool shortcuts = true);

/// Mean step time at batch 1 and steps/s at batch 32 of a Locality Predictor of the default
/// shape at `grid` on random inputs, on `threads` threads.
struct LocalityBench {
  double batch1Ms = 0, batch32StepsPerS = 0, batch1StepsPerS = 0;
  int64_t parameters = 0;
};
LocalityBench benchLocalityPredictor(int32_t grid, int64_t featureDim, int32_t threads);

}  // namespace winnav::bench
