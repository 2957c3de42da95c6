#pragma once
// Internal to winnav_train: where a WIN agent's egocentric locality map comes from at each
// decision of a rollout (the run's MapSource): the frozen Locality Predictor stepped along the
// agent's own trajectory, the Locality Map ground truth at the agent's viewpoint and heading,
// random types at every cell, or the ground-truth cells in a random arrangement.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "AgentContext.h"
#include "StepInput.h"
#include "winnav/core/Rng.h"
#include "winnav/sim/BatchEnv.h"

namespace winnav::train::detail {

class EgoMaps {
 public:
  /// For `batch` items; `seed` drives the random and random-dir maps.
  EgoMaps(const AgentContext& c, int32_t batch, uint64_t seed);
  /// [B, g·g, kMapClasses] class probabilities at each item's viewpoint and heading, on the
  /// CPU; an unknown ground-truth cell is all zeros. Steps the predictor (predicted maps).
  torch::Tensor next(const sim::BatchObservation& obs, const std::vector<ItemFrame>& frames);
  /// Item b moved: its last hop's direction relative to the heading it had before, the
  /// predictor's previous-move input at the next decision.
  void moved(int32_t b, double relMoveRad);

 private:
  const AgentContext& c_;
  Rng rng_;
  models::LocalityState state_;
  std::vector<float> moveCos_, moveSin_, moveStart_;  // [B]
};

}  // namespace winnav::train::detail
