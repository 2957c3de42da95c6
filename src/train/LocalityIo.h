#pragma once
// Internal to winnav_train: the frozen Locality Predictor of a `winnav locality train` run, as
// the WIN agents read it.
#include <cstdint>
#include <filesystem>

#include "winnav/models/LocalityPredictor.h"

namespace winnav::train::detail {

struct FrozenPredictor {
  models::LocalityPredictor net{nullptr};  ///< best.pt, in eval mode, no gradients
  int32_t grid = 5;
  double cellM = 0.5;
  int64_t featureDim = 0;
  std::filesystem::path features;  ///< the feature file it was trained on
};

/// Loads best.pt and config.json of `runDir`; throws Error naming the file and field.
FrozenPredictor loadFrozenPredictor(const std::filesystem::path& runDir);

}  // namespace winnav::train::detail
